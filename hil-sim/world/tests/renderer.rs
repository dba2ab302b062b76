//! The renderer against analytic values: table depth on the principal ray, a lone
//! sphere's mask against its projected disc, occlusion, and culling that changes nothing.

use shared::dataset::Image;
use shared::{Colour, Material, Shape, Size};
use world::Placement;
use world::Renderer;
use world::{Camera, V3};
use world::{Domain, Scene, SceneObject};

fn render(scene: &Scene, camera: &Camera) -> Image {
    let mut image = Image::new(camera.width, camera.height);
    Renderer::default().render(scene, camera, &mut image);
    image
}

fn object(id: u8, shape: Shape, size: Size, x: f32, y: f32) -> SceneObject {
    world::placed(Domain::BlocksWorld, id, shape, Colour::Red, size, Material::Rubber, x, y)
}

#[test]
fn table_depth_at_the_principal_point_is_analytic() {
    // An odd side puts pixel 64's centre exactly on the principal point, so its ray is
    // the optical axis, which meets the table at the look-at point (the origin).
    let camera = Camera::for_domain(Domain::BlocksWorld, 129, 129);
    let image = render(&Scene { domain: Domain::BlocksWorld, objects: vec![] }, &camera);
    let eye = V3::new(0.17, -6.08, 5.83);
    let want = eye.norm();
    let got = image.depth[64 * 129 + 64];
    assert!((got - want).abs() < 1e-4, "depth {got} vs analytic {want}");
    assert_eq!(image.instance[64 * 129 + 64], 0);
}

#[test]
fn lone_sphere_mask_matches_its_projected_disc() {
    let centre = V3::new(0.3, 0.2, 1.0);
    let eye = V3::new(0.3, -5.0, 6.0);
    let camera = Camera::look_at(eye, centre, 40.0, 257, 257);
    let mut s = object(1, Shape::Sphere, Size::Large, 0.0, 0.0);
    s.centre = [centre.x, centre.y, centre.z];
    let image = render(&Scene { domain: Domain::BlocksWorld, objects: vec![s] }, &camera);
    let area = image.pixel_counts()[1] as f64;
    let d = (centre - eye).norm() as f64;
    let r = s.radius as f64;
    let radius_px = camera.intrinsics.fx as f64 * r / (d * d - r * r).sqrt();
    let disc = std::f64::consts::PI * radius_px * radius_px;
    assert!((area - disc).abs() / disc < 0.02, "mask {area} px vs disc {disc:.1} px");
}

#[test]
fn an_object_behind_another_is_hidden() {
    let camera = Camera::for_domain(Domain::BlocksWorld, 128, 128);
    // A small cube straight behind a large one along the line of sight to the camera.
    let front = object(1, Shape::Cube, Size::Large, 0.0, 0.0);
    let eye = V3::new(0.17, -6.08, 5.83);
    let c = V3::from(front.centre);
    let behind_at = c + (c - eye).normalize() * 1.0;
    let mut back = object(2, Shape::Cube, Size::Small, behind_at.x, behind_at.y);
    back.centre[2] = behind_at.z;
    let alone = render(&Scene { domain: Domain::BlocksWorld, objects: vec![back] }, &camera);
    assert!(alone.pixel_counts()[2] > 50, "visible on its own");
    let both = render(&Scene { domain: Domain::BlocksWorld, objects: vec![front, back] }, &camera);
    assert_eq!(both.pixel_counts()[2], 0, "fully hidden behind the large cube");
    // Partly behind: shifted sideways, it keeps some pixels but fewer than alone.
    let mut side = back;
    side.centre[0] += 0.55;
    let alone = render(&Scene { domain: Domain::BlocksWorld, objects: vec![side] }, &camera).pixel_counts()[2];
    let part = render(&Scene { domain: Domain::BlocksWorld, objects: vec![front, side] }, &camera).pixel_counts()[2];
    assert!(part > 0 && part < alone, "partial occlusion: {part} of {alone}");
}

#[test]
fn culling_changes_no_pixel() {
    let camera = Camera::for_domain(Domain::BlocksWorld, 96, 96);
    let mut fast = Renderer::default();
    let mut slow = Renderer::default().without_culling();
    let (mut a, mut b) = (Image::new(96, 96), Image::new(96, 96));
    for i in 0..20 {
        let scene = Placement::default().scene(3, i);
        fast.render(&scene, &camera, &mut a);
        slow.render(&scene, &camera, &mut b);
        assert_eq!(a, b, "scene {i}");
    }
}

#[test]
fn depth_is_finite_and_positive_everywhere() {
    for domain in [Domain::BlocksWorld, Domain::Robot] {
        let camera = Camera::for_domain(domain, 64, 64);
        let scene = match domain {
            Domain::BlocksWorld => Placement::default().scene(0, 1),
            Domain::Robot => Scene { domain, objects: vec![] },
        };
        let image = render(&scene, &camera);
        assert!(image.depth.iter().all(|d| d.is_finite() && *d > 0.0));
    }
}

#[test]
fn the_trays_fast_path_equals_its_five_boxes() {
    // The same tray hit from outside, rendered through the analytic path, against a
    // brute-force union of its five boxes (the tray's parts as five cubes would differ
    // in shape, so compare ray by ray instead).
    use world::Prepared;
    let tray = object(1, Shape::Tray, Size::Large, 0.3, -0.2);
    let p = Prepared::new(&tray, Domain::BlocksWorld);
    let camera = Camera::for_domain(Domain::BlocksWorld, 128, 128);
    let d = Domain::BlocksWorld.dims();
    let (r, h, w, f) = (tray.radius, d.tray_height / 2.0, d.tray_wall / 2.0, d.tray_floor / 2.0);
    let c = V3::from(tray.centre);
    let parts = [
        (V3::new(0.0, 0.0, -h + f), V3::new(r, r, f)),
        (V3::new(r - w, 0.0, 0.0), V3::new(w, r, h)),
        (V3::new(-r + w, 0.0, 0.0), V3::new(w, r, h)),
        (V3::new(0.0, r - w, 0.0), V3::new(r, w, h)),
        (V3::new(0.0, -r + w, 0.0), V3::new(r, w, h)),
    ];
    let mut hits = 0;
    for v in 0..128 {
        for u in 0..128 {
            let dir = camera.ray(u, v);
            let fast = p.intersect(&camera.eye, &dir, f32::INFINITY).map(|h| h.t);
            // Brute force: nearest entry into any part (slab test in world axes; yaw 0).
            let mut best: Option<f32> = None;
            for (pc, ph) in &parts {
                let o = camera.eye - (c + pc);
                let (mut t0, mut t1) = (f32::NEG_INFINITY, f32::INFINITY);
                for i in 0..3 {
                    let (a, b) = ((-ph[i] - o[i]) / dir[i], (ph[i] - o[i]) / dir[i]);
                    t0 = t0.max(a.min(b));
                    t1 = t1.min(a.max(b));
                }
                if t0 <= t1 && t0 > 0.0 {
                    best = Some(best.map_or(t0, |b: f32| b.min(t0)));
                }
            }
            match (fast, best) {
                (Some(a), Some(b)) => {
                    assert!((a - b).abs() < 1e-4, "pixel ({u}, {v}): {a} vs {b}");
                    hits += 1;
                }
                (None, None) => {}
                other => panic!("pixel ({u}, {v}): {other:?}"),
            }
        }
    }
    assert!(hits > 500, "{hits}");
}
