//! The support plane (the table) from depth alone. Through a pinhole camera a plane's
//! inverse depth is affine in the pixel coordinates, `1/d = a u + b v + c`, so the plane
//! is fitted in `(u, v, 1/d)` and needs neither the intrinsics nor the camera's pose: a
//! RANSAC over pixel triples drawn by a fixed-seed generator (the same frame always
//! gives the same plane), scored on a strided subsample, then least squares on every
//! inlier. No allocation.

/// How the plane is fitted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneFit {
    /// A pixel is on the plane when its depth is within this of the plane's (metres, or
    /// the scene's unit).
    pub tolerance: f32,
    /// Hypotheses tried.
    pub iterations: u32,
    /// Fewest inliers for a plane, as a fraction of the image's pixels.
    pub min_inlier_fraction: f32,
    /// Depths at or beyond this are no return (the sky, a window).
    pub max_depth: f32,
}

/// A fitted plane: inverse depth per pixel centre, `1/d = a u + b v + c`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportPlane {
    a: f32,
    b: f32,
    c: f32,
    inliers: u32,
}

/// Why no plane was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NoPlane {
    /// Inliers of the best hypothesis.
    pub inliers: u32,
    /// Inliers a plane needs.
    pub needed: u32,
}

/// Every `STRIDE`-th pixel in each direction scores a hypothesis (1/16 of the image).
const STRIDE: usize = 4;

/// The few pixel draws that may miss a valid depth before a hypothesis is skipped.
const DRAWS: u32 = 8;

impl SupportPlane {
    /// The plane's depth at pixel `(u, v)`; infinite where the plane lies behind the
    /// camera or at its horizon.
    pub fn depth_at(&self, u: usize, v: usize) -> f32 {
        let w = self.inverse_at(u as f32 + 0.5, v as f32 + 0.5);
        if w > 0.0 { 1.0 / w } else { f32::INFINITY }
    }

    /// Pixels within tolerance of the plane when it was fitted.
    pub fn inliers(&self) -> u32 {
        self.inliers
    }

    fn inverse_at(&self, u: f32, v: f32) -> f32 {
        self.a * u + self.b * v + self.c
    }

    /// Fits the dominant plane of `depth` (`H` rows of `W` pixels).
    pub fn fit<const W: usize, const H: usize>(depth: &[[f32; W]; H], fit: &PlaneFit) -> Result<SupportPlane, NoPlane> {
        let needed = (fit.min_inlier_fraction * (W * H) as f32).ceil() as u32;
        let valid = |d: f32| d.is_finite() && d > 0.0 && d < fit.max_depth;
        let mut rng = XorShift(0x9E37_79B9_7F4A_7C15);
        let mut best: Option<(SupportPlane, u32)> = None;
        for _ in 0..fit.iterations {
            let Some(points) = draw_triple(depth, &mut rng, valid) else { continue };
            let Some(p) = through(&points) else { continue };
            let score = p.count_inliers(depth, fit, STRIDE);
            if best.is_none_or(|(_, s)| score > s) {
                best = Some((p, score));
            }
        }
        let Some((hypothesis, _)) = best else { return Err(NoPlane { inliers: 0, needed }) };
        // Two refits: the first on the hypothesis's inliers, the second on the refit's.
        let mut plane = hypothesis;
        for _ in 0..2 {
            plane = plane.refit(depth, fit).unwrap_or(plane);
        }
        plane.inliers = plane.count_inliers(depth, fit, 1);
        if plane.inliers < needed { Err(NoPlane { inliers: plane.inliers, needed }) } else { Ok(plane) }
    }

    fn on_plane(&self, u: usize, v: usize, d: f32, fit: &PlaneFit) -> bool {
        d.is_finite() && d > 0.0 && d < fit.max_depth && (self.depth_at(u, v) - d).abs() < fit.tolerance
    }

    fn count_inliers<const W: usize, const H: usize>(
        &self,
        depth: &[[f32; W]; H],
        fit: &PlaneFit,
        stride: usize,
    ) -> u32 {
        let mut n = 0u32;
        for v in (0..H).step_by(stride) {
            for u in (0..W).step_by(stride) {
                n += u32::from(self.on_plane(u, v, depth[v][u], fit));
            }
        }
        n
    }

    /// Least squares of `1/d` on `(u, v, 1)` over this plane's inliers.
    fn refit<const W: usize, const H: usize>(&self, depth: &[[f32; W]; H], fit: &PlaneFit) -> Option<SupportPlane> {
        let mut ata = nalgebra::Matrix3::<f64>::zeros();
        let mut atb = nalgebra::Vector3::<f64>::zeros();
        for (v, row) in depth.iter().enumerate() {
            for (u, &d) in row.iter().enumerate() {
                if self.on_plane(u, v, d, fit) {
                    let x = nalgebra::Vector3::new(u as f64 + 0.5, v as f64 + 0.5, 1.0);
                    ata += x * x.transpose();
                    atb += x * (1.0 / f64::from(d));
                }
            }
        }
        let s = ata.lu().solve(&atb)?;
        let p = SupportPlane { a: s.x as f32, b: s.y as f32, c: s.z as f32, inliers: 0 };
        [p.a, p.b, p.c].iter().all(|x| x.is_finite()).then_some(p)
    }
}

/// Three pixels with valid depth, as `(u, v, 1/d)`.
fn draw_triple<const W: usize, const H: usize>(
    depth: &[[f32; W]; H],
    rng: &mut XorShift,
    valid: impl Fn(f32) -> bool,
) -> Option<[[f64; 3]; 3]> {
    let mut out = [[0.0; 3]; 3];
    for p in &mut out {
        let mut found = false;
        for _ in 0..DRAWS {
            let i = (rng.next() % (W * H) as u64) as usize;
            let (u, v) = (i % W, i / W);
            let d = depth[v][u];
            if valid(d) {
                *p = [u as f64 + 0.5, v as f64 + 0.5, 1.0 / f64::from(d)];
                found = true;
                break;
            }
        }
        if !found {
            return None;
        }
    }
    Some(out)
}

/// The plane through three `(u, v, 1/d)` points; `None` when they are collinear.
fn through(p: &[[f64; 3]; 3]) -> Option<SupportPlane> {
    let m = nalgebra::Matrix3::new(p[0][0], p[0][1], 1.0, p[1][0], p[1][1], 1.0, p[2][0], p[2][1], 1.0);
    let s = m.lu().solve(&nalgebra::Vector3::new(p[0][2], p[1][2], p[2][2]))?;
    let plane = SupportPlane { a: s.x as f32, b: s.y as f32, c: s.z as f32, inliers: 0 };
    [plane.a, plane.b, plane.c].iter().all(|x| x.is_finite()).then_some(plane)
}

/// Marsaglia's xorshift64: a fixed sequence, so a frame's plane does not depend on the
/// frames before it.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIT: PlaneFit = PlaneFit { tolerance: 0.005, iterations: 64, min_inlier_fraction: 0.3, max_depth: 10.0 };

    fn tilted<const S: usize>() -> [[f32; S]; S] {
        let mut d = [[0.0; S]; S];
        for (v, row) in d.iter_mut().enumerate() {
            for (u, x) in row.iter_mut().enumerate() {
                *x = 1.0 / (0.6 + 0.004 * (v as f32 + 0.5) - 0.001 * (u as f32 + 0.5));
            }
        }
        d
    }

    #[test]
    fn a_tilted_table_under_a_box_is_found_and_the_box_is_off_it() {
        let mut d = tilted::<32>();
        for row in d.iter_mut().skip(10).take(8) {
            for x in row.iter_mut().skip(12).take(8) {
                *x -= 0.05;
            }
        }
        let p = SupportPlane::fit(&d, &FIT).unwrap();
        assert!((p.depth_at(3, 3) - tilted::<32>()[3][3]).abs() < 1e-4);
        assert_eq!(p.inliers(), 32 * 32 - 64, "every table pixel and no box pixel");
        assert!(p.depth_at(14, 12) - d[12][14] > 0.04);
    }

    #[test]
    fn no_table_in_view_is_no_plane() {
        let mut d = [[0.0f32; 16]; 16];
        for (i, x) in d.as_flattened_mut().iter_mut().enumerate() {
            *x = 0.5 + ((i * 7919) % 97) as f32 * 0.01;
        }
        let e = SupportPlane::fit(&d, &FIT).unwrap_err();
        assert!(e.inliers < e.needed, "{e:?}");
        assert_eq!(SupportPlane::fit(&[[0.0f32; 16]; 16], &FIT).unwrap_err().inliers, 0, "no depth at all");
    }
}
