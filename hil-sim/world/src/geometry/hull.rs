//! A small convex polygon in image space and its span on a pixel row: the renderer's
//! conservative silhouette of an object (its projected bounding box) or of its shadow
//! on the table, so a pixel outside the span skips the exact ray test.

/// A convex polygon of at most [`Hull::CAPACITY`] vertices, counter-clockwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Hull {
    pts: [(f32, f32); Hull::CAPACITY],
    n: usize,
}

fn cross(o: (f32, f32), a: (f32, f32), b: (f32, f32)) -> f32 {
    (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
}

impl Hull {
    /// Room for the monotone chain over up to `CAPACITY / 2` points.
    pub(crate) const CAPACITY: usize = 32;

    /// The convex hull of up to `CAPACITY / 2` points (Andrew's monotone chain).
    pub(crate) fn of(points: &[(f32, f32)]) -> Hull {
        assert!(points.len() <= Hull::CAPACITY / 2, "too many points for a hull");
        let mut p = [(0.0f32, 0.0f32); Hull::CAPACITY / 2];
        p[..points.len()].copy_from_slice(points);
        let p = &mut p[..points.len()];
        p.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let mut h = [(0.0f32, 0.0f32); Hull::CAPACITY];
        let mut k = 0;
        for &pt in p.iter() {
            while k >= 2 && cross(h[k - 2], h[k - 1], pt) <= 0.0 {
                k -= 1;
            }
            h[k] = pt;
            k += 1;
        }
        let lower = k + 1;
        for &pt in p.iter().rev().skip(1) {
            while k >= lower && cross(h[k - 2], h[k - 1], pt) <= 0.0 {
                k -= 1;
            }
            h[k] = pt;
            k += 1;
        }
        Hull { pts: h, n: k.saturating_sub(1).max(points.len().min(1)) }
    }

    /// The x range where the horizontal line at `y` crosses the polygon, if it does.
    pub(crate) fn span(&self, y: f32) -> Option<(f32, f32)> {
        let pts = &self.pts[..self.n];
        if pts.is_empty() {
            return None;
        }
        let (mut x0, mut x1) = (f32::INFINITY, f32::NEG_INFINITY);
        for i in 0..pts.len() {
            let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
            let (lo, hi) = if a.1 <= b.1 { (a, b) } else { (b, a) };
            if y < lo.1 || y > hi.1 {
                continue;
            }
            let x =
                if hi.1 - lo.1 > 1e-12 { lo.0 + (y - lo.1) * (hi.0 - lo.0) / (hi.1 - lo.1) } else { lo.0.min(hi.0) };
            let xm = if hi.1 - lo.1 > 1e-12 { x } else { lo.0.max(hi.0) };
            x0 = x0.min(x);
            x1 = x1.max(xm);
        }
        (x0 <= x1).then_some((x0, x1))
    }
}

#[cfg(test)]
mod tests {
    use super::Hull;

    #[test]
    fn square_spans() {
        let h = Hull::of(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (1.0, 1.0)]);
        assert_eq!(h.span(1.0), Some((0.0, 2.0)));
        assert_eq!(h.span(3.0), None);
        assert_eq!(h.span(-0.1), None);
    }

    #[test]
    fn diamond_spans_narrow_toward_the_tips() {
        let h = Hull::of(&[(1.0, 0.0), (2.0, 1.0), (1.0, 2.0), (0.0, 1.0)]);
        let (a, b) = h.span(0.5).unwrap();
        assert!((a - 0.5).abs() < 1e-6 && (b - 1.5).abs() < 1e-6);
        let (a, b) = h.span(1.0).unwrap();
        assert!((a - 0.0).abs() < 1e-6 && (b - 2.0).abs() < 1e-6);
    }
}
