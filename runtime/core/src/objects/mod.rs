//! Finding the objects in a frame: the support plane, the segmenter over raw RGB-D or given masks, the robot's own body filtered out, masks cleaned, stable ids, where an object is.

pub(crate) mod depth_noise;
pub(crate) mod locate;
pub(crate) mod mask_cleanup;
pub(crate) mod segmenter;
pub(crate) mod self_filter;
pub(crate) mod source;
pub(crate) mod support_plane;
pub(crate) mod tracker;
