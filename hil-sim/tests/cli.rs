//! The `hil-sim` commands: dataset, demos, inspect and render-demo work as the README
//! says, and bad arguments fail with a message naming what was wrong.

use std::process::Command;

fn hil(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hil-sim")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

fn tmp(name: &str) -> testkit::TempDir {
    testkit::TempDir::new(&format!("cli-{name}"))
}

#[test]
fn dataset_then_inspect() {
    let out = tmp("ds");
    let o = out.to_str().unwrap();
    let (ok, stdout, stderr) =
        hil(&["dataset", "blocksworld", "--scenes", "6", "--seed", "3", "--side", "32", "--out", o]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("6 scenes, 72 ordered pairs, 432 relationships"), "{stdout}");
    assert!(stdout.contains("paper"), "the summary prints the paper's figures beside ours");
    for f in ["frames.bin", "summary.json", "preview.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scenes"], 6);
    let (ok, stdout, _) = hil(&["inspect", o]);
    assert!(ok && stdout.contains("Dataset, 6 frames at 32x32, seed 3"), "{stdout}");
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn demos_inspect_and_render() {
    let out = tmp("demos");
    let o = out.to_str().unwrap();
    let (ok, stdout, stderr) = hil(&["demos", "chained", "--seed", "1", "--side", "32", "--out", o]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("24 demos"), "{stdout}");
    let (ok, stdout, _) = hil(&["inspect", o]);
    assert!(ok && stdout.contains("c-shape-0") && stdout.contains("(occluded)"), "{stdout}");
    let png = out.join("strip.png");
    let (ok, _, stderr) = hil(&["render-demo", o, "--demo", "jump-over-2", "--out", png.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let (ok, _, stderr) = hil(&["render-demo", o, "--demo", "no-such-demo"]);
    assert!(!ok && stderr.contains("no-such-demo"), "{stderr}");
    // Not a terminal: the error is a JSON-lines log event.
    assert!(stderr.lines().any(|l| l.starts_with('{') && l.contains(r#""level":"ERROR""#)), "{stderr}");
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn scripts_files_round_trip_and_a_bad_one_is_refused_by_field_with_nothing_written() {
    let out = tmp("scripts");
    let file = out.join("drawn.json");
    let (a, b) = (out.join("drawn"), out.join("again"));
    let f = file.to_str().unwrap();
    let (ok, _, stderr) =
        hil(&["demos", "chained", "--seed", "2", "--side", "32", "--out", a.to_str().unwrap(), "--write-scripts", f]);
    assert!(ok, "{stderr}");
    let (ok, _, stderr) =
        hil(&["demos", "chained", "--seed", "2", "--side", "32", "--out", b.to_str().unwrap(), "--scripts", f]);
    assert!(ok, "{stderr}");
    assert!(std::fs::read(a.join("frames.bin")).unwrap() == std::fs::read(b.join("frames.bin")).unwrap());
    let text = std::fs::read_to_string(&file).unwrap().replacen("\"jump-over\"", "\"jump-under\"", 1);
    let bad = out.join("bad.json");
    std::fs::write(&bad, text).unwrap();
    let never = out.join("never");
    let (ok, _, stderr) =
        hil(&["demos", "chained", "--out", never.to_str().unwrap(), "--scripts", bad.to_str().unwrap()]);
    assert!(!ok && stderr.contains("demos[16].behaviour") && stderr.contains("jump-under"), "{stderr}");
    assert!(!never.exists(), "nothing of a refused file is recorded");
    let (ok, _, stderr) = hil(&["demos", "chained", "--style", "wavy", "--out", never.to_str().unwrap()]);
    assert!(!ok && stderr.contains("wavy"), "{stderr}");
    std::fs::remove_dir_all(out).ok();
}

#[test]
fn bad_arguments_name_what_is_wrong() {
    let (ok, _, stderr) = hil(&["dataset", "clevr", "--out", "/tmp/never"]);
    assert!(!ok && stderr.contains("clevr"), "{stderr}");
    let (ok, _, stderr) = hil(&["demos", "wobbly", "--out", "/tmp/never"]);
    assert!(!ok && stderr.contains("wobbly"), "{stderr}");
    let (ok, _, stderr) = hil(&[
        "dataset",
        "blocksworld",
        "--scenes",
        "1",
        "--out",
        "/tmp/never",
        "--labels",
        "/nonexistent/labels.toml",
    ]);
    assert!(!ok && stderr.contains("/nonexistent/labels.toml"), "{stderr}");
    let (ok, _, stderr) = hil(&["inspect", "/nonexistent/set"]);
    assert!(!ok && stderr.contains("/nonexistent/set"), "{stderr}");
}

#[test]
fn answers_version() {
    let (ok, out, err) = hil(&["--version"]);
    assert!(ok, "{err}");
    assert_eq!(out.trim(), format!("hil-sim {}", env!("CARGO_PKG_VERSION")));
}
