//! Small PNG plots for training and evaluation: line charts (loss curves, edit distance
//! against demonstrations, errors per axis) and violin plots (c per concept group, as
//! the paper's appendix C). Text is drawn with the public-domain 8x8 bitmap font, so no
//! system font is needed.

use std::path::Path;

/// Colours for series, in order.
pub(crate) const PALETTE: [[u8; 3]; 6] =
    [[31, 119, 180], [214, 39, 40], [44, 160, 44], [255, 127, 14], [148, 103, 189], [140, 86, 75]];

pub(crate) use canvas::{Canvas, CanvasError};

/// One line of a chart.
pub(crate) struct Series {
    /// Legend.
    pub name: String,
    /// (x, y) points; non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
}

fn nice(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 1e4 || v.abs() < 1e-2 {
        format!("{v:.1e}")
    } else if v.abs() >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.2}")
    }
}

/// The plotted ranges (x0, x1, y0, y1) of the points: never empty, y padded by 5 %.
fn extent(pts: &[(f64, f64)]) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if pts.is_empty() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    (x0, x1, y0 - pad, y1 + pad)
}

/// A line chart; `log_y` plots log10 of positive values.
pub(crate) fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_y: bool,
) -> Result<(), CanvasError> {
    let (w, h) = (720usize, 420usize);
    let (l, r, t, b) = (80.0, 20.0, 30.0, 50.0);
    let mut cv = Canvas::new(w, h, [255; 3]);
    let fy = |y: f64| if log_y { y.max(1e-12).log10() } else { y };
    let pts: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0))
        .map(|(x, y)| (x, fy(y)))
        .collect();
    let (x0, x1, y0, y1) = extent(&pts);
    let (pw, ph) = (w as f64 - l - r, h as f64 - t - b);
    let sx = |x: f64| l + (x - x0) / (x1 - x0) * pw;
    let sy = |y: f64| t + ph - (y - y0) / (y1 - y0) * ph;
    let grey = [200, 200, 200];
    for k in 0..=4 {
        let y = y0 + (y1 - y0) * k as f64 / 4.0;
        cv.line((l, sy(y)), (l + pw, sy(y)), grey, 1);
        let label = if log_y { nice(10f64.powf(y)) } else { nice(y) };
        cv.text(4, sy(y) as i64 - 4, &label, [0; 3]);
        let x = x0 + (x1 - x0) * k as f64 / 4.0;
        cv.text(sx(x) as i64 - 12, (t + ph + 6.0) as i64, &nice(x), [0; 3]);
    }
    cv.line((l, t), (l, t + ph), [0; 3], 1);
    cv.line((l, t + ph), (l + pw, t + ph), [0; 3], 1);
    cv.text(l as i64, 10, title, [0; 3]);
    cv.text((l + pw / 2.0) as i64 - 4 * x_label.len() as i64, h as i64 - 16, x_label, [0; 3]);
    cv.text(4, h as i64 - 16, y_label, [90; 3]);
    for (i, s) in series.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let p: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite() && (!log_y || p.1 > 0.0))
            .map(|(x, y)| (sx(x), sy(fy(y))))
            .collect();
        for win in p.windows(2) {
            cv.line(win[0], win[1], c, 2);
        }
        if p.len() == 1 {
            cv.fill(p[0].0 as i64 - 2, p[0].1 as i64 - 2, p[0].0 as i64 + 2, p[0].1 as i64 + 2, c);
        }
        let ly = t as i64 + 8 + 12 * i as i64;
        cv.fill(w as i64 - 190, ly, w as i64 - 180, ly + 7, c);
        cv.text(w as i64 - 175, ly, &s.name, [0; 3]);
    }
    cv.save(path)
}

/// One violin: its label and values.
pub(crate) type Violin = (String, Vec<f32>);
/// One panel of violins: its title and violins.
pub(crate) type Panel = (String, Vec<Violin>);

/// Violin plots: one panel per entry of `panels`, each violin a kernel-density outline,
/// mirrored.
pub(crate) fn violins(path: &Path, title: &str, panels: &[Panel]) -> Result<(), CanvasError> {
    let (pw, ph) = (240usize, 260usize);
    let cols = panels.len().clamp(1, 3);
    let rows = panels.len().div_ceil(cols).max(1);
    let mut cv = Canvas::new(pw * cols, ph * rows + 24, [255; 3]);
    cv.text(8, 6, title, [0; 3]);
    for (p, (name, vs)) in panels.iter().enumerate() {
        let (ox, oy) = ((p % cols * pw) as i64, (p / cols * ph + 24) as i64);
        cv.text(ox + 8, oy + 4, name, [0; 3]);
        let all: Vec<f32> = vs.iter().flat_map(|(_, v)| v.iter().copied()).filter(|v| v.is_finite()).collect();
        if all.is_empty() {
            continue;
        }
        let lo = all.iter().copied().fold(f32::MAX, f32::min) as f64;
        let hi = all.iter().copied().fold(f32::MIN, f32::max) as f64;
        let (lo, hi) = if hi > lo { (lo, hi) } else { (lo - 1.0, hi + 1.0) };
        let (top, bottom) = (oy + 20, oy + ph as i64 - 30);
        let sy = |v: f64| bottom as f64 - (v - lo) / (hi - lo) * (bottom - top) as f64;
        cv.text(ox + 2, top - 4, &nice(hi), [90; 3]);
        cv.text(ox + 2, bottom - 4, &nice(lo), [90; 3]);
        let slot = (pw as i64 - 50) / vs.len().max(1) as i64;
        for (k, (label, v)) in vs.iter().enumerate() {
            let cx = ox + 48 + slot * k as i64 + slot / 2;
            let c = PALETTE[k % PALETTE.len()];
            cv.text(cx - 4 * label.len() as i64, bottom + 8, label, [0; 3]);
            let v: Vec<f64> = v.iter().filter(|x| x.is_finite()).map(|&x| f64::from(x)).collect();
            if v.len() < 2 {
                continue;
            }
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
            let bw = (1.06 * sd * (v.len() as f64).powf(-0.2)).max((hi - lo) / 200.0);
            let steps = 80;
            let dens: Vec<f64> = (0..=steps)
                .map(|i| {
                    let y = lo + (hi - lo) * i as f64 / steps as f64;
                    v.iter().map(|x| (-0.5 * ((y - x) / bw).powi(2)).exp()).sum::<f64>()
                })
                .collect();
            let peak = dens.iter().copied().fold(0.0, f64::max).max(1e-12);
            for (i, d) in dens.iter().enumerate() {
                let y = lo + (hi - lo) * i as f64 / steps as f64;
                let half = (d / peak * (slot as f64 * 0.45)) as i64;
                let py = sy(y) as i64;
                let py2 = sy(y + (hi - lo) / steps as f64) as i64;
                cv.fill(cx - half, py2, cx + half, py, c);
            }
            cv.line(((cx - slot / 3) as f64, sy(mean)), ((cx + slot / 3) as f64, sy(mean)), [0; 3], 1);
        }
    }
    cv.save(path)
}
