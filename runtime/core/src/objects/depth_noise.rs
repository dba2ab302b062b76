//! The depth noise of a frame, measured from the frame itself: the second difference
//! along each row, `d[u-1] - 2 d[u] + d[u+1]`, is zero on a plane (up to a curvature far
//! below the noise over three pixels) and has six times the variance of the noise, so
//! its median absolute value over the image (edges and objects are a minority) gives
//! sigma robustly. The median is read from a fixed histogram: no allocation.

/// Histogram bins.
const BINS: usize = 256;

/// Sigma of the depth noise of `depth` (same unit), read with bins of width `bin`;
/// `None` when fewer than a tenth of the pixels have valid neighbours on both sides.
pub(crate) fn depth_sigma<const W: usize, const H: usize>(
    depth: &[[f32; W]; H],
    max_depth: f32,
    bin: f32,
) -> Option<f32> {
    let mut hist = [0u32; BINS];
    let mut n = 0u32;
    let valid = |d: f32| d > 0.0 && d < max_depth;
    for row in depth {
        for w in row.windows(3) {
            if w.iter().all(|&d| valid(d)) {
                let e = (w[0] - 2.0 * w[1] + w[2]).abs();
                hist[((e / bin) as usize).min(BINS - 1)] += 1;
                n += 1;
            }
        }
    }
    if (n as usize) < W * H / 10 {
        return None;
    }
    let mut seen = 0u32;
    let bin_of_median = hist.iter().position(|&c| {
        seen += c;
        2 * seen >= n
    })?;
    let median = (bin_of_median as f32 + 0.5) * bin;
    // |e| of a normal has median 0.6745 sigma_e; sigma_e = sqrt(6) sigma.
    Some(median / 0.6745 / 6f32.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_of_a_noisy_tilted_plane_is_read_within_a_tenth() {
        for sigma in [0.002f32, 0.006] {
            let mut d = [[0.0f32; 64]; 64];
            let mut state = 12345u64;
            let mut normal = || {
                // Box-Muller on a xorshift.
                let mut u = || {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    ((state >> 11) as f64 / (1u64 << 53) as f64).max(1e-12)
                };
                let (a, b) = (u(), u());
                ((-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()) as f32
            };
            for (v, row) in d.iter_mut().enumerate() {
                for (u, x) in row.iter_mut().enumerate() {
                    *x = 1.0 / (1.0 + 0.005 * v as f32 - 0.001 * u as f32) + sigma * normal();
                }
            }
            let got = depth_sigma(&d, 10.0, 0.00025).unwrap();
            assert!((got / sigma - 1.0).abs() < 0.1, "sigma {sigma}: read {got}");
        }
        assert_eq!(depth_sigma(&[[0.0f32; 64]; 64], 10.0, 0.00025), None, "no depth");
    }
}
