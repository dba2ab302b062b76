//! The BlocksWorld dataset: scenes from [`crate::geometry::placement`], rendered, labelled and
//! described, written as `frames.bin` (see [`shared::dataset`]) with `summary.json` and
//! a `preview.png` of the first scenes with their masks outlined.

use std::path::Path;

use indicatif::ProgressBar;
use logging::progress;
use shared::BLOCKSWORLD_GROUPS;

use crate::error::WorldError;
use crate::geometry::description::describe;
use crate::geometry::placement::Placement;
use crate::geometry::random::Rng;
use crate::geometry::scene::{Domain, Scene};
use crate::labels::labeller::{LabelConfig, Labeller};
use crate::sensing::camera::Camera;
use crate::sensing::renderer::Renderer;
use crate::sensing::sensor_noise::SensorNoise;
use canvas::{Canvas, CanvasError};
use shared::dataset::Image;
use shared::dataset::{Frame, Kind, write_frames};

/// The paper's unknown fractions per BlocksWorld group (percent), in group order.
pub const PAPER_UNKNOWN: [f64; 6] = [28.0, 31.0, 41.0, 36.0, 32.0, 90.0];

/// What a dataset holds, as `summary.json` says.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DatasetSummary {
    /// Scenes.
    pub scenes: usize,
    /// Ordered (target, referent) pairs.
    pub ordered_pairs: usize,
    /// Pairs x groups.
    pub relationships: usize,
    /// Per group: (name, unknown percent, the paper's percent).
    pub unknown_percent: Vec<(String, f64, f64)>,
    /// Image side.
    pub side: usize,
    /// Seed.
    pub seed: u64,
}

impl DatasetSummary {
    /// Counts unknowns over labelled pairs.
    pub fn of(pairs: &[(u8, u8, shared::RelationSet)], scenes: usize, side: usize, seed: u64) -> DatasetSummary {
        let unknown_percent = BLOCKSWORLD_GROUPS
            .iter()
            .zip(PAPER_UNKNOWN)
            .map(|(&g, paper)| {
                let unknown = pairs.iter().filter(|(_, _, s)| s.get(g).is_none()).count();
                (g.word().to_string(), 100.0 * unknown as f64 / pairs.len().max(1) as f64, paper)
            })
            .collect();
        DatasetSummary {
            scenes,
            ordered_pairs: pairs.len(),
            relationships: pairs.len() * BLOCKSWORLD_GROUPS.len(),
            unknown_percent,
            side,
            seed,
        }
    }

    /// A table for people.
    pub fn table(&self) -> String {
        let mut s = format!(
            "{} scenes, {} ordered pairs, {} relationships (side {}, seed {})\n{:<14} {:>9} {:>8}\n",
            self.scenes, self.ordered_pairs, self.relationships, self.side, self.seed, "group", "unknown", "paper"
        );
        for (g, ours, paper) in &self.unknown_percent {
            s.push_str(&format!("{g:<14} {ours:>8.1}% {paper:>7.0}%\n"));
        }
        s
    }
}

/// Labels and describes a scene's pairs: one [`Frame`] of it.
pub(crate) fn frame_of(scene: &Scene, labeller: &Labeller, image: Image) -> Frame {
    let pairs = labeller.label_scene(scene);
    let descriptions = pairs
        .iter()
        .map(|(t, r, set)| {
            let (t, r) = (scene.object(*t).expect("pair ids"), scene.object(*r).expect("pair ids"));
            describe(t, r, set).unwrap_or_default()
        })
        .collect();
    Frame { image, objects: scene.objects.clone(), moving: 0, labelled: true, pairs, pose: [0.0; 6], descriptions }
}

/// The first random stream of the camera noise (one stream per frame, clear of the
/// scenes' and scripts' streams).
pub(crate) const NOISE_STREAM: u64 = 1 << 40;

/// Writes the BlocksWorld dataset to `out` (camera noise at `noise`); returns its summary.
pub fn write_blocksworld(
    out: &Path,
    scenes: usize,
    seed: u64,
    side: usize,
    config: &LabelConfig,
    noise: SensorNoise,
    show_progress: bool,
) -> Result<DatasetSummary, WorldError> {
    std::fs::create_dir_all(out).map_err(WorldError::io(out))?;
    let placement = Placement::default();
    let labeller = Labeller::new(config, Domain::BlocksWorld);
    let camera = Camera::for_domain(Domain::BlocksWorld, side, side);
    let mut renderer = Renderer::default();
    let bar = if show_progress { progress(scenes as u64, "scenes") } else { ProgressBar::hidden() };
    let mut frames = Vec::with_capacity(scenes);
    for i in 0..scenes {
        let scene = placement.scene(seed, i as u64);
        let mut image = Image::new(side, side);
        renderer.render(&scene, &camera, &mut image);
        noise.apply(&mut image, Domain::BlocksWorld, &mut Rng::new(seed, NOISE_STREAM + i as u64));
        frames.push(frame_of(&scene, &labeller, image));
        bar.inc(1);
    }
    bar.finish();
    write_frames(&out.join("frames.bin"), side, Kind::Dataset, seed, &frames)?;
    let all: Vec<_> = frames.iter().flat_map(|f| f.pairs.iter().copied()).collect();
    let summary = DatasetSummary::of(&all, scenes, side, seed);
    let json = serde_json::to_string_pretty(&summary)?;
    let path = out.join("summary.json");
    std::fs::write(&path, json + "\n").map_err(WorldError::io(&path))?;
    preview(&frames, &out.join("preview.png"))?;
    Ok(summary)
}

/// A 4 x 2 grid of the first scenes, masks outlined in white.
pub(crate) fn preview(frames: &[Frame], path: &Path) -> Result<(), CanvasError> {
    let Some(first) = frames.first() else { return Ok(()) };
    let s = first.image.width;
    let mut canvas = Canvas::new(4 * s, 2 * s, [0, 0, 0]);
    for (k, f) in frames.iter().take(8).enumerate() {
        canvas.blit(&f.image, (k % 4) * s, (k / 4) * s, true);
    }
    canvas.save(path)
}
