//! The README's first command: `hil-sim demo` runs with the shipped robot model over
//! iceoryx2, explains a demo per task, repeats the tasks, and writes a report that
//! parses with the keys.

use std::process::Command;

#[test]
fn demo_runs_and_writes_its_report() {
    let out = testkit::TempDir::new("demo");
    let run = Command::new(env!("CARGO_BIN_EXE_hil-sim"))
        .args(["demo", "--trials", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&run.stderr));
    assert!(stdout.contains("iceoryx2"), "the demo says how it runs: {stdout}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["complete"], true);
    for task in ["on", "facing", "in"] {
        let rate = report["success"][task].as_f64().unwrap_or(-1.0);
        assert!((0.0..=1.0).contains(&rate), "{task}: {report}");
        assert!(!report["tasks"][task]["explained_plan"].as_array().unwrap().is_empty(), "{task}: nothing explained");
        assert_eq!(report["tasks"][task]["plan_agrees"], true, "{task}: the explained plan is not the ground truth");
        assert!(out.join(format!("{task}-demo.png")).is_file());
    }
    assert_eq!(report["trials"].as_array().unwrap().len(), 6);
    // The trained model repeats most trials (a random one would place objects anywhere).
    let ok = report["trials"].as_array().unwrap().iter().filter(|t| t["success"] == true).count();
    assert!(ok >= 3, "{ok} of 6 trials succeeded: {report}");
    assert!(report["timing"]["control_cycle_ns"]["median"].as_u64().unwrap() > 0);
    // The runtime on the other end of the services ran the cycles the report counts.
    let cycles = report["runtime_status"]["control_cycles"].as_u64().unwrap();
    assert!(cycles > 1000, "{report}");
    assert_eq!(report["runtime_status"]["rejected_frames"], 0);
    // Both perception sources ran the same stages; the default is named.
    let default = report["perception_source"].as_str().unwrap();
    for source in ["given", "segmenter"] {
        let by = &report["by_source"][source];
        assert_eq!(by["source"], source, "{report}");
        for task in ["on", "facing", "in"] {
            let rate = by["success"][task].as_f64().unwrap_or(-1.0);
            assert!((0.0..=1.0).contains(&rate), "{source} {task}: {by}");
            assert!(by["plan_agrees"][task].is_boolean(), "{source} {task}: {by}");
            assert!(by["explained_plan"][task].is_array(), "{source} {task}: {by}");
        }
        assert!(by["runtime_status"]["perception_cycles"].as_u64().unwrap() > 0, "{by}");
    }
    assert_eq!(report["by_source"][default]["success"], report["success"]);
    for task in ["on", "facing", "in"] {
        assert_eq!(report["by_source"][default]["explained_plan"][task], report["tasks"][task]["explained_plan"]);
    }
    // Detection against the simulator's truth, on the shown demos, both sources.
    for source in ["segmenter", "given"] {
        let d = &report["detection"][source];
        for key in ["mean_iou", "object_recall", "object_precision", "grounding_accuracy"] {
            let v = d[key].as_f64().unwrap_or(-1.0);
            assert!((0.0..=1.0).contains(&v), "{source} {key}: {d}");
        }
        assert!(d["id_switches_per_100_frames"].as_f64().unwrap() >= 0.0, "{d}");
        assert!(d["attribute_accuracy"]["colour"].is_number(), "{d}");
        assert!(d["frames"].as_u64().unwrap() > 200, "three demos' frames: {d}");
    }
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn unknown_options_are_refused() {
    let run = Command::new(env!("CARGO_BIN_EXE_hil-sim")).args(["demo", "--fast"]).output().unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("--fast"));
}
