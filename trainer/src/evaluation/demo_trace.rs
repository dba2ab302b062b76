//! What `trainer eval` shows of each demonstration: a latent trace (CSV, one row per
//! frame and explained pair) and a figure in the manner of the paper's latent-trace
//! plots: c per group against time, the moving segments shaded, ground-truth steps as
//! marks on top and explained steps as marks below.

use canvas::CanvasError;

use crate::error::EvalError;
use std::fmt::Write as _;
use std::path::Path;

use shared::{ConceptGroup, Relation};

use crate::evaluation::plot::{Canvas, PALETTE};

/// One frame of one pair.
#[derive(Clone, Debug)]
pub struct TraceRow {
    /// Frame within the demonstration.
    pub frame: usize,
    /// Target id.
    pub target: u8,
    /// Referent id.
    pub referent: u8,
    /// c per group.
    pub c: Vec<f32>,
    /// The movement test's log-likelihood ratio against the pair's previous frame.
    pub llr: f32,
    /// Whether a moving segment is open on this frame, as the online rule knew it
    /// then (it opens on the test's fire, after a move's slow start).
    pub moving: bool,
    /// Whether the segmentation counts the target as moving to the next frame: within a
    /// finished segment (reached back over creeping frames) widened by `reach`, the S^
    /// that Acc(S, S^) scores.
    pub segment: bool,
    /// Whether the target moves to the next frame (ground truth S).
    pub truth_moving: bool,
    /// K's symbol per group on this frame.
    pub decided: Vec<Option<Relation>>,
    /// The committed symbol per group.
    pub committed: Vec<Option<Relation>>,
    /// Pixels of the target's mask.
    pub visible_px: usize,
    /// Explained steps dated to this frame ("behind").
    pub explained: Vec<String>,
    /// Ground-truth steps on this frame.
    pub truth: Vec<String>,
}

fn name(r: Option<Relation>) -> &'static str {
    r.map_or("?", Relation::name)
}

/// Writes the trace as CSV.
pub(crate) fn write_csv(path: &Path, groups: &[ConceptGroup], rows: &[TraceRow]) -> Result<(), EvalError> {
    let mut s = String::from("frame,target,referent");
    for g in groups {
        let _ = write!(s, ",c_{}", g.word());
    }
    s.push_str(",llr,moving,segment,truth_moving");
    for g in groups {
        let _ = write!(s, ",decided_{0},committed_{0}", g.word());
    }
    s.push_str(",visible_px,explained_steps,truth_steps\n");
    for r in rows {
        let _ = write!(s, "{},{},{}", r.frame, r.target, r.referent);
        for c in &r.c {
            let _ = write!(s, ",{c:.4}");
        }
        let _ = write!(s, ",{:.3},{},{},{}", r.llr, u8::from(r.moving), u8::from(r.segment), u8::from(r.truth_moving));
        for (d, c) in r.decided.iter().zip(&r.committed) {
            let _ = write!(s, ",{},{}", name(*d), name(*c));
        }
        let _ = writeln!(s, ",{},{},{}", r.visible_px, r.explained.join(" "), r.truth.join(" "));
    }
    std::fs::write(path, s).map_err(EvalError::io(path))
}

/// The figure of one pair's trace: one panel per group.
pub(crate) fn figure(path: &Path, title: &str, groups: &[ConceptGroup], rows: &[TraceRow]) -> Result<(), CanvasError> {
    let frames = rows.iter().map(|r| r.frame).max().unwrap_or(0) + 1;
    let (w, panel, left, top) = (900usize, 90usize, 60i64, 30i64);
    let h = top as usize + panel * groups.len() + 40;
    let mut cv = Canvas::new(w, h, [255; 3]);
    cv.text(8, 8, title, [0, 0, 0]);
    let x_of = |f: f64| left as f64 + f * (w as f64 - left as f64 - 20.0) / frames.max(2) as f64;
    for (g, group) in groups.iter().enumerate() {
        let y0 = top + (g * panel) as i64;
        let (lo, hi) = rows
            .iter()
            .map(|r| r.c[g])
            .filter(|v| v.is_finite())
            .fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(v), b.max(v)));
        let span = f64::from((hi - lo).max(1e-3));
        let y_of = |v: f32| y0 as f64 + panel as f64 - 12.0 - f64::from(v - lo) / span * (panel as f64 - 24.0);
        for r in rows {
            let (xa, xb) = (x_of(r.frame as f64) as i64, x_of(r.frame as f64 + 1.0) as i64);
            if r.segment {
                cv.fill(xa, y0 + 4, xb, y0 + panel as i64 - 4, [225, 225, 240]);
            }
            if r.truth_moving {
                cv.fill(xa, y0 + panel as i64 - 6, xb, y0 + panel as i64 - 3, [160, 160, 160]);
            }
        }
        for pair in rows.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            if b.frame == a.frame + 1 {
                let p = (x_of(a.frame as f64 + 0.5), y_of(a.c[g]));
                let q = (x_of(b.frame as f64 + 0.5), y_of(b.c[g]));
                cv.line(p, q, PALETTE[g % PALETTE.len()], 2);
            }
        }
        for r in rows {
            let x = x_of(r.frame as f64 + 0.5) as i64;
            for s in r.truth.iter().filter(|s| group.labels().iter().any(|l| l.name() == s.as_str())) {
                cv.fill(x - 1, y0 + 2, x + 1, y0 + 12, [0, 0, 0]);
                cv.text(x + 3, y0 + 3, s, [0, 0, 0]);
            }
            for s in r.explained.iter().filter(|s| group.labels().iter().any(|l| l.name() == s.as_str())) {
                cv.fill(x - 1, y0 + panel as i64 - 22, x + 1, y0 + panel as i64 - 8, [214, 39, 40]);
                cv.text(x + 3, y0 + panel as i64 - 20, s, [214, 39, 40]);
            }
        }
        cv.text(4, y0 + panel as i64 / 2, &group.word()[..group.word().len().min(7)], [0, 0, 0]);
        cv.line((left as f64, (y0 + panel as i64) as f64), ((w - 20) as f64, (y0 + panel as i64) as f64), [200; 3], 1);
    }
    let yb = (top as usize + panel * groups.len()) as i64 + 8;
    cv.text(left, yb, "shaded: explained moving segment (as scored); grey bar: true motion", [0, 0, 0]);
    cv.text(left, yb + 12, "black marks (top): ground-truth steps; red marks (bottom): explained steps", [0, 0, 0]);
    cv.save(path)
}
