//! Test helpers shared by the runtime's integration tests.

use shared::Attributes;
use shared::messages::{CameraFrame, Intrinsics, ObjectEntry};

/// Image side of the helpers' frames.
pub const S: usize = 32;

/// Four objects as 8 x 8 squares at distinct depths; `shift` moves object 1 so the
/// pairs' latents change between frames.
pub fn frame(shift: usize) -> Box<CameraFrame<S, S>> {
    let mut f = Box::new(CameraFrame::<S, S>::zeroed());
    f.intrinsics = Intrinsics { fx: 40.0, fy: 40.0, cx: 16.0, cy: 16.0 };
    for row in f.depth.iter_mut() {
        row.fill(6.0);
    }
    for (k, (x0, y0)) in [(2 + shift, 2), (18, 3), (4, 20), (20, 20)].into_iter().enumerate() {
        let id = k as u8 + 1;
        f.objects.push(ObjectEntry::new(id, &Attributes::default())).unwrap();
        for y in y0..y0 + 8 {
            for x in x0..x0 + 8 {
                f.instance[y][x] = id;
                f.rgb[y][x] = [200, 40 * id, 30];
                f.depth[y][x] = 5.0 - 0.1 * id as f32;
            }
        }
    }
    f
}
