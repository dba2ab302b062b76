//! Recordings, replay and the live view, end to end: a lockstep run of the runtime's
//! cycles (the code the `runtime` binary runs) against the simulator over iceoryx2,
//! recorded to MCAP; the recording replayed without IPC and compared bit for bit; two
//! runs of one seed recording the same messages; the file read by an independent MCAP
//! reader (Python's `mcap`); the viewer channels served over the Foxglove WebSocket
//! protocol to a client.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use hil_sim::{
    Hil, MODEL_GROUPS, MODEL_SIDE, RuntimeThread, load_model, lockstep_config, repeat_over_ipc, trial_setup,
};
use runtime::replay::{RawRecord, Recording, replay};
use runtime::{FaultInjection, RecordOptions, RecordReport, Recorder};
use runtime_core::Model;
use shared::dataset::RobotTask;
use shared::recording::{self, RAW_CHANNELS};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../results/models/robot-full.xnr");

fn model() -> Model<MODEL_SIDE, MODEL_GROUPS> {
    load_model(Path::new(MODEL)).unwrap()
}

fn out_dir(name: &str) -> PathBuf {
    // Kept: a failing replay's recording is there to look at.
    tests::TempDir::new(&format!("recording-{name}")).keep()
}

/// A lockstep run on `prefix`: one "on" task on stream `stream`, with a trajectory
/// fault injected `fault_after` control periods into it when given; recorded to `file`.
fn recorded_run(prefix: &str, file: &Path, stream: u64, fault_after: Option<u64>) -> RecordReport {
    let mut config = lockstep_config(prefix);
    let m = model();
    let recorder = hil_sim::recorder(&mut config, Path::new(MODEL), &m, file).unwrap();
    let inject = Arc::new(FaultInjection::new());
    let mut runtime = RuntimeThread::start_recorded(&config, m, inject.clone(), Some(recorder.clone())).unwrap();
    let arm = config.arm().unwrap();
    let setup = trial_setup(&arm, RobotTask::On, stream, 0).unwrap();
    let mut hil = Hil::new(&config, setup.scene.clone(), setup.q0).unwrap();
    let trial = repeat_over_ipc(&mut hil, &setup, RobotTask::On, stream, 30.0).unwrap();
    assert!(trial.success, "{trial:?}");
    if let Some(after) = fault_after {
        // A second task, with the controller's next trajectory step failing mid-way.
        hil.reset_world(setup.scene.clone(), setup.q0).unwrap();
        hil.held = Some(setup.target);
        hil.run(200).unwrap();
        hil.request(&setup.instruction).unwrap();
        for _ in 0..after {
            hil.step().unwrap();
        }
        inject.trajectory_fault();
        for _ in 0..3000 {
            hil.step().unwrap();
        }
    }
    drop(hil);
    runtime.stop_and_join().unwrap();
    recorder.finish().unwrap()
}

fn count(r: &Recording, topic: &str) -> usize {
    r.records.iter().filter(|x| RAW_CHANNELS[x.channel] == topic).count()
}

#[test]
fn a_recorded_run_with_a_task_and_a_fault_replays_bit_for_bit_and_a_changed_byte_is_found() {
    let dir = out_dir("replay");
    let file = dir.join("run.mcap");
    let report = recorded_run(&format!("xnr-test-{}-rec", std::process::id()), &file, 5000, Some(400));
    assert_eq!(report.dropped, 0);
    let recording = Recording::read(&file).unwrap();
    assert!(count(&recording, recording::TASKS) >= 2, "two task requests");
    assert_eq!(count(&recording, recording::INJECTED), 1, "the injected fault is recorded");
    for (topic, n) in RAW_CHANNELS.iter().zip(report.per_channel) {
        assert_eq!(count(&recording, topic) as u64, n, "{topic}: the file holds what the run wrote");
    }
    let config = recording.config().unwrap();
    let (artifact, hash) = recording.artifact().unwrap();
    assert_eq!(shared::recording::fnv1a64(&std::fs::read(&artifact).unwrap()), hash);
    let isa = runtime_core::Isa::named(recording.isa().unwrap()).unwrap();
    let load = || {
        Model::<MODEL_SIDE, MODEL_GROUPS>::load(
            &shared::artifact::Artifact::decode(&std::fs::read(MODEL).unwrap()).unwrap(),
            isa,
        )
        .unwrap()
    };
    // The fault shows in what the run sent: a brake, counted in the status.
    let last_status = recording.records.iter().rev().find(|x| RAW_CHANNELS[x.channel] == recording::STATUS).unwrap();
    let mut status = shared::messages::RuntimeStatus::default();
    shared::messages::Plain::copy_from_bytes(&mut status, &last_status.payload).unwrap();
    assert!(status.faults.trajectory_errors >= 1, "{status:?}");

    let outputs: usize =
        [recording::COMMANDS, recording::EXPLANATIONS, recording::STATUS].iter().map(|t| count(&recording, t)).sum();
    let r = replay(&config, load(), recording).unwrap();
    assert_eq!(r.first_difference, None, "{r:?}");
    assert_eq!(r.compared.iter().sum::<usize>(), outputs);

    // One bit of one recorded command flipped: the replay names that message and field.
    let mut changed = Recording::read(&file).unwrap();
    let (k, rec): (usize, &mut RawRecord) = changed
        .records
        .iter_mut()
        .filter(|x| RAW_CHANNELS[x.channel] == recording::COMMANDS)
        .enumerate()
        .nth(1234)
        .unwrap();
    let offset = 16 + 8 * 3; // position[3]'s lowest byte, after the stamp.
    rec.payload[offset] ^= 1;
    let now = rec.header.now_ns;
    let r = replay(&config, load(), changed).unwrap();
    let d = r.first_difference.unwrap();
    assert_eq!((d.topic, d.index, d.now_ns), (recording::COMMANDS, k, now));
    assert!(d.field.starts_with("position[3]: recorded"), "{d}");
    assert_eq!(r.differences, 1);
}

#[test]
fn two_runs_of_one_seed_record_the_same_messages() {
    let dir = out_dir("twice");
    let prefix = format!("xnr-test-{}-twice", std::process::id());
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    recorded_run(&prefix, &a, 5001, None);
    recorded_run(&prefix, &b, 5001, None);
    let (a, b) = (Recording::read(&a).unwrap(), Recording::read(&b).unwrap());
    assert!(count(&a, recording::TASKS) == 1 && count(&a, recording::COMMANDS) > 1000, "{} records", a.records.len());
    assert_eq!(a.records.len(), b.records.len());
    for (x, y) in a.records.iter().zip(&b.records) {
        assert_eq!(x, y, "{} at {} ns", RAW_CHANNELS[x.channel], x.header.now_ns);
    }
}

/// Python and its `mcap` package, or why not.
fn python_mcap() -> Result<(), String> {
    let out = std::process::Command::new("python3")
        .args(["-c", "import mcap.reader"])
        .output()
        .map_err(|e| format!("python3: {e}"))?;
    if out.status.success() { Ok(()) } else { Err(String::from_utf8_lossy(&out.stderr).trim().to_string()) }
}

#[test]
fn an_independent_reader_accepts_the_recording() {
    if let Err(why) = python_mcap() {
        let msg = format!("the independent MCAP reader needs Python's `mcap` (pip install mcap): {why}");
        assert!(std::env::var_os("XNR_REQUIRE_MCAP_READER").is_none(), "{msg}");
        eprintln!("skipped: {msg}");
        return;
    }
    let dir = out_dir("reader");
    let file = dir.join("run.mcap");
    let report = recorded_run(&format!("xnr-test-{}-reader", std::process::id()), &file, 5002, None);
    let expected: serde_json::Map<String, serde_json::Value> =
        RAW_CHANNELS.iter().zip(report.per_channel).map(|(t, n)| (t.to_string(), n.into())).collect();
    let expected_file = dir.join("expected.json");
    std::fs::write(&expected_file, serde_json::Value::Object(expected).to_string()).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/read_recording.py");
    let out = std::process::Command::new("python3").arg(script).arg(&file).arg(&expected_file).output().unwrap();
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{summary}{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    // The viewer channels carry one image per frame and one joint state per cycle.
    let n = |t: &str| v["counts"][t].as_u64().unwrap_or(0);
    assert_eq!(n("/camera/rgb"), n(recording::FRAMES));
    assert_eq!(n("/joints/state"), n(recording::JOINT_STATES));
    assert!(n("/tf") > 0 && n("/explain/plan") > 0);
}

/// Reads frames until `want` says done.
fn read_until<S: std::io::Read + std::io::Write>(
    ws: &mut tungstenite::WebSocket<S>,
    mut want: impl FnMut(&tungstenite::Message) -> bool,
) {
    loop {
        let m = ws.read().unwrap();
        if want(&m) {
            return;
        }
    }
}

#[test]
fn the_live_view_serves_a_subscribed_channel_over_the_foxglove_protocol() {
    use tungstenite::client::IntoClientRequest;

    let config = lockstep_config(&format!("xnr-test-{}-live", std::process::id()));
    let options =
        RecordOptions { live: Some(("127.0.0.1".into(), 0)), groups: MODEL_GROUPS, ..RecordOptions::default() };
    let recorder = Arc::new(Recorder::start::<MODEL_SIDE>(options).unwrap());
    let port = recorder.live_port().unwrap();
    let inject = Arc::new(FaultInjection::new());
    let mut runtime = RuntimeThread::start_recorded(&config, model(), inject, Some(recorder.clone())).unwrap();
    let got = Arc::new(AtomicBool::new(false));
    let g = got.clone();
    let client = std::thread::spawn(move || {
        let mut request = format!("ws://127.0.0.1:{port}/").into_client_request().unwrap();
        request.headers_mut().insert("sec-websocket-protocol", "foxglove.sdk.v1".parse().unwrap());
        let (mut ws, response) = tungstenite::connect(request).unwrap();
        assert_eq!(response.headers()["sec-websocket-protocol"], "foxglove.sdk.v1");
        // The advertisement lists the viewer channels, never the raw ones.
        let mut channel = None;
        read_until(&mut ws, |m| {
            let tungstenite::Message::Text(t) = m else { return false };
            let v: serde_json::Value = serde_json::from_str(t).unwrap();
            if v["op"] != "advertise" {
                return false;
            }
            for c in v["channels"].as_array().unwrap() {
                assert!(!c["topic"].as_str().unwrap().starts_with("/runtime/"), "{c}");
                if c["topic"] == "/joints/state" {
                    assert_eq!(c["schemaName"], "foxglove.JointStates");
                    channel = c["id"].as_u64();
                }
            }
            channel.is_some()
        });
        let subscribe = serde_json::json!({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": channel}]});
        ws.send(tungstenite::Message::Text(subscribe.to_string().into())).unwrap();
        // A message data frame: opcode 1, the subscription id, a log time, the payload.
        read_until(&mut ws, |m| {
            let tungstenite::Message::Binary(b) = m else { return false };
            b.len() > 13 && b[0] == 1 && u32::from_le_bytes([b[1], b[2], b[3], b[4]]) == 7
        });
        g.store(true, Ordering::Release);
    });
    let arm = config.arm().unwrap();
    let setup = trial_setup(&arm, RobotTask::On, 5003, 0).unwrap();
    let mut hil = Hil::new(&config, setup.scene.clone(), setup.q0).unwrap();
    for _ in 0..60_000 {
        if got.load(Ordering::Acquire) || client.is_finished() {
            break;
        }
        hil.step().unwrap();
        std::thread::sleep(std::time::Duration::from_micros(200));
    }
    client.join().unwrap();
    assert!(got.load(Ordering::Acquire), "no joint state arrived on the subscription");
    drop(hil);
    runtime.stop_and_join().unwrap();
    recorder.finish().unwrap();
}
