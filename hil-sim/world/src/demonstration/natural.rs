//! Natural chained demonstrations (`hil-sim demos chained --style natural`, the
//! default): the authors' chained generator's setting (docs/world.md, "Chained
//! demonstrations"), drawn with nothing placed around what the model reads:
//!
//! - a large referent (cube, cylinder or sphere; cube or cylinder where something rests
//!   on it) at a random grid point (steps of 0.25, |x|, |y| <= 1, plus up to 0.2 of
//!   jitter: the authors' grid is +-[1, 2], narrowed so every path stays in this
//!   camera's view);
//! - a mover of random size, shape, colour and material;
//! - random rests: each drawn from a range whose only bound is what the demonstrator
//!   was asked for (behind the referent, on it, right of it, ...) and that the objects
//!   do not touch; other groups (far or close, below or level, front or behind) fall
//!   where the draw puts them and differ between demos;
//! - constant speed along the path (0.25 to 0.4 units a frame), holds of 4 to 6 frames;
//! - in three demos of eight, a two-block stack (or, where none fits the view, one
//!   block) in front of a random point of the path, which hides the mover there.
//!
//! The designed plan is the behaviour's: C-shape [behind, right, front], off-on-off
//! [above, on, off], jump over [above, right]. A draw whose objects would leave the
//! view or touch each other along the path is drawn again from the same stream.

use shared::Relation;
use shared::dataset::Behaviour;
use shared::{Colour, Material, Shape, Size};

use crate::demonstration::script::Motion;
use crate::demonstration::script_file::{DemoSpec, TimingJson, segment_frames};
use crate::geometry::random::Rng;
use crate::geometry::scene::{Domain, Geometry as _, SceneObject};
use crate::sensing::camera::{Camera, V3};

pub(crate) const D: Domain = Domain::BlocksWorld;
const COLOURS: [Colour; 4] = [Colour::Red, Colour::Blue, Colour::Green, Colour::Yellow];
/// Draws before a demo gives up on its constraints (never reached in practice: about one
/// draw in three is kept).
const TRIES: usize = 10_000;

pub(crate) fn object(rng: &mut Rng, id: u8, shapes: &[Shape], size: Size) -> SceneObject {
    let shape = rng.pick(shapes);
    let material = rng.pick(&[Material::Rubber, Material::Metal]);
    crate::geometry::scene::placed(D, id, shape, rng.pick(&COLOURS), size, material, 0.0, 0.0)
}

pub(crate) fn rest(o: &SceneObject, x: f32, y: f32) -> V3 {
    V3::new(x, y, D.table_z() + o.below_centre(D))
}

/// The designed plan of a chained behaviour.
pub(crate) fn designed_plan(b: Behaviour) -> Vec<Relation> {
    match b {
        Behaviour::CShape => vec![Relation::Behind, Relation::Right, Relation::Front],
        Behaviour::OffOnOff => vec![Relation::Above, Relation::On, Relation::Off],
        _ => vec![Relation::Above, Relation::Right],
    }
}

/// Natural chained demo `k` of a behaviour from random stream `stream`.
pub(crate) fn chained(behaviour: Behaviour, k: usize, stream: u64, seed: u64) -> DemoSpec {
    let mut rng = Rng::new(seed, stream);
    let camera = Camera::for_domain(D, 64, 64);
    let mut spec = first_kept(&mut rng, TRIES, |rng| draw(behaviour, rng), |s| fits(s, &camera));
    if k >= 5 {
        occlude(&mut spec, &mut rng, &camera);
    }
    spec
}

/// The first of up to `tries` + 1 draws that `kept` takes, else the last one drawn.
pub(crate) fn first_kept<T>(
    rng: &mut Rng,
    tries: usize,
    mut draw: impl FnMut(&mut Rng) -> T,
    kept: impl Fn(&T) -> bool,
) -> T {
    let mut x = draw(rng);
    for _ in 0..tries {
        if kept(&x) {
            break;
        }
        x = draw(rng);
    }
    x
}

fn draw(behaviour: Behaviour, rng: &mut Rng) -> DemoSpec {
    let grid = |rng: &mut Rng| 0.25 * (rng.below(9) as f32 - 4.0) + rng.range(-0.2, 0.2);
    let flat = behaviour == Behaviour::OffOnOff;
    let ref_shapes: &[Shape] =
        if flat { &[Shape::Cube, Shape::Cylinder] } else { &[Shape::Cube, Shape::Cylinder, Shape::Sphere] };
    let mut referent = object(rng, 1, ref_shapes, Size::Large);
    let (rx, ry) = (grid(rng), grid(rng));
    referent.centre = [rx, ry, referent.centre[2]];
    let size = if rng.chance(0.5) { Size::Small } else { Size::Large };
    let mut mover = object(rng, 2, &[Shape::Cube, Shape::Cylinder, Shape::Sphere], size);
    // Nearest a rest may come to the referent along the axis that separates them.
    let gap = mover.radius + referent.radius + 0.2;
    let (start, path) = path_of(behaviour, rng, &referent, &mover, gap);
    mover.centre = [start.x, start.y, start.z];
    let timing = TimingJson::Constant { speed: rng.range(0.25, 0.4) };
    let frames = segment_frames(start, &path, timing);
    DemoSpec {
        behaviour,
        objects: vec![referent, mover],
        mover: 1,
        referent: 1,
        path,
        frames,
        timing,
        hold: 4 + rng.below(3),
        plan: designed_plan(behaviour),
        occluded: false,
    }
}

/// The mover's start and its path around the referent, each rest at least `gap` off
/// it along the axis that separates them.
fn path_of(
    behaviour: Behaviour,
    rng: &mut Rng,
    referent: &SceneObject,
    mover: &SceneObject,
    gap: f32,
) -> (V3, Vec<Motion>) {
    let (rx, ry) = (referent.centre[0], referent.centre[1]);
    let out = |rng: &mut Rng, far: f32| rng.range(gap, far.max(gap + 0.1));
    match behaviour {
        Behaviour::CShape => {
            let (x0, y0) = (rx - out(rng, 2.6), ry - out(rng, 2.4));
            let back = ry + out(rng, 2.4);
            let right = rx + out(rng, 2.6);
            let end = ry - out(rng, 2.4);
            let z = rest(mover, 0.0, 0.0).z;
            let p = vec![
                Motion::Line(V3::new(x0, back, z)),
                Motion::Line(V3::new(right, back, z)),
                Motion::Line(V3::new(right, end, z)),
            ];
            (rest(mover, x0, y0), p)
        }
        Behaviour::OffOnOff => {
            let start = away(rng, rx, ry, gap);
            let top_z = referent.centre[2] + referent.top_above_centre(D) + mover.below_centre(D);
            let r = 0.3 * referent.radius;
            let top = V3::new(rx + rng.range(-r, r), ry + rng.range(-r, r), top_z);
            let end = away(rng, rx, ry, gap);
            let p = vec![
                Motion::Arc(top, rng.range(0.6, 1.2)),
                Motion::Arc(rest(mover, end.0, end.1), rng.range(0.6, 1.2)),
            ];
            (rest(mover, start.0, start.1), p)
        }
        _ => {
            let (x0, y0) = (rx - out(rng, 2.6), ry + rng.range(-0.5, 0.5));
            let h = referent.centre[2] + referent.top_above_centre(D) + mover.below_centre(D) + rng.range(0.1, 0.5);
            let (x1, y1) = (rx + out(rng, 2.6), y0 + rng.range(-0.3, 0.3));
            let p = vec![
                Motion::Line(V3::new(x0, y0, h)),
                Motion::Line(V3::new(x1, y1, h)),
                Motion::Line(rest(mover, x1, y1)),
            ];
            (rest(mover, x0, y0), p)
        }
    }
}

/// A point on the table at most 2.8 from the referent on each axis and at least `gap`
/// from it along one.
pub(crate) fn away(rng: &mut Rng, rx: f32, ry: f32, gap: f32) -> (f32, f32) {
    loop {
        let (dx, dy) = (rng.range(-2.8, 2.8), rng.range(-2.8, 2.8));
        if dx.abs().max(dy.abs()) >= gap {
            return (rx + dx, ry + dy);
        }
    }
}

/// The mover's centre along its path, a few points per segment.
fn samples(spec: &DemoSpec) -> Vec<V3> {
    let mut at = V3::from(spec.objects[spec.mover].centre);
    let mut out = vec![at];
    for m in &spec.path {
        out.extend((1..=24).map(|i| m.point(at, i as f32 / 24.0)));
        at = m.end();
    }
    out
}

/// Whether two objects' boxes overlap (touching, as a block resting on another does,
/// is not overlap).
pub(crate) fn overlap(a: &SceneObject, pa: V3, b: &SceneObject, pb: V3) -> bool {
    let horizontal = (pa.x - pb.x).abs() < a.radius + b.radius && (pa.y - pb.y).abs() < a.radius + b.radius;
    let (a0, a1) = (pa.z - a.below_centre(D), pa.z + a.top_above_centre(D));
    let (b0, b1) = (pb.z - b.below_centre(D), pb.z + b.top_above_centre(D));
    horizontal && a0 < b1 - 0.02 && b0 < a1 - 0.02
}

/// Whether an object's box at `p` projects inside the image with a pixel to spare.
pub(crate) fn in_view(camera: &Camera, o: &SceneObject, p: V3) -> bool {
    let (lo, hi) = (p.z - o.below_centre(D), p.z + o.top_above_centre(D));
    let r = o.radius;
    [-r, r].iter().all(|&dx| {
        [-r, r].iter().all(|&dy| {
            [lo, hi].iter().all(|&z| {
                camera.project(&V3::new(p.x + dx, p.y + dy, z)).is_some_and(|(u, v, _)| {
                    u >= 1.0 && v >= 1.0 && u <= camera.width as f32 - 1.0 && v <= camera.height as f32 - 1.0
                })
            })
        })
    })
}

fn fits(spec: &DemoSpec, camera: &Camera) -> bool {
    let m = &spec.objects[spec.mover];
    let path = samples(spec);
    let still = spec.objects.iter().enumerate().filter(|(i, _)| *i != spec.mover);
    still.clone().all(|(_, o)| in_view(camera, o, V3::from(o.centre)))
        && path.iter().all(|&p| in_view(camera, m, p))
        && still.clone().all(|(_, o)| path.iter().all(|&p| !overlap(m, p, o, V3::from(o.centre))))
        && still.clone().all(|(i, a)| {
            spec.objects[i + 1..].iter().all(|b| b.id == m.id || !overlap(a, V3::from(a.centre), b, V3::from(b.centre)))
        })
}

/// Whether the mover shows at least half of itself at its start and at its end, as a
/// demonstrator's camera would show the objects at rest.
fn seen_at_rest(spec: &DemoSpec, camera: &Camera) -> bool {
    use crate::geometry::scene::Scene;
    use crate::sensing::renderer::Renderer;
    use shared::dataset::Image;
    let Some(end) = spec.path.last().map(Motion::end) else { return true };
    let mut renderer = Renderer::default();
    let id = spec.objects[spec.mover].id;
    let mut pixels = |objects: Vec<SceneObject>| {
        let mut image = Image::new(camera.width, camera.height);
        renderer.render(&Scene { domain: D, objects }, camera, &mut image);
        image.instance.iter().filter(|&&i| i == id).count()
    };
    [V3::from(spec.objects[spec.mover].centre), end].iter().all(|p| {
        let mut all = spec.objects.clone();
        all[spec.mover].centre = [p.x, p.y, p.z];
        let alone = pixels(vec![all[spec.mover]]);
        2 * pixels(all) >= alone
    })
}

/// Puts a two-block stack (a large cube, a large cylinder on it) 1.3 to 2.0 units in
/// front of a random point of the path, where it hides a mover low on the table, or
/// where no stack fits (a tall stack leaves this camera's narrow view toward the sides),
/// one large cube 1.0 to 1.6 units in front; kept only where it touches nothing, stays
/// in view, leaves the referent's front open and the mover at least half seen at rest. Up to 200 places are tried for each;
/// if none fits, the demo has no occluder.
fn occlude(spec: &mut DemoSpec, rng: &mut Rng, camera: &Camera) {
    let path = samples(spec);
    let referent = spec.objects[0];
    for (levels, near, far) in [(2, 1.3, 2.0), (1, 1.0, 1.6)] {
        for _ in 0..200 {
            let p = path[rng.below(path.len())];
            let (x, y) = (p.x + rng.range(-0.3, 0.3), p.y - rng.range(near, far));
            let base =
                crate::geometry::scene::placed(D, 3, Shape::Cube, Colour::Gray, Size::Large, Material::Rubber, x, y);
            let mut trial = spec.clone();
            trial.objects.push(base);
            if levels == 2 {
                let colour = rng.pick(&COLOURS);
                let mut top =
                    crate::geometry::scene::placed(D, 4, Shape::Cylinder, colour, Size::Large, Material::Rubber, x, y);
                top.centre[2] = base.centre[2] + base.top_above_centre(D) + top.below_centre(D);
                trial.objects.push(top);
            }
            let open = (x - referent.centre[0]).abs() >= referent.radius + base.radius + 0.3 || y > referent.centre[1];
            if open && fits(&trial, camera) && seen_at_rest(&trial, camera) {
                *spec = trial;
                spec.occluded = true;
                return;
            }
        }
    }
}
