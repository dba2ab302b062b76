//! The bf16 path of the whole model (`Isa::Avx512Bf16`: the convolutions in bf16, the
//! rest in f32) against f32 on the shipped BlocksWorld model and a chained demo set
//! with camera noise: it must really run in bf16 (z differs from f32) and stay near it
//! (a wrongly packed layer is off by the size of the values, not by bf16's rounding),
//! and `auto` must never choose it, whatever the report says. Whether it agrees within
//! the 1e-2 tolerance and with no plan changed is measured (`trainer precision`,
//! docs/runtime.md), not assumed: here it does not, so it stays opt-in. Runs where the
//! processor has AVX-512 BF16 (the portable emulation would take minutes); says why it
//! skips elsewhere.

use runtime_core::Isa;
use shared::artifact::Artifact;
use shared::dataset::{DemoSet, SetKind};
use world::{SetOptions, write_set};

#[test]
fn bf16_runs_near_f32_on_the_shipped_model_and_is_never_the_default() {
    assert_ne!(Isa::detect(), Isa::Avx512Bf16, "auto never picks the reduced precision");
    if !Isa::Avx512Bf16.available() {
        eprintln!("skipped: this processor has no AVX-512 BF16 (the kernels' bf16 tests run everywhere)");
        return;
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../results/models/blocksworld-full.xnr");
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let art = Artifact::decode(&bytes).unwrap();
    let dir = tests::TempDir::new("bf16");
    let out = dir.join("chained");
    write_set(&out, &SetOptions::new(SetKind::Chained, 5, 64)).unwrap();
    let set = DemoSet::open(&out).unwrap();
    let r = trainer::compare_precision(&art, &[&set], Isa::Avx512Bf16, Isa::Avx512).unwrap();
    eprintln!("{r:?}");
    assert!(r.objects > 1000 && r.pairs > 1000, "every frame's objects and pairs: {r:?}");
    assert!(r.z_gap > 0.0, "bf16 really ran");
    // bf16 keeps 8 bits of mantissa; through five layers the gaps measured are 0.3-3 %
    // of the largest value. Ten times that is a broken path, not rounding.
    assert!(r.z_gap < 0.1 && r.c_gap < 0.3, "{r:?}");
    assert_eq!(r.plans, set.index.demos.len());
}
