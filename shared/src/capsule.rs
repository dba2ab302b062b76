//! A capsule: the points within a radius of a segment. The robot's body is a few of
//! them in the base frame (kinematics places them from the URDF's collision
//! geometry at a joint position; the runtime's self-filter tests camera points against
//! them), so they are a contract between the two.

/// The points within `radius` of the segment `a`-`b` (metres, base frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Capsule {
    /// One end of the axis.
    pub a: [f64; 3],
    /// The other end.
    pub b: [f64; 3],
    /// Radius around the axis.
    pub radius: f64,
}

impl Capsule {
    /// The squared distance from `p` to the axis segment (no square root: `no_std`).
    pub fn squared_distance_to_axis(&self, p: [f64; 3]) -> f64 {
        let d = [self.b[0] - self.a[0], self.b[1] - self.a[1], self.b[2] - self.a[2]];
        let w = [p[0] - self.a[0], p[1] - self.a[1], p[2] - self.a[2]];
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let t = if dd > 0.0 { ((w[0] * d[0] + w[1] * d[1] + w[2] * d[2]) / dd).clamp(0.0, 1.0) } else { 0.0 };
        let e = [w[0] - d[0] * t, w[1] - d[1] * t, w[2] - d[2] * t];
        e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
    }

    /// Whether `p` lies within the capsule grown by `padding`.
    pub fn contains(&self, p: [f64; 3], padding: f64) -> bool {
        let r = self.radius + padding;
        self.squared_distance_to_axis(p) <= r * r
    }

    /// The capsule grown by `padding`.
    pub fn padded(&self, padding: f64) -> Capsule {
        Capsule { radius: self.radius + padding, ..*self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_inside_and_beyond_the_ends_and_the_side() {
        let c = Capsule { a: [0.0, 0.0, 0.0], b: [1.0, 0.0, 0.0], radius: 0.1 };
        assert!(c.contains([0.5, 0.09, 0.0], 0.0));
        assert!(!c.contains([0.5, 0.11, 0.0], 0.0));
        assert!(c.contains([0.5, 0.11, 0.0], 0.02), "padding grows it");
        assert!(c.contains([1.09, 0.0, 0.0], 0.0), "the end cap is round");
        assert!(!c.contains([1.08, 0.08, 0.0], 0.0), "beyond the cap's curve");
        assert!((c.squared_distance_to_axis([-1.0, 0.0, 0.0]) - 1.0).abs() < 1e-12);
        let dot = Capsule { a: [1.0; 3], b: [1.0; 3], radius: 0.5 };
        assert!(dot.contains([1.2, 1.2, 1.2], 0.0) && !dot.contains([1.4, 1.4, 1.4], 0.0), "a point axis is a sphere");
    }
}
