//! `trainer inspect FILE`: what an artifact is: its metadata, shapes, vocabulary,
//! the held-out accuracy per concept group and object head, K and the pose regressor.

use std::fmt::Write as _;

use shared::artifact::Artifact;

/// The report for an encoded artifact, or the decoding error naming what was wrong.
pub fn artifact_report(bytes: &[u8]) -> Result<String, shared::artifact::ArtifactError> {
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
    let _ = match m.loss_weights {
        Some(w) => writeln!(
            s,
            "loss weights: alpha {} (R), beta {} (KL), gamma_obj {}, gamma_rel {}",
            w.alpha, w.beta, w.gamma_obj, w.gamma_rel
        ),
        None => writeln!(s, "loss weights: not recorded (upgraded from a format before 4)"),
    };
    shapes(&mut s, &a);
    let _ = writeln!(s, "held-out labelled pairs: {}", a.quality.pairs);
    group_table(&mut s, &a);
    for (k, attr) in a.vocabulary.object_heads.iter().enumerate() {
        let acc = a.quality.object_accuracy.get(k).map_or("-".to_string(), |v| format!("{v:.3}"));
        let form = if a.object_heads.get(k).is_some_and(|h| h.inputs == 2) { " (quadratic)" } else { "" };
        let _ = writeln!(
            s,
            "object head z[{}] {:<8} accuracy {}{form}",
            shared::spec::attribute_dim(*attr),
            attr.word(),
            acc
        );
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

/// The input and latent shapes and the parameter count.
fn shapes(s: &mut String, a: &Artifact<'_>) {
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
}

/// Per concept group: held-out accuracy and unknown rate, K's components.
fn group_table(s: &mut String, a: &Artifact<'_>) {
    let _ = writeln!(
        s,
        "{:<14} {:>9} {:>8}  {:>28}  {:>28}  unknown (mean, std, weight)",
        "group", "accuracy", "unknown", "K label 0 (mean, std, weight)", "K label 1 (mean, std, weight)"
    );
    let rate = |v: Option<&f32>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    for (g, group) in a.vocabulary.groups.iter().enumerate() {
        let k = &a.gaussians[g];
        let [l0, l1] = group.labels();
        let n = |r: shared::Relation, c: &shared::artifact::Normal| {
            format!("{:>10} {:>7.3} {:>6.3} {:>5.2}", r.name(), c.mean, c.std, c.weight)
        };
        let _ = writeln!(
            s,
            "{:<14} {:>9} {:>8}  {}  {}  {}",
            group.word(),
            rate(a.quality.group_accuracy.get(g)),
            rate(a.quality.group_unknown.get(g)),
            n(l0, &k.labels[0]),
            n(l1, &k.labels[1]),
            k.unknown
                .iter()
                .map(|u| format!("({:.2}, {:.2}, {:.2})", u.mean, u.std, u.weight))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
}
