//! Sensor noise of a consumer RGB-D camera, added to a rendered image so that a still
//! object's latent is not bit-identical from frame to frame (a noise-free renderer makes
//! "never moving" free and the movement test trivial).
//!
//! At level 1 (the default of demo sets and datasets; `--noise 0` for clean sets):
//! - depth: zero-mean normal, sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 metres, the axial
//!   noise model measured for the Kinect (Nguyen, Izadi, Lovell 2012); BlocksWorld
//!   units are read as decimetres for it (its camera is about 8.5 units, 0.85 m, away);
//! - colour: zero-mean normal of 2 levels (of 255) per channel, rounded and clamped;
//! - missing depth at edges: where depth jumps by more than 5 % between neighbours (an
//!   object's silhouette against what is behind it), the pixel on the far side reads 0
//!   (no return) with probability 0.5 per level, as a structured-light or stereo camera
//!   loses the pixels its projector or second view cannot see;
//! - the instance masks, as an external segmenter would give them: each pixel on a
//!   mask's boundary takes a neighbour's id (0 or another object) with probability 0.1
//!   per level, so masks erode and grow by a pixel here and there; holes (a pixel and
//!   its four neighbours dropped to 0) start at 0.4 % of an object's pixels per level;
//!   stray pixels of a random object's id fall on 0.05 % of the background per level.
//!   Level 1 is calibrated to a mean mask IoU of 0.9 against the truth on BlocksWorld
//!   objects at 64 x 64 (the bar the raw RGB-D issue sets the robot's own segmenter),
//!   level 3 gives 0.71 (a test holds both).
//!
//! The level scales the sigmas and the rates (rates capped at 1); level 3 is a poor
//! camera and segmenter. The scene's truth (what moves, the labels, the visible
//! fractions) is read before any of this.

use crate::geometry::random::Rng;
use crate::geometry::scene::Domain;
use shared::dataset::Image;

/// Colour noise at level 1, in 8-bit levels.
pub(crate) const COLOUR_SIGMA: f32 = 2.0;

/// Noise of the simulated camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Scale of both sigmas (0: a clean, noise-free image).
    pub level: f32,
    /// Whether the masks and the depth edges get their noise too (false: depth and
    /// colour only, the live camera's model until the raw RGB-D issue).
    pub masks: bool,
}

impl SensorNoise {
    /// The default: a consumer RGB-D camera.
    pub const CAMERA: SensorNoise = SensorNoise { level: 1.0, masks: true };
    /// No noise.
    pub const CLEAN: SensorNoise = SensorNoise { level: 0.0, masks: true };
    /// Depth and colour noise at level 1 with exact masks: what the main job's live
    /// camera path sees until the robot segments its own frames.
    pub const LIVE: SensorNoise = SensorNoise { level: 1.0, masks: false };

    /// Adds the noise to `image` with draws from `rng`.
    pub fn apply(&self, image: &mut Image, domain: Domain, rng: &mut Rng) {
        if self.level <= 0.0 {
            return;
        }
        if self.masks {
            self.masks(image, rng);
            self.edge_dropout(image, rng);
        }
        let metres_per_unit = match domain {
            Domain::BlocksWorld => 0.1,
            Domain::Robot => 1.0,
        };
        for (d, rgb) in image.depth.iter_mut().zip(image.rgb.iter_mut()) {
            if d.is_finite() && *d > 0.0 {
                let z = *d * metres_per_unit;
                let sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
                *d = (*d + self.level * sigma / metres_per_unit * rng.normal()).max(0.0);
            }
            for ch in rgb.iter_mut() {
                let v = f32::from(*ch) + self.level * COLOUR_SIGMA * rng.normal();
                *ch = v.round().clamp(0.0, 255.0) as u8;
            }
        }
    }
}

/// The 4-neighbours of pixel `i` in a `w` x `h` image.
fn neighbours(i: usize, w: usize, h: usize) -> impl Iterator<Item = usize> {
    let (x, y) = (i % w, i / w);
    [(x > 0).then(|| i - 1), (x + 1 < w).then(|| i + 1), (y > 0).then(|| i - w), (y + 1 < h).then(|| i + w)]
        .into_iter()
        .flatten()
}

impl SensorNoise {
    fn rate(&self, at_level_1: f32) -> f32 {
        (self.level * at_level_1).min(1.0)
    }

    /// Boundary jitter, holes and stray pixels in the instance image.
    fn masks(&self, image: &mut Image, rng: &mut Rng) {
        let (w, h) = (image.width, image.height);
        let truth = image.instance.clone();
        let ids: Vec<u8> = {
            let mut v: Vec<u8> = truth.iter().copied().filter(|&i| i != 0).collect();
            v.sort_unstable();
            v.dedup();
            v
        };
        if ids.is_empty() {
            return;
        }
        let (boundary, hole, stray) = (self.rate(0.10), self.rate(0.004), self.rate(0.0005));
        for i in 0..truth.len() {
            let other: Vec<u8> = neighbours(i, w, h).map(|n| truth[n]).filter(|&n| n != truth[i]).collect();
            if !other.is_empty() && rng.chance(boundary) {
                image.instance[i] = rng.pick(&other);
            }
        }
        for i in 0..truth.len() {
            if truth[i] != 0 && rng.chance(hole) {
                image.instance[i] = 0;
                neighbours(i, w, h).filter(|&n| truth[n] == truth[i]).for_each(|n| image.instance[n] = 0);
            } else if truth[i] == 0 && rng.chance(stray) {
                image.instance[i] = rng.pick(&ids);
            }
        }
    }

    /// Depth lost on the far side of a depth edge.
    fn edge_dropout(&self, image: &mut Image, rng: &mut Rng) {
        let (w, h) = (image.width, image.height);
        let depth = image.depth.clone();
        let p = self.rate(0.5);
        for i in 0..depth.len() {
            let d = depth[i];
            if !(d.is_finite() && d > 0.0) {
                continue;
            }
            let edge = neighbours(i, w, h).any(|n| depth[n].is_finite() && depth[n] > 0.0 && d > 1.05 * depth[n]);
            if edge && rng.chance(p) {
                image.depth[i] = 0.0;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_has_the_stated_spread_and_clean_changes_nothing() {
        let mut img = Image::new(64, 64);
        img.depth.iter_mut().for_each(|d| *d = 8.5);
        img.rgb.iter_mut().for_each(|c| *c = [128; 3]);
        let clean = img.clone();
        SensorNoise::CLEAN.apply(&mut img, Domain::BlocksWorld, &mut Rng::new(1, 1));
        assert_eq!(img.depth, clean.depth);
        SensorNoise::CAMERA.apply(&mut img, Domain::BlocksWorld, &mut Rng::new(1, 1));
        let n = img.depth.len() as f32;
        let sd = (img.depth.iter().map(|d| (d - 8.5).powi(2)).sum::<f32>() / n).sqrt();
        // sigma at 0.85 m: 0.0012 + 0.0019 * 0.45^2 = 0.00158 m = 0.0158 units.
        assert!((sd - 0.0158).abs() < 0.002, "depth sd {sd}");
        let cs = (img.rgb.iter().map(|c| (f32::from(c[0]) - 128.0).powi(2)).sum::<f32>() / n).sqrt();
        assert!((cs - COLOUR_SIGMA).abs() < 0.3, "colour sd {cs}");
    }

    /// A 48 x 48 image: a far background (depth 10) with a near square object 5
    /// (depth 8) and object 6 beside it.
    fn scene() -> Image {
        let mut img = Image::new(48, 48);
        for y in 0..48 {
            for x in 0..48 {
                let i = y * 48 + x;
                img.depth[i] = 10.0;
                if (10..30).contains(&x) && (10..30).contains(&y) {
                    img.instance[i] = 5;
                    img.depth[i] = 8.0;
                } else if (32..40).contains(&x) && (12..20).contains(&y) {
                    img.instance[i] = 6;
                    img.depth[i] = 9.0;
                }
            }
        }
        img
    }

    fn iou(a: &Image, b: &Image, id: u8) -> f32 {
        let both = a.instance.iter().zip(&b.instance).filter(|(x, y)| **x == id && **y == id).count();
        let any = a.instance.iter().zip(&b.instance).filter(|(x, y)| **x == id || **y == id).count();
        both as f32 / any as f32
    }

    #[test]
    fn masks_and_edges_cost_more_at_higher_levels_and_the_interior_keeps_its_depth() {
        let clean = scene();
        let mut worse = Vec::new();
        for level in [1.0, 3.0] {
            let mut img = clean.clone();
            SensorNoise { level, masks: true }.apply(&mut img, Domain::BlocksWorld, &mut Rng::new(3, 3));
            let i = iou(&clean, &img, 5);
            assert!(i < 0.99 && i > 0.5, "level {level}: IoU {i}");
            // Missing depth lies on the far side of an edge only: the background beside
            // the object, never the object's interior.
            let dropped: Vec<usize> = (0..img.depth.len()).filter(|&k| img.depth[k] == 0.0).collect();
            assert!(!dropped.is_empty(), "level {level}: no depth lost at edges");
            assert!(
                dropped
                    .iter()
                    .all(|&k| clean.instance[k] != 5 || neighbours(k, 48, 48).any(|n| clean.instance[n] != 5))
            );
            assert!(dropped.iter().all(|&k| clean.depth[k] > 8.0), "near pixels keep their depth");
            let strays = (0..img.instance.len())
                .filter(|&k| {
                    img.instance[k] != 0
                        && neighbours(k, 48, 48).all(|n| clean.instance[n] == 0)
                        && clean.instance[k] == 0
                })
                .count();
            worse.push((1.0 - i, dropped.len(), strays));
        }
        assert!(worse[1].0 > worse[0].0, "level 3 masks are worse: {worse:?}");
        assert!(worse[1].1 > worse[0].1, "level 3 loses more depth: {worse:?}");
    }

    /// Mean IoU of the noisy masks against the exact ones over the objects of rendered
    /// BlocksWorld scenes at 64 x 64 (a small object is about 6 pixels across there).
    fn mean_iou(level: f32) -> f32 {
        use crate::geometry::scene::{Scene, placed};
        use crate::sensing::camera::Camera;
        use crate::sensing::renderer::Renderer;
        use shared::{Colour, Material, Shape, Size};
        let camera = Camera::for_domain(Domain::BlocksWorld, 64, 64);
        let mut renderer = Renderer::default();
        let (mut sum, mut n) = (0.0, 0);
        for k in 0..20u64 {
            let mut rng = Rng::new(11, k);
            let objects = (1..=4u8)
                .map(|id| {
                    let size = if rng.chance(0.5) { Size::Small } else { Size::Large };
                    let (x, y) = (rng.range(-2.5, 2.5), rng.range(-2.5, 2.5));
                    placed(Domain::BlocksWorld, id, Shape::Cube, Colour::Red, size, Material::Rubber, x, y)
                })
                .collect();
            let scene = Scene { domain: Domain::BlocksWorld, objects };
            let mut clean = Image::new(64, 64);
            renderer.render(&scene, &camera, &mut clean);
            let mut img = clean.clone();
            SensorNoise { level, masks: true }.apply(&mut img, Domain::BlocksWorld, &mut rng);
            for id in 1..=4u8 {
                if clean.instance.contains(&id) {
                    sum += iou(&clean, &img, id);
                    n += 1;
                }
            }
        }
        sum / n as f32
    }

    #[test]
    fn level_1_masks_are_as_good_as_the_robots_segmenter_must_be() {
        // Level 1 is calibrated to a mask IoU of about 0.9 against the truth: the bar
        // the raw RGB-D issue sets the robot's own segmenter (its `mean_iou`).
        let (one, three) = (mean_iou(1.0), mean_iou(3.0));
        assert!((0.87..=0.93).contains(&one), "level 1: mean IoU {one:.3}");
        assert!(three < one - 0.05, "level 3: mean IoU {three:.3}");
    }

    #[test]
    fn the_runtimes_mask_clean_up_mends_noisy_masks_and_spares_clean_ones() {
        use crate::geometry::scene::{Scene, placed};
        use crate::sensing::camera::Camera;
        use crate::sensing::renderer::Renderer;
        use shared::{Colour, Material, Shape, Size};
        let camera = Camera::for_domain(Domain::BlocksWorld, 64, 64);
        let mut renderer = Renderer::default();
        let iou = |a: &[bool], b: &[bool]| {
            let both = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
            both as f32 / a.iter().zip(b).filter(|(x, y)| **x || **y).count() as f32
        };
        let (mut raw, mut cleaned, mut n, mut spared, mut pixels, mut specks) = (0.0, 0.0, 0, 0, 0, 0);
        for k in 0..40u64 {
            let mut rng = Rng::new(12, k);
            let shapes = [Shape::Cube, Shape::Sphere, Shape::Cup, Shape::Bowl];
            let objects = (1..=4u8)
                .map(|id| {
                    let size = if rng.chance(0.5) { Size::Small } else { Size::Large };
                    let (x, y) = (rng.range(-2.5, 2.5), rng.range(-2.5, 2.5));
                    placed(
                        Domain::BlocksWorld,
                        id,
                        shapes[usize::from(id) % 4],
                        Colour::Red,
                        size,
                        Material::Rubber,
                        x,
                        y,
                    )
                })
                .collect();
            let mut clean = Image::new(64, 64);
            renderer.render(&Scene { domain: Domain::BlocksWorld, objects }, &camera, &mut clean);
            let mut img = clean.clone();
            SensorNoise::CAMERA.apply(&mut img, Domain::BlocksWorld, &mut rng);
            let mut scratch = vec![false; 64 * 64];
            for id in (1..=4u8).filter(|id| clean.instance.contains(id)) {
                let truth: Vec<bool> = clean.instance.iter().map(|&i| i == id).collect();
                let mut mask: Vec<bool> = img.instance.iter().map(|&i| i == id).collect();
                raw += iou(&truth, &mask);
                runtime_core::clean_mask(&mut mask, &mut scratch, 64);
                cleaned += iou(&truth, &mask);
                specks += (0..mask.len()).filter(|&i| mask[i] && neighbours(i, 64, 64).all(|j| !mask[j])).count();
                let mut kept = truth.clone();
                runtime_core::clean_mask(&mut kept, &mut scratch, 64);
                spared += kept.iter().zip(&truth).filter(|(a, b)| a != b).count();
                pixels += truth.iter().filter(|&&t| t).count();
                n += 1;
            }
        }
        let (raw, cleaned) = (raw / n as f32, cleaned / n as f32);
        // The figures docs/explanation.md quotes (`-- --nocapture` shows them).
        eprintln!("mean IoU {raw:.3} -> {cleaned:.3}; {spared} of {pixels} clean pixels moved");
        // The IoU gains little (the boundary's flips are mended only where a pixel's
        // neighbours outvote it); what the clean-up is for is the specks and holes.
        assert!(cleaned > raw + 0.005, "mean IoU {raw:.3} before the clean-up, {cleaned:.3} after");
        assert_eq!(specks, 0, "isolated pixels left in the cleaned masks");
        // A clean mask's one-pixel details (a cup's handle, a sphere's outline) may move.
        assert!(spared * 50 < pixels, "the clean-up changed {spared} of {pixels} clean pixels");
    }
}
