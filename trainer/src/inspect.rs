//! `trainer inspect FILE`: what an artifact is: its metadata, shapes, vocabulary,
//! the held-out accuracy per concept group and object head, K and the pose regressor.

use std::fmt::Write as _;

use shared::artifact::Artifact;

/// The report for an encoded artifact, or the decoding error naming what was wrong.
pub fn report(bytes: &[u8]) -> Result<String, shared::artifact::ArtifactError> {
    let a = Artifact::decode(bytes)?;
    let mut s = String::new();
    let m = &a.meta;
    let _ = writeln!(s, "artifact: {} bytes, format version {}", bytes.len(), shared::artifact::FORMAT_VERSION);
    let _ = writeln!(
        s,
        "trained: profile {}, ablation {}, {} epochs, seed {}, data {}, source {}",
        m.profile,
        m.ablation.name(),
        m.epochs,
        m.seed,
        m.dataset_id,
        m.source_revision
    );
    let sh = &a.shape;
    let _ =
        writeln!(s, "shapes: {0} x {0} x {1} input, |z| = {2}, |c| = {3}", sh.side, sh.channels, sh.z_dim, sh.groups);
    let params: usize = a.encoder.convs.iter().map(|c| c.weight.len() + c.bias.len()).sum::<usize>()
        + [&a.encoder.fc, &a.encoder.mu, &a.encoder.ln_var]
            .iter()
            .map(|d| d.weight.len() + d.bias.len())
            .sum::<usize>()
        + a.operators
            .iter()
            .map(|o| [&o.hidden, &o.mu, &o.ln_var].iter().map(|d| d.weight.len() + d.bias.len()).sum::<usize>())
            .sum::<usize>();
    let _ = writeln!(s, "parameters (encoder + operators): {params}");
    let _ = writeln!(s, "held-out labelled pairs: {}", a.quality.pairs);
    let _ = writeln!(
        s,
        "{:<14} {:>9}  {:>22}  {:>22}",
        "group", "accuracy", "K label 0 (mean, std)", "K label 1 (mean, std)"
    );
    for (g, group) in a.vocabulary.groups.iter().enumerate() {
        let acc = a.quality.group_accuracy.get(g).map_or("-".to_string(), |v| format!("{v:.3}"));
        let k = &a.gaussians[g];
        let [l0, l1] = group.labels();
        let _ = writeln!(
            s,
            "{:<14} {:>9}  {:>8} {:>6.3} {:>6.3}  {:>8} {:>6.3} {:>6.3}  unknown: {}",
            group.word(),
            acc,
            l0.name(),
            k.labels[0].mean,
            k.labels[0].std,
            l1.name(),
            k.labels[1].mean,
            k.labels[1].std,
            k.unknown.iter().map(|n| format!("({:.2}, {:.2})", n.mean, n.std)).collect::<Vec<_>>().join(" ")
        );
    }
    for (k, attr) in a.vocabulary.object_heads.iter().enumerate() {
        let acc = a.quality.object_accuracy.get(k).map_or("-".to_string(), |v| format!("{v:.3}"));
        let _ =
            writeln!(s, "object head z[{}] {:<8} accuracy {}", shared::spec::attribute_dim(*attr), attr.word(), acc);
    }
    let mv = &a.movement;
    let _ = writeln!(s, "movement: S_stat {:?}, S_mov {:?}", mv.stationary.as_slice(), mv.moving.as_slice());
    match &a.pose {
        Some(p) => {
            let _ = writeln!(
                s,
                "pose regressor: {} -> {} -> {} -> {}; output mean {:?} std {:?}",
                p.layers[0].inputs,
                p.layers[0].outputs,
                p.layers[1].outputs,
                p.layers[2].outputs,
                p.out_mean,
                p.out_std
            );
        }
        None => {
            let _ = writeln!(s, "pose regressor: none (run `trainer train-pose`)");
        }
    }
    Ok(s)
}
