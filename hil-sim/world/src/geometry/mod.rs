//! Scenes and their objects: geometry and exact ray casting, placement, an object in the
//! gripper, descriptions, the seeded random streams.

pub(crate) mod description;
pub(crate) mod grip;
pub(crate) mod hull;
pub(crate) mod placement;
pub(crate) mod random;
pub(crate) mod scene;
pub(crate) mod shapes;
