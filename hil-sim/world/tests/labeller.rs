//! The relation rules and their edge cases: exactly at a threshold, on a tray against on
//! a cube, stacked three high, in and out of the tray, close and far, facing.

use shared::{Colour, ConceptGroup as G, Material, Relation as R, Shape, Size};
use world::Geometry as _;
use world::{Domain, SceneObject};
use world::{LabelConfig, Labeller};

const D: Domain = Domain::BlocksWorld;

fn obj(id: u8, shape: Shape, size: Size, x: f32, y: f32) -> SceneObject {
    world::placed(D, id, shape, Colour::Blue, size, Material::Rubber, x, y)
}

fn on_top(o: &mut SceneObject, base: &SceneObject) {
    o.centre[0] = base.centre[0];
    o.centre[1] = base.centre[1];
    o.centre[2] = base.centre[2] + base.top_above_centre(D) + o.below_centre(D);
}

fn labeller() -> Labeller {
    Labeller::new(&LabelConfig::default(), D)
}

#[test]
fn directions_follow_the_camera_and_need_more_than_eps() {
    let l = labeller();
    let referent = obj(1, Shape::Cube, Size::Large, 0.0, 0.0);
    let right = obj(2, Shape::Cube, Size::Large, 1.5, 0.0);
    let left = obj(3, Shape::Cube, Size::Large, -1.5, 0.0);
    let behind = obj(4, Shape::Cube, Size::Large, 0.0, 1.5);
    assert_eq!(l.group(G::LeftRight, &right, &referent), Some(R::Right));
    assert_eq!(l.group(G::LeftRight, &left, &referent), Some(R::Left));
    assert_eq!(l.group(G::FrontBehind, &behind, &referent), Some(R::Behind));
    assert_eq!(l.group(G::FrontBehind, &referent, &behind), Some(R::Front));
    // The camera's right direction, exactly eps along it: not more than eps, unknown.
    let cam = world::Camera::for_domain(D, 128, 128);
    let dir = cam.right_on_table();
    let eps = LabelConfig::default().blocksworld.eps;
    let mut at_eps = obj(5, Shape::Cube, Size::Large, 0.0, 0.0);
    at_eps.centre[0] = dir.x * eps * 0.999;
    at_eps.centre[1] = dir.y * eps * 0.999;
    assert_eq!(l.group(G::LeftRight, &at_eps, &referent), None);
    at_eps.centre[0] = dir.x * eps * 1.01;
    at_eps.centre[1] = dir.y * eps * 1.01;
    assert_eq!(l.group(G::LeftRight, &at_eps, &referent), Some(R::Right));
}

#[test]
fn above_below_and_close_far_bands() {
    let l = labeller();
    let t = LabelConfig::default().blocksworld;
    let big = obj(1, Shape::Cube, Size::Large, 0.0, 0.0);
    let small = obj(2, Shape::Cube, Size::Small, 3.0, 0.0);
    // Large beside small on the table: dz = 0.3 > eps_vertical (0.25).
    assert_eq!(l.group(G::BelowAbove, &big, &small), Some(R::Above));
    assert_eq!(l.group(G::BelowAbove, &small, &big), Some(R::Below));
    let same = obj(3, Shape::Sphere, Size::Large, -3.0, 0.0);
    assert_eq!(l.group(G::BelowAbove, &same, &big), None);
    let at = |d: f32| obj(4, Shape::Cube, Size::Large, d, 0.0);
    assert_eq!(l.group(G::FarClose, &at(t.close - t.close_band - 0.01), &big), Some(R::Close));
    assert_eq!(l.group(G::FarClose, &at(t.close - t.close_band + 0.01), &big), None);
    assert_eq!(l.group(G::FarClose, &at(t.close), &big), None);
    assert_eq!(l.group(G::FarClose, &at(t.close + t.close_band + 0.01), &big), Some(R::Far));
}

#[test]
fn on_a_cube_against_on_a_tray() {
    let l = labeller();
    let cube = obj(1, Shape::Cube, Size::Large, 0.0, 0.0);
    let mut top = obj(2, Shape::Cube, Size::Small, 0.0, 0.0);
    on_top(&mut top, &cube);
    assert_eq!(l.group(G::OffOn, &top, &cube), Some(R::On));
    assert_eq!(l.group(G::OffOn, &cube, &top), Some(R::Off));
    // Hovering 0.2 above the cube is not resting on it.
    let mut hover = top;
    hover.centre[2] += 0.2;
    assert_eq!(l.group(G::OffOn, &hover, &cube), Some(R::Off));
    // Resting height but outside the footprint (|dx| >= r_i).
    let mut aside = top;
    aside.centre[0] += cube.radius;
    assert_eq!(l.group(G::OffOn, &aside, &cube), Some(R::Off));
    // In a tray: on/off does not apply, in/out does.
    let tray = obj(3, Shape::Tray, Size::Large, 3.0, 0.0);
    let mut inside = obj(4, Shape::Sphere, Size::Small, 3.0, 0.0);
    on_top(&mut inside, &tray);
    assert_eq!(l.group(G::OffOn, &inside, &tray), None);
    assert_eq!(l.group(G::OutIn, &inside, &tray), Some(R::In));
    assert_eq!(l.group(G::OutIn, &top, &cube), None, "in/out needs a container referent");
    assert_eq!(l.group(G::OffOn, &tray, &cube), None, "a tray is never on anything");
}

#[test]
fn stacked_three_high() {
    let l = labeller();
    let bottom = obj(1, Shape::Cube, Size::Large, 0.0, 0.0);
    let mut middle = obj(2, Shape::Cylinder, Size::Large, 0.0, 0.0);
    on_top(&mut middle, &bottom);
    let mut top = obj(3, Shape::Cube, Size::Small, 0.0, 0.0);
    on_top(&mut top, &middle);
    assert_eq!(l.group(G::OffOn, &middle, &bottom), Some(R::On));
    assert_eq!(l.group(G::OffOn, &top, &middle), Some(R::On));
    assert_eq!(l.group(G::OffOn, &top, &bottom), Some(R::Off), "above the bottom cube but not on it");
    assert_eq!(l.group(G::BelowAbove, &top, &bottom), Some(R::Above));
    assert_eq!(l.group(G::BelowAbove, &bottom, &top), Some(R::Below));
    assert_eq!(l.group(G::LeftRight, &top, &bottom), None, "stacked: no left or right");
}

#[test]
fn in_and_out_of_the_tray() {
    let l = labeller();
    let t = LabelConfig::default().blocksworld;
    let tray = obj(1, Shape::Tray, Size::Large, 0.0, 0.0);
    let mut o = obj(2, Shape::Sphere, Size::Small, 0.0, 0.0);
    on_top(&mut o, &tray);
    o.centre[0] = t.in_half - 0.01;
    assert_eq!(l.group(G::OutIn, &o, &tray), Some(R::In));
    o.centre[0] = t.in_half + 0.01;
    assert_eq!(l.group(G::OutIn, &o, &tray), None, "in the tray but off centre: undecided");
    // Outside the footprint by more than the margin.
    let far = obj(3, Shape::Sphere, Size::Small, tray.radius + t.out_margin + 0.01, 0.0);
    assert_eq!(l.group(G::OutIn, &far, &tray), Some(R::Out));
    let near = obj(4, Shape::Sphere, Size::Small, tray.radius + t.out_margin - 0.01, 0.0);
    assert_eq!(l.group(G::OutIn, &near, &tray), None);
    // Raised above the tray's floor by more than `raised`.
    let mut lifted = o;
    lifted.centre[0] = 0.0;
    lifted.centre[2] += t.raised + t.rest_tolerance + 0.01;
    assert_eq!(l.group(G::OutIn, &lifted, &tray), Some(R::Out));
}

#[test]
fn facing_is_about_a_cups_opening() {
    let l = Labeller::new(&LabelConfig::default(), Domain::Robot);
    let mk = |id, x: f32, fx: f32, fy: f32| {
        let mut c = world::placed(Domain::Robot, id, Shape::Cup, Colour::Blue, Size::Large, Material::Rubber, x, 0.0);
        c.facing = [fx, fy, 0.0];
        c
    };
    let other = mk(2, 0.8, -1.0, 0.0);
    assert_eq!(l.group(G::Facing, &mk(1, 0.5, 1.0, 0.0), &other), Some(R::Facing));
    assert_eq!(l.group(G::Facing, &mk(1, 0.5, -1.0, 0.0), &other), Some(R::NotFacing));
    // 45 degrees off: between the thresholds.
    let s = std::f32::consts::FRAC_1_SQRT_2;
    assert_eq!(l.group(G::Facing, &mk(1, 0.5, s, s), &other), None);
    // Upright (opening up): not facing anything on the table.
    let mut up = mk(1, 0.5, 0.0, 0.0);
    up.facing = [0.0, 0.0, 1.0];
    assert_eq!(l.group(G::Facing, &up, &other), Some(R::NotFacing));
    let cube = world::placed(Domain::Robot, 3, Shape::Cube, Colour::Red, Size::Large, Material::Rubber, 0.5, 0.0);
    assert_eq!(l.group(G::Facing, &cube, &other), None, "only cups face");
}

#[test]
fn thresholds_file_is_required_whole_and_overridable() {
    let text = world::DEFAULT_LABEL_CONFIG.replace("eps = 0.5", "eps = 1.5");
    let c = LabelConfig::parse(&text).unwrap();
    assert_eq!(c.blocksworld.eps, 1.5);
    let l = Labeller::new(&c, D);
    let a = obj(1, Shape::Cube, Size::Large, 0.0, 0.0);
    let b = obj(2, Shape::Cube, Size::Large, 1.0, 0.0);
    assert_eq!(l.group(G::LeftRight, &b, &a), None, "1.0 < the overridden eps");
    let missing = world::DEFAULT_LABEL_CONFIG.replace("raised = 0.3\n", "");
    assert!(LabelConfig::parse(&missing).unwrap_err().to_string().contains("raised"));
    let unknown = format!("{}\n[blocksworld2]\n", world::DEFAULT_LABEL_CONFIG);
    assert!(LabelConfig::parse(&unknown).is_err());
}
