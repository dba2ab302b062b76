//! The README's first command: `hil-sim demo` runs, says it is partial, and writes a
//! report that parses.

use std::process::Command;

#[test]
fn demo_runs_and_writes_its_report() {
    let out = std::env::temp_dir().join(format!("xnr-demo-{}", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_hil-sim")).args(["demo", "--out"]).arg(&out).output().unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&run.stderr));
    assert!(stdout.contains("partial"), "the demo says what it is: {stdout}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["complete"], false);
    for task in ["on", "facing", "in"] {
        assert_eq!(report["tasks"][task]["relation_holds_at_end"], true, "{task}: {report}");
        assert_eq!(report["tasks"][task]["final_pose_reached"], true, "{task}: {report}");
        assert!(out.join(format!("{task}-demo.png")).is_file());
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn unknown_options_are_refused() {
    let run = Command::new(env!("CARGO_BIN_EXE_hil-sim")).args(["demo", "--fast"]).output().unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("--fast"));
}
