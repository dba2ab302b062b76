//! BlocksWorld scene generation by the placement rules of docs/method.md section 3: four
//! objects on a grid over [-2, 2] with a minimum gap and a margin along each direction,
//! a tray first in half the scenes (the next object goes in it), stacking on the
//! previous cube or cylinder with probability 0.5, and at least 100 visible pixels per
//! object at 128 x 128 (else the scene is drawn again).
//!
//! Ours, beyond the paper: a share of the objects is lifted (held in the air, as a
//! demonstrator's hand holds what it carries). A stacked object is lifted clear of
//! what it would rest on with probability `lift_probability` (above, close, off: what
//! separates "above" from "on"), and an object placed on the grid is raised off the
//! table with the same probability (above everything that rests, off). Without them
//! every object above another touched it, so below-above and off-on were the same
//! concept in the data, and a demonstration's carried object had no training image.

use crate::geometry::scene::Geometry as _;
use shared::{Colour, Material, Shape, Size};

use crate::geometry::random::Rng;
use crate::geometry::scene::{Domain, Scene, SceneObject};
use crate::sensing::camera::Camera;
use crate::sensing::renderer::Renderer;
use shared::dataset::Image;

/// The generator's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Objects per scene.
    pub objects: usize,
    /// Probability that object 0 is the tray.
    pub tray_probability: f32,
    /// Probability that an object stacks on the previous cube or cylinder.
    pub stack_probability: f32,
    /// Largest x, y jitter of a stacked object.
    pub stack_jitter: f32,
    /// Probability that a stacked or grid-placed object is lifted instead of resting.
    pub lift_probability: f32,
    /// Range of a lifted object's clearance above what it would rest on.
    pub lift_clearance: (f32, f32),
    /// Grid extent: x, y in [-extent, extent].
    pub extent: f32,
    /// Grid step.
    pub step: f32,
    /// Smallest gap between footprints.
    pub gap: f32,
    /// Smallest centre offset along left/right and along front/behind between objects
    /// that do not stack.
    pub margin: f32,
    /// Least visible pixels per object at 128 x 128.
    pub min_pixels: u32,
}

impl Default for Placement {
    fn default() -> Self {
        Placement {
            objects: 4,
            tray_probability: 0.5,
            stack_probability: 0.5,
            stack_jitter: 0.3,
            lift_probability: 0.15,
            lift_clearance: (0.3, 1.5),
            extent: 2.0,
            step: 0.5,
            gap: 0.5,
            margin: 0.5,
            min_pixels: 100,
        }
    }
}

const SHAPES: [Shape; 3] = [Shape::Cube, Shape::Sphere, Shape::Cylinder];
const COLOURS: [Colour; 4] = [Colour::Red, Colour::Blue, Colour::Green, Colour::Yellow];
const SIZES: [Size; 2] = [Size::Large, Size::Small];
const MATERIALS: [Material; 2] = [Material::Rubber, Material::Metal];

impl Placement {
    /// Scene `index` under `seed`: a pure function of both.
    pub fn scene(&self, seed: u64, index: u64) -> Scene {
        let mut rng = Rng::new(seed, index);
        let camera = Camera::for_domain(Domain::BlocksWorld, 128, 128);
        let mut renderer = Renderer::default();
        let mut image = Image::new(128, 128);
        loop {
            if let Some(scene) = self.try_scene(&mut rng) {
                renderer.render(&scene, &camera, &mut image);
                let counts = image.pixel_counts();
                if scene.objects.iter().all(|o| counts[usize::from(o.id)] >= self.min_pixels) {
                    return scene;
                }
            }
        }
    }

    fn try_scene(&self, rng: &mut Rng) -> Option<Scene> {
        let domain = Domain::BlocksWorld;
        let dims = domain.dims();
        let mut objects: Vec<SceneObject> = Vec::with_capacity(self.objects);
        let with_tray = rng.chance(self.tray_probability);
        // Nothing rests on a lifted object (a hand holds it).
        let mut prev_lifted = false;
        for k in 0..self.objects {
            let id = k as u8 + 1;
            if k == 0 && with_tray {
                objects.push(self.tray(rng, id));
                continue;
            }
            let mut o = crate::geometry::scene::placed(
                domain,
                id,
                rng.pick(&SHAPES),
                rng.pick(&COLOURS),
                rng.pick(&SIZES),
                rng.pick(&MATERIALS),
                0.0,
                0.0,
            );
            o.yaw = rng.range(0.0, std::f32::consts::FRAC_PI_2);
            let prev = objects.last();
            if k == 1 && with_tray {
                let tray = &objects[0];
                let room = (dims.tray_half - dims.tray_wall - o.radius).clamp(0.0, 0.45);
                o.centre[0] = tray.centre[0] + rng.range(-room, room);
                o.centre[1] = tray.centre[1] + rng.range(-room, room);
                o.centre[2] = tray.centre[2] + tray.top_above_centre(domain) + o.below_centre(domain);
            } else if let Some(p) = prev.filter(|p| matches!(p.shape, Shape::Cube | Shape::Cylinder) && !prev_lifted)
                && rng.chance(self.stack_probability)
            {
                let j = self.stack_jitter.min(0.9 * p.radius);
                o.centre[0] = p.centre[0] + rng.range(-j, j);
                o.centre[1] = p.centre[1] + rng.range(-j, j);
                o.centre[2] = p.centre[2] + p.top_above_centre(domain) + o.below_centre(domain);
                prev_lifted = self.maybe_lift(rng, &mut o);
            } else {
                let (x, y) = self.clear_spot(rng, o.radius, &objects)?;
                o.centre[0] = x;
                o.centre[1] = y;
                prev_lifted = self.maybe_lift(rng, &mut o);
            }
            objects.push(o);
        }
        Some(Scene { domain, objects })
    }

    /// The tray, on a grid point where it fits the grid's extent, square to the camera.
    fn tray(&self, rng: &mut Rng, id: u8) -> SceneObject {
        let domain = Domain::BlocksWorld;
        let lim = self.extent - domain.dims().tray_half + self.step;
        let (x, y) = self.grid_point(rng, lim);
        let mut tray =
            crate::geometry::scene::placed(domain, id, Shape::Tray, Colour::Gray, Size::Large, Material::Rubber, x, y);
        tray.yaw = 0.0;
        tray
    }

    /// A grid point clear of every object so far for an object of `radius` (60 draws;
    /// none: the scene is drawn again).
    fn clear_spot(&self, rng: &mut Rng, radius: f32, objects: &[SceneObject]) -> Option<(f32, f32)> {
        (0..60)
            .map(|_| self.grid_point(rng, self.extent))
            .find(|&(x, y)| objects.iter().all(|q| self.clear_of(x, y, radius, q)))
    }

    /// Raises `o` by a clearance from `lift_clearance` with probability
    /// `lift_probability` (the labeller then reads it as above and off what is below).
    fn maybe_lift(&self, rng: &mut Rng, o: &mut SceneObject) -> bool {
        let lift = rng.chance(self.lift_probability);
        if lift {
            o.centre[2] += rng.range(self.lift_clearance.0, self.lift_clearance.1);
        }
        lift
    }

    fn grid_point(&self, rng: &mut Rng, lim: f32) -> (f32, f32) {
        let n = ((2.0 * lim / self.step).floor() as usize) + 1;
        let x = -lim + self.step * rng.below(n) as f32;
        let y = -lim + self.step * rng.below(n) as f32;
        (x, y)
    }

    /// Footprints at least `gap` apart, and offsets along both table axes of at least
    /// `margin` (so left/right and front/behind are decided for non-stacked pairs).
    fn clear_of(&self, x: f32, y: f32, r: f32, q: &SceneObject) -> bool {
        let (dx, dy) = (x - q.centre[0], y - q.centre[1]);
        let dist = (dx * dx + dy * dy).sqrt();
        dist - r - q.radius >= self.gap && dx.abs() >= self.margin && dy.abs() >= self.margin
    }
}
