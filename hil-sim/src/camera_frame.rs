//! A rendered image as the camera message the runtime reads: its planes copied, and
//! the truth channel's object table (what the frame's instance image shows).

use shared::Attributes;
use shared::dataset::Image;
use shared::messages::{CameraFrame, ObjectEntry, Stamp};
use world::{Camera, Scene};

use crate::robot_model::MODEL_SIDE;

/// Writes `scene` rendered as `image` into `f`, stamped `stamp`.
pub fn fill_frame(
    f: &mut CameraFrame<MODEL_SIDE, MODEL_SIDE>,
    scene: &Scene,
    image: &Image,
    camera: &Camera,
    stamp: Stamp,
) {
    f.reset();
    f.stamp = stamp;
    f.intrinsics = camera.intrinsics;
    for o in &scene.objects {
        if image.instance.contains(&o.id) {
            let a = Attributes {
                colour: Some(o.colour),
                shape: Some(o.shape),
                size: Some(o.size),
                material: Some(o.material),
            };
            let _ = f.objects.push(ObjectEntry::new(o.id, &a));
        }
    }
    copy_image(f, image);
}

/// Copies `image`'s planes (row-major, `MODEL_SIDE` square) into `f`.
pub fn copy_image(f: &mut CameraFrame<MODEL_SIDE, MODEL_SIDE>, image: &Image) {
    f.depth.as_flattened_mut().copy_from_slice(&image.depth);
    f.rgb.as_flattened_mut().copy_from_slice(&image.rgb);
    f.instance.as_flattened_mut().copy_from_slice(&image.instance);
}
