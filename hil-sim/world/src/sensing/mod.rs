//! The camera: its intrinsics and pose, the RGB-D and instance renderer, its noise, the
//! arm in view, images written out.

pub(crate) mod arm_in_view;
pub(crate) mod camera;
pub(crate) mod image_io;
pub(crate) mod renderer;
pub(crate) mod robot_body;
pub(crate) mod sensor_noise;
