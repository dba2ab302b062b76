//! `hil-sim inspect PATH` and `hil-sim render-demo`: what a dataset or demo set holds,
//! and a PNG strip of a demo for a person to look at.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::WorldError;
use crate::labels::dataset::DatasetSummary;
use canvas::Canvas;
use shared::dataset::DemoSet;
use shared::dataset::{Frames, Kind};

/// A text report of a dataset directory or a demo set directory.
pub fn inspect(path: &Path) -> Result<String, WorldError> {
    let frames_path = if path.is_dir() { path.join("frames.bin") } else { path.to_path_buf() };
    let frames = Frames::open(&frames_path)?;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {:?}, {} frames at {}x{}, seed {}",
        frames_path.display(),
        frames.kind,
        frames.len(),
        frames.side,
        frames.side,
        frames.seed
    );
    match frames.kind {
        Kind::Dataset => {
            let pairs: Vec<_> = (0..frames.len()).flat_map(|i| frames.frame(i).pairs).collect();
            s.push_str(&DatasetSummary::of(&pairs, frames.len(), frames.side, frames.seed).table());
            if !frames.is_empty() {
                let f = frames.frame(0);
                let _ = writeln!(s, "scene 0: {} objects", f.objects.len());
                for d in f.descriptions.iter().filter(|d| !d.is_empty()).take(4) {
                    let _ = writeln!(s, "  \"{d}\"");
                }
            }
        }
        Kind::Demos => {
            let dir = frames_path.parent().unwrap_or(Path::new("."));
            let set = DemoSet::open(dir)?;
            let _ = writeln!(
                s,
                "{:?} set, {} demos at {} fps, groups {:?}",
                set.index.kind,
                set.index.demos.len(),
                set.index.fps,
                set.index.groups.iter().map(|g| g.word()).collect::<Vec<_>>()
            );
            for d in &set.index.demos {
                let steps: Vec<String> = d
                    .plan
                    .iter()
                    .map(|p| {
                        format!("{}|{} {}->{}", p.target, p.referent, p.from.map_or("?", |r| r.name()), p.to.name())
                    })
                    .collect();
                let _ = writeln!(
                    s,
                    "  {:<16} {:<5} {:>3} frames{} plan [{}]",
                    d.name,
                    d.split,
                    d.frames,
                    if d.occluded { " (occluded)" } else { "" },
                    steps.join(", ")
                );
            }
        }
    }
    Ok(s)
}

/// Writes a strip of every `stride`-th frame of demo `name` (or index) to `out`.
pub fn render_demo(set_dir: &Path, demo: &str, out: &Path, stride: usize) -> Result<(), WorldError> {
    let set = DemoSet::open(set_dir)?;
    let d = set
        .index
        .demos
        .iter()
        .enumerate()
        .find(|(i, d)| d.name == demo || i.to_string() == demo)
        .map(|(_, d)| d)
        .ok_or_else(|| {
        WorldError::NoSuchDemo(format!("{demo:?} in {} (see `hil-sim inspect`)", set_dir.display()))
    })?;
    if d.frames == 0 {
        // Nothing to lay out (and no column count to divide by).
        return Err(WorldError::NoSuchDemo(format!("{demo:?} in {}: it has no frames", set_dir.display())));
    }
    let picks: Vec<usize> = (0..d.frames).step_by(stride.max(1)).collect();
    let side = set.frames.side;
    let cols = picks.len().min(10);
    let rows = picks.len().div_ceil(cols);
    let mut canvas = Canvas::new(cols * side, rows * side, [0, 0, 0]);
    for (k, &t) in picks.iter().enumerate() {
        let f = set.frames.frame(d.start + t);
        canvas.blit(&f.image, (k % cols) * side, (k / cols) * side, f.moving != 0);
    }
    Ok(canvas.save(out)?)
}
