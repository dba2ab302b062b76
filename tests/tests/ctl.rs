//! `runtime-ctl` against a lockstep runtime: the simulator steps the world on this
//! thread while the client, a separate process, sends a task as text and waits for its
//! outcome, echoes the status as JSON lines, tells whether a configuration file is what
//! the robot runs, and lists the services with their nodes.

use std::path::PathBuf;
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use hil_sim::{Hil, RuntimeThread, load_model, lockstep_config, trial_setup};
use shared::dataset::RobotTask;

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../results/models/robot-full.xnr");

/// The client binary, built beside this test's own executable by `cargo test
/// --workspace` (a binary of another package has no `CARGO_BIN_EXE_` here).
fn ctl() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().and_then(|d| d.parent()).unwrap();
    let bin = dir.join("runtime-ctl");
    assert!(bin.exists(), "{} not built (cargo test --workspace builds it)", bin.display());
    bin
}

fn spawn(prefix: &str, args: &[&str]) -> Child {
    Command::new(ctl())
        .args(["--prefix", prefix])
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("runtime-ctl starts")
}

/// Steps the simulator until `child` exits (at most `limit` of wall clock).
fn step_until_exit(hil: &mut Hil, child: Child, limit: Duration) -> Output {
    let mut child = child;
    let deadline = Instant::now() + limit;
    while child.try_wait().unwrap().is_none() {
        assert!(Instant::now() < deadline, "runtime-ctl did not finish in {limit:?}");
        for _ in 0..20 {
            hil.step().unwrap();
        }
        std::thread::yield_now();
    }
    child.wait_with_output().unwrap()
}

#[test]
fn the_client_sends_a_task_waits_for_its_outcome_echoes_status_and_lists_services() {
    let prefix = format!("xnr-test-{}-ctl", std::process::id());
    let mut config = lockstep_config(&prefix);
    // Absolute, so the file below loads to the same configuration.
    config.model.artifact = MODEL.into();
    let dir = tests::TempDir::new("ctl");
    let file = dir.join("ctl.toml");
    std::fs::write(&file, toml::to_string(&config).unwrap()).unwrap();
    let _runtime = RuntimeThread::start(&config, load_model(std::path::Path::new(MODEL)).unwrap()).unwrap();
    let s = trial_setup(&config.arm().unwrap(), RobotTask::On, 5000, 0).unwrap();
    let mut hil = Hil::new(&config, s.scene.clone(), s.q0).unwrap();
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    hil.held = Some(s.target);
    hil.run(150).unwrap();

    let status =
        step_until_exit(&mut hil, spawn(&prefix, &["--json", "status", "--count", "3"]), Duration::from_secs(60));
    let text = String::from_utf8_lossy(&status.stdout);
    assert!(status.status.success(), "{text}{}", String::from_utf8_lossy(&status.stderr));
    assert_eq!(text.lines().count(), 3, "{text}");
    assert!(text.lines().all(|l| l.starts_with(r#"{"sequence":"#) && l.contains(r#""mode":"explaining""#)), "{text}");

    let task = spawn(&prefix, &["--json", "task", &s.instruction, "--timeout", "120"]);
    let out = step_until_exit(&mut hil, task, Duration::from_secs(300));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "exit {:?}: {text}{}", out.status, String::from_utf8_lossy(&out.stderr));
    assert!(text.contains(r#""outcome":"holds""#), "{text}");
    assert!(hil.status.unwrap().task_outcome() == Some(shared::messages::TaskOutcome::Holds));

    // A statement is no command: the runtime refuses it, and the client says so and why.
    let refused = spawn(&prefix, &["task", "the red cube is on the blue cup"]);
    let out = step_until_exit(&mut hil, refused, Duration::from_secs(60));
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(2), "{text}");
    assert!(text.contains("refused: the instruction is a statement, not a command"), "{text}");
    // As JSON, the reason of an unmatched description names the objects in view.
    let refused = spawn(&prefix, &["--json", "task", "put the green sphere on the purple cup"]);
    let out = step_until_exit(&mut hil, refused, Duration::from_secs(60));
    let text = String::from_utf8_lossy(&out.stdout);
    let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("{e}: {text}"));
    assert_eq!(v["outcome"], "refused", "{text}");
    let why = v["why"].as_str().unwrap_or_default();
    assert!(why.contains("matches no object in view") && why.contains("object"), "{text}");

    // The file is what runs; the defaults (real-time clock) are not.
    let same = step_until_exit(
        &mut hil,
        spawn(&prefix, &["--config", file.to_str().unwrap(), "config"]),
        Duration::from_secs(60),
    );
    let text = String::from_utf8_lossy(&same.stdout);
    assert_eq!(same.status.code(), Some(0), "{text}");
    assert!(text.contains("runs this configuration") && text.contains("clock = \"lockstep\""), "{text}");
    let other = step_until_exit(&mut hil, spawn(&prefix, &["config"]), Duration::from_secs(60));
    assert_eq!(other.status.code(), Some(1), "{}", String::from_utf8_lossy(&other.stdout));
    let _ = std::fs::remove_file(&file);

    let list = spawn(&prefix, &["services"]).wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&list.stdout);
    assert!(list.status.success(), "{text}");
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("{prefix}/arm/command ")))
        .unwrap_or_else(|| panic!("no command service listed: {text}"));
    assert!(line.contains("runtime") && line.contains("hil-sim"), "both ends are on it: {line}");
}
