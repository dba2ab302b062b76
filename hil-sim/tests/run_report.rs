//! `hil-sim run --report FILE`: a lockstep run against the in-process runtime writes its
//! results as JSON, naming the perception source it ran with; a source that does not
//! exist, or one set for a runtime process, is refused by name.

use std::process::Command;

fn hil_sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hil-sim"))
}

#[test]
fn a_lockstep_run_writes_its_report_naming_the_perception_source() {
    let out = testkit::TempDir::new("run-report");
    let report = out.join("run.json");
    let prefix = format!("xnr-run-report-{}", std::process::id());
    let run = hil_sim()
        .args(["run", "--trials", "1", "--prefix", &prefix, "--perception-source", "segmenter", "--in-process"])
        .arg(hil_sim::shipped_robot_model())
        .arg("--report")
        .arg(&report)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&run.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    assert_eq!(r["perception_source"], "segmenter", "{r}");
    assert_eq!(r["trials"].as_array().unwrap().len(), 3, "one trial per task: {r}");
    for task in ["on", "facing", "in"] {
        let rate = r["success"][task].as_f64().unwrap_or(-1.0);
        assert!((0.0..=1.0).contains(&rate), "{task}: {r}");
    }
    assert!(r["runtime_status"]["perception_cycles"].as_u64().unwrap() > 0, "{r}");
}

#[test]
fn a_perception_source_is_a_known_word_for_the_in_process_runtime() {
    let run = hil_sim()
        .args(["run", "--perception-source", "oracle", "--in-process"])
        .arg(hil_sim::shipped_robot_model())
        .output()
        .unwrap();
    assert!(!run.status.success());
    let e = String::from_utf8_lossy(&run.stderr);
    assert!(e.contains("oracle") && e.contains("segmenter"), "{e}");
    let run = hil_sim().args(["run", "--perception-source", "given"]).output().unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("perception.source"));
}
