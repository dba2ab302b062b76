//! `trainer refit-k`: K refitted on a trained model without retraining. The runtime's
//! forward pass gives `c` for every pair of the dataset's held-out scenes (the training
//! run's split); K is fitted on half of those scenes and its accuracy and unknown rate
//! are measured on the other half, both written into the artifact's `quality`.

use std::path::Path;

use shared::artifact::{Artifact, OwnedArtifact, Quality, upgrade};
use shared::spec::MAX_GROUPS;

use crate::error::EvalError;
use crate::evaluation::runtime_model::fill_input_hwc;
use crate::training::data::Dataset;
use crate::training::k_fit;
use crate::training::latents::Latents;

/// Reads an artifact of this format, or upgrades one of format 2 or 3.
pub(crate) fn read_any(path: &Path) -> Result<OwnedArtifact, EvalError> {
    let bytes = std::fs::read(path).map_err(EvalError::io(path))?;
    upgrade(&bytes).map_err(|source| EvalError::Artifact { path: path.to_path_buf(), source })
}

/// Refits K of `artifact` on `data`'s held-out scenes under `seed`, writes the result to
/// `out` and returns its quality.
pub fn refit(artifact: &Path, data: &Path, seed: u64, out: &Path) -> Result<Quality, EvalError> {
    let mut owned = read_any(artifact)?;
    let ds = Dataset::open(data)?;
    let (_, val) = ds.split(seed);
    let invalid = |source| EvalError::Artifact { path: artifact.to_path_buf(), source };
    let bytes = owned.view().encode_to_vec().map_err(invalid)?;
    let view = Artifact::decode(&bytes).map_err(invalid)?;
    let mut model = crate::evaluation::runtime_model::load_runtime_model(&view, None)?;
    let side = model.side();
    let groups = model.groups();
    let mut buf = vec![0.0f32; side * side * 5];
    let (mut fit, mut test) = (Latents::default(), Latents::default());
    for &i in &val {
        let e = &ds.entries[i];
        let raw = ds.frames.record(e.record);
        let mut z = Vec::with_capacity(e.objects.len());
        for o in &e.objects {
            fill_input_hwc(&raw, o.id, &mut buf);
            z.push(model.encode(&buf));
        }
        let half = if e.scene % 2 == 0 { &mut fit } else { &mut test };
        for p in &e.pairs {
            let c = model.relate(&z[usize::from(p.target)], &z[usize::from(p.referent)]);
            let mut row = [0.0f32; MAX_GROUPS];
            row[..c.len()].copy_from_slice(&c);
            half.c.push(row);
            half.pair_labels.push(p.labels);
            half.pair_applies.push(p.applies);
        }
    }
    let mut k = heapless::Vec::new();
    let (mut acc, mut unknown) = (heapless::Vec::new(), heapless::Vec::new());
    for (g, group) in groups.iter().enumerate() {
        let (c, l) = fit.group(g);
        let kg = k_fit::fit_k(&c, &l)
            .map_err(|m| EvalError::KFit { group: group.word(), label: group.labels()[m.label].name() })?;
        let (tc, tl) = test.group(g);
        let (a, u) = k_fit::scores(&kg, &tc, &tl);
        let _ = acc.push(a);
        let _ = unknown.push(u);
        let _ = k.push(kg);
    }
    owned.gaussians = k;
    owned.quality.group_accuracy = acc;
    owned.quality.group_unknown = unknown;
    owned.quality.pairs = test.pair_labels.iter().filter(|l| l[..groups.len()].iter().any(|&x| x >= 0)).count() as u32;
    crate::training::train::write_artifact(&owned, out)?;
    Ok(owned.quality.clone())
}
