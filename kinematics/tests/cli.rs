//! The `kinematics` command line: FK lines agree with the reference vectors, IK lines
//! reach their target, bad lines get an error line and a failing exit status.

mod common;

use std::io::Write;
use std::process::{Command, Stdio};

fn run(args: &[&str], input: &str) -> (i32, Vec<serde_json::Value>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_kinematics"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    let lines = String::from_utf8(out.stdout).unwrap().lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    (out.status.code().unwrap(), lines)
}

#[test]
fn fk_lines_match_the_reference_vectors() {
    let Some(dir) = common::reference_dir() else { return };
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fk_right_arm.json")).unwrap()).unwrap();
    let cases = v["cases"].as_array().unwrap();
    let input: String = cases.iter().take(20).map(|c| format!("{{\"q\": {}}}\n", c["q"])).collect();
    let urdf = dir.join("pr2.urdf");
    let args = [
        "fk",
        "--urdf",
        urdf.to_str().unwrap(),
        "--base",
        "base_link",
        "--tip",
        "r_gripper_tool_frame",
        "--fixed",
        "torso_lift_joint=0.1",
    ];
    let (code, lines) = run(&args, &input);
    assert_eq!(code, 0);
    assert_eq!(lines.len(), 20);
    for (line, case) in lines.iter().zip(cases) {
        for i in 0..3 {
            let d = line["position"][i].as_f64().unwrap() - case["position"][i].as_f64().unwrap();
            assert!(d.abs() < 1e-9);
            for j in 0..3 {
                let d = line["rotation"][i][j].as_f64().unwrap() - case["rotation"][i][j].as_f64().unwrap();
                assert!(d.abs() < 1e-9);
            }
        }
    }
}

#[test]
fn ik_reaches_and_bad_lines_are_reported() {
    // A target made by FK of a known in-limit posture with the default description.
    let (code, fk) =
        run(&["fk", "--fixed", "torso_lift_joint=0.1"], "{\"q\": [-0.3, 0.4, -1.0, -1.2, 0.5, -0.8, 0.2]}\n");
    assert_eq!(code, 0);
    let target = &fk[0];
    let input = format!(
        "{{\"position\": {}, \"rotation\": {}, \"q0\": [0, 0, 0, -0.5, 0, -0.5, 0]}}\nnot json\n{{\"q\": [1]}}\n",
        target["position"], target["rotation"]
    );
    let (code, lines) = run(&["ik", "--fixed", "torso_lift_joint=0.1"], &input);
    assert_eq!(code, 1, "bad lines make the exit status 1");
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[0]["status"], "reached");
    assert!(lines[0]["position_error"].as_f64().unwrap() <= 1e-3);
    assert!(lines[0]["rotation_error"].as_f64().unwrap() <= 1e-2);
    assert_eq!(lines[0]["q"].as_array().unwrap().len(), 7);
    assert!(lines[1]["error"].as_str().unwrap().starts_with("line 2:"));
    assert!(lines[2]["error"].as_str().unwrap().starts_with("line 3:"));
}

#[test]
fn a_bad_chain_is_a_clear_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_kinematics"))
        .args(["fk", "--tip", "no_such_link"])
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no_such_link"));
}

#[test]
fn answers_version() {
    let out = Command::new(env!("CARGO_BIN_EXE_kinematics")).arg("--version").output().unwrap();
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), format!("kinematics {}", env!("CARGO_PKG_VERSION")));
}
