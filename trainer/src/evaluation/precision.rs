//! A reduced-precision instruction set against f32 on one artifact and its demo sets:
//! the largest gap of `z` and of `c` over every object and ordered pair of every frame
//! (each relative to the larger of the f32 vector's largest magnitude and 1), and the
//! demonstrations whose explained plan changes. The bf16 path is held to 1e-2 on both
//! and no changed plan (`trainer precision`, `tests/tests/bf16.rs`, docs/runtime.md).

use runtime_core::Isa;
use shared::artifact::Artifact;
use shared::dataset::DemoSet;
use shared::spec::Z_DIM;

use crate::error::EvalError;
use crate::evaluation::runtime_model::{fill_input_hwc, load_runtime_model};

/// What [`compare_precision`] found.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PrecisionReport {
    /// The set measured.
    pub isa: String,
    /// The f32 set it is measured against.
    pub baseline: String,
    /// Objects encoded (per frame, every visible object).
    pub objects: usize,
    /// Ordered pairs related.
    pub pairs: usize,
    /// The largest gap of `z`, relative.
    pub z_gap: f32,
    /// The largest gap of `c`, relative.
    pub c_gap: f32,
    /// Demonstrations explained.
    pub plans: usize,
    /// Those whose explained plan differs from the baseline's.
    pub plans_changed: Vec<String>,
}

impl PrecisionReport {
    /// Whether the set may stand in for f32: both gaps within `tolerance` and no plan
    /// changed.
    pub fn agrees(&self, tolerance: f32) -> bool {
        self.z_gap <= tolerance && self.c_gap <= tolerance && self.plans_changed.is_empty()
    }
}

fn gap(a: &[f32], b: &[f32]) -> f32 {
    let scale = b.iter().fold(1.0f32, |m, v| m.max(v.abs()));
    a.iter().zip(b).fold(0.0f32, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// Runs `isa` and `baseline` over every frame of `sets` with `art`.
pub fn compare_precision(
    art: &Artifact<'_>,
    sets: &[&DemoSet],
    isa: Isa,
    baseline: Isa,
) -> Result<PrecisionReport, EvalError> {
    let load = |i: Isa| load_runtime_model(art, Some(i)).map_err(EvalError::Model);
    let (mut a, mut b) = (load(isa)?, load(baseline)?);
    let mut report = PrecisionReport {
        isa: isa.name().into(),
        baseline: baseline.name().into(),
        objects: 0,
        pairs: 0,
        z_gap: 0.0,
        c_gap: 0.0,
        plans: 0,
        plans_changed: Vec::new(),
    };
    let mut buf = vec![0.0f32; a.side() * a.side() * 5];
    for set in sets {
        for demo in &set.index.demos {
            for t in 0..demo.frames {
                let raw = set.frames.record(demo.start + t);
                let frame = set.frames.frame(demo.start + t);
                let mut zs: Vec<([f32; Z_DIM], [f32; Z_DIM])> = Vec::new();
                for o in &frame.objects {
                    if fill_input_hwc(&raw, o.id, &mut buf) > 0 {
                        let (za, zb) = (a.encode(&buf), b.encode(&buf));
                        report.z_gap = report.z_gap.max(gap(&za, &zb));
                        zs.push((za, zb));
                    }
                }
                report.objects += zs.len();
                for (i, t) in zs.iter().enumerate() {
                    for r in zs.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, r)| r) {
                        report.c_gap = report.c_gap.max(gap(&a.relate(&t.0, &r.0), &b.relate(&t.1, &r.1)));
                        report.pairs += 1;
                    }
                }
            }
        }
        let with = crate::evaluation::eval::explain_on(art, set, None, isa)?;
        let without = crate::evaluation::eval::explain_on(art, set, None, baseline)?;
        report.plans += with.len();
        report
            .plans_changed
            .extend(with.iter().zip(&without).filter(|(x, y)| x.plan != y.plan).map(|(x, _)| x.name.clone()));
    }
    Ok(report)
}
