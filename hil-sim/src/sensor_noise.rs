//! Sensor noise of a consumer RGB-D camera, added to a rendered image so that a still
//! object's latent is not bit-identical from frame to frame (a noise-free renderer makes
//! "never moving" free and the movement test trivial).
//!
//! At level 1 (the default of demo sets and datasets; `--noise 0` for clean sets):
//! - depth: zero-mean normal, sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 metres, the axial
//!   noise model measured for the Kinect (Nguyen, Izadi, Lovell 2012); BlocksWorld
//!   units are read as decimetres for it (its camera is about 8.5 units, 0.85 m, away);
//! - colour: zero-mean normal of 2 levels (of 255) per channel, rounded and clamped.
//!
//! The level scales both sigmas. The instance masks stay exact (segmentation is not
//! modelled).

use crate::random::Rng;
use crate::scene::Domain;
use shared::dataset::Image;

/// Colour noise at level 1, in 8-bit levels.
pub(crate) const COLOUR_SIGMA: f32 = 2.0;

/// Noise of the simulated camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Scale of both sigmas (0: a clean, noise-free image).
    pub level: f32,
}

impl SensorNoise {
    /// The default: a consumer RGB-D camera.
    pub const CAMERA: SensorNoise = SensorNoise { level: 1.0 };
    /// No noise.
    pub const CLEAN: SensorNoise = SensorNoise { level: 0.0 };

    /// Adds the noise to `image` with draws from `rng`.
    pub fn apply(&self, image: &mut Image, domain: Domain, rng: &mut Rng) {
        if self.level <= 0.0 {
            return;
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
}
