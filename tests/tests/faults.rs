//! The fault campaign (`hil-sim faults --out DIR`), run whole as CI's version of it:
//! every fault of the safety issue ends at rest or holding with no limit violation by
//! the simulator's derivative checker, a fault that must stop the arm stops it within
//! the safe-stop bound, and `faults.json` and `faults.md` are written.

use std::path::Path;

#[test]
fn every_fault_ends_at_rest_or_holding_within_the_limits() {
    let out = tests::TempDir::new("faults");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../results/models/robot-full.xnr");
    let prefix = format!("xnr-test-{}-faults", std::process::id());
    let outcomes = hil_sim::run_fault_campaign(&model, out.path(), &prefix).unwrap();
    assert_eq!(outcomes.len(), 18);
    for o in &outcomes {
        assert!(o.ok, "{o:?}");
        assert_eq!(o.violations, 0, "{o:?}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("faults.json")).unwrap()).unwrap();
    assert_eq!(json.as_array().map(Vec::len), Some(18));
    let table = std::fs::read_to_string(out.path().join("faults.md")).unwrap();
    assert!(table.contains("restart/simulator-while-moving"), "{table}");
    // The faults that must stop the arm did, within the bound.
    for o in outcomes.iter().filter(|o| o.stops_the_arm) {
        assert!(o.time_to_rest_s.is_some_and(|t| t <= o.bound_s), "{o:?}");
    }
}
