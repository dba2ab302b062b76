//! The closed loop over iceoryx2 in lockstep: the runtime's cycles (the code the
//! `runtime` binary runs) on one thread, the simulator on the test's, talking only
//! through shared-memory services under a prefix unique to the test. The simulator
//! checks every command of every test against position, velocity, acceleration and jerk
//! limits (`Hil::step` fails on a violation), so each test also asserts that.

use std::path::Path;

use hil_sim::{FrameFault, Hil};
use hil_sim::{MODEL_GROUPS, MODEL_SIDE, load_model};
use hil_sim::{RuntimeThread, TrialSetup, lockstep_config, repeat_over_ipc, runtime_mode, trial_setup};
use runtime::config::Config;
use runtime_core::Isa;
use runtime_core::Model;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::dataset::RobotTask;
use shared::messages::{FaultCode, RuntimeMode};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../results/models/robot-full.xnr");

fn prefix(name: &str) -> String {
    format!("xnr-test-{}-{name}", std::process::id())
}

fn model() -> Model<MODEL_SIDE, MODEL_GROUPS> {
    load_model(Path::new(MODEL)).unwrap()
}

fn setup(config: &Config, task: RobotTask, stream: u64) -> (Hil, TrialSetup) {
    let arm = config.arm().unwrap();
    let s = trial_setup(&arm, task, stream, 0).unwrap();
    let hil = Hil::new(config, s.scene.clone(), s.q0).unwrap();
    (hil, s)
}

#[test]
fn lockstep_schedule_is_exact() {
    let config = lockstep_config(&prefix("schedule"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::On, 5000);
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    let mut frames = 0;
    for tick in 1..=2000u64 {
        let cmd = hil.step().unwrap();
        // One command per period, stamped for the end of that period.
        assert_eq!(cmd.stamp.timestamp_ns, (tick + 1) * 1_000_000);
        assert_eq!(cmd.stamp.sequence, tick);
        if hil.frame_ticks.back() == Some(&tick) {
            frames += 1;
            // The frame of this period was explained before this period's command.
            let e = hil.explanation.unwrap();
            assert_eq!(e.frame_sequence, frames, "tick {tick}");
            assert_eq!(hil.explanations, frames);
        }
        if tick % 100 == 0 {
            // The status of this cycle came with its command.
            let st = hil.status.unwrap();
            assert_eq!(st.control_cycles, tick);
            assert_eq!(st.perception_cycles, frames);
            assert_eq!(st.control_overruns, 0);
        }
    }
    // 30 Hz of 1 kHz: 60 frames in 2 s, on the periods floor(30 t / 1000) advances.
    assert_eq!(frames, 60);
    let expected: Vec<u64> = (1..=2000u64).filter(|&t| (t * 30) / 1000 > ((t - 1) * 30) / 1000).collect();
    assert_eq!(hil.frame_ticks.iter().copied().collect::<Vec<_>>(), expected);
    // Holding still: nothing asked, the arm at rest where it started.
    assert_eq!(runtime_mode(&hil), Some(RuntimeMode::Explaining));
    assert!(hil.at_rest());
}

#[test]
fn explain_and_repeat_a_task_over_ipc() {
    let config = lockstep_config(&prefix("repeat"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::In, 5200);
    let trial = repeat_over_ipc(&mut hil, &s, RobotTask::In, 5200, 10.0).unwrap();
    assert!(trial.commands > 1000, "{trial:?}");
    assert!(trial.failure.is_none() || !trial.failure.as_deref().unwrap().contains("refused"), "{trial:?}");
    // The runtime explained what it saw, with the pairs of both objects in view.
    let e = hil.explanation.unwrap();
    assert!(e.pairs().iter().any(|p| p.target == 1 && p.referent == 2), "{e:?}");
    assert!(trial.success, "{trial:?}");
    // The runtime opened the gripper itself, looked, and judged as the world is.
    assert_eq!(trial.truth_after_release.len(), usize::from(trial.attempts), "{trial:?}");
    assert_eq!((trial.self_judged, trial.outcome.as_str()), (Some(true), "holds"), "{trial:?}");
}

/// `hil-sim run --report`'s `detection`: the runtime's segmenter and tracker, run beside
/// it on the frames it is sent, scored against each frame's exact instance image.
#[test]
fn a_runs_frames_are_scored_beside_the_runtime_against_the_truth() {
    let config = lockstep_config(&prefix("live-detection"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::In, 5200);
    hil.detection = Some(hil_sim::LiveDetection::new(Some(model())));
    let trial = repeat_over_ipc(&mut hil, &s, RobotTask::In, 5200, 10.0).unwrap();
    let d = hil.detection.as_ref().unwrap().score();
    assert!(d.frames as u64 == hil.frames_sent && d.frames > 30, "{d:?} {trial:?}");
    assert_eq!(d.truth_objects, 2 * d.frames, "a cube and a bowl in every frame: {d:?}");
    assert!(d.mean_iou >= 0.9 && d.object_recall >= 0.95 && d.object_precision >= 0.95, "{d:?}");
    assert!(d.id_switches_per_100_frames <= 1.0, "{d:?}");
    assert!(d.attribute_accuracy["shape"] >= 0.9 && d.grounding_accuracy >= 0.9, "{d:?}");
}

#[test]
fn a_missed_placing_is_seen_regrasped_and_placed_again() {
    let config = lockstep_config(&prefix("retry"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::On, 5001);
    // The first release drops the cube 6 cm sideways of the cup, onto the table.
    hil.nudge_next_release = Some([0.0, 0.06]);
    let trial = repeat_over_ipc(&mut hil, &s, RobotTask::On, 5001, 40.0).unwrap();
    assert_eq!(trial.truth_after_release.first(), Some(&false), "the nudge made the first attempt miss: {trial:?}");
    assert!(!trial.first_try);
    assert!(trial.attempts >= 2, "the runtime saw the miss and tried again: {trial:?}");
    assert!(hil.grasps >= 1, "it regrasped the cube where it lay");
    assert!(trial.success, "{trial:?}");
    assert_eq!(trial.self_judged, Some(true), "{trial:?}");
}

/// A trial ends with the gripper open, so the next trial's warm-up may see a release of
/// the object just put in the hand; the nudge is for the task's own first placing.
#[test]
fn a_nudge_misses_the_first_placing_of_a_trial_after_another() {
    let config = lockstep_config(&prefix("second-miss"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, first) = setup(&config, RobotTask::On, 5000);
    repeat_over_ipc(&mut hil, &first, RobotTask::On, 5000, 40.0).unwrap();
    let arm = config.arm().unwrap();
    let second = trial_setup(&arm, RobotTask::On, 5001, 0).unwrap();
    hil.nudge_next_release = Some([0.0, 0.06]);
    let trial = repeat_over_ipc(&mut hil, &second, RobotTask::On, 5001, 40.0).unwrap();
    assert_eq!(trial.truth_after_release.first(), Some(&false), "{trial:?}");
}

#[test]
fn one_attempt_reports_a_miss_without_retrying() {
    let mut config = lockstep_config(&prefix("no-retry"));
    config.repeat.max_attempts = 1;
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::On, 5001);
    hil.nudge_next_release = Some([0.0, 0.06]);
    let trial = repeat_over_ipc(&mut hil, &s, RobotTask::On, 5001, 20.0).unwrap();
    assert_eq!((trial.attempts, trial.outcome.as_str(), trial.self_judged), (1, "failed", Some(false)), "{trial:?}");
    assert!(!trial.success && hil.grasps == 0, "{trial:?}");
}

/// Steps until the runtime reports `want` (at most `ticks` periods).
fn until_mode(hil: &mut Hil, want: RuntimeMode, ticks: u64) -> bool {
    for _ in 0..ticks {
        hil.step().unwrap();
        if runtime_mode(hil) == Some(want) {
            return true;
        }
    }
    false
}

#[test]
fn frames_stop_the_arm_rests_within_limits_and_resumes_when_they_return() {
    let config = lockstep_config(&prefix("frames-stop"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::On, 5001);
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    hil.held = Some(s.target);
    hil.run(150).unwrap();
    hil.request(&s.instruction).unwrap();
    assert!(until_mode(&mut hil, RuntimeMode::Repeating, 300));
    hil.run(100).unwrap();
    assert!(!hil.at_rest(), "the arm should be moving when the camera stops");
    let stopped_at = hil.tick;
    hil.frames_stopped = true;
    // Within the 100 ms timeout (+ one status period) the runtime holds...
    assert!(until_mode(&mut hil, RuntimeMode::Holding, 250));
    let st = hil.status.unwrap();
    assert_eq!(st.last_fault(), Some(FaultCode::FrameTimeout));
    assert_eq!(st.faults.frame_timeouts, 1);
    assert!(hil.tick - stopped_at >= 100, "held after {} ms, before the timeout", hil.tick - stopped_at);
    // ...and brings the arm to rest (every command on the way checked), then holds.
    let mut rest_at = None;
    for _ in 0..1500 {
        hil.step().unwrap();
        if hil.at_rest() && rest_at.is_none() {
            rest_at = Some(hil.tick);
        }
    }
    assert!(rest_at.is_some(), "the arm never came to rest");
    let held = hil.last_command.unwrap().position;
    hil.run(200).unwrap();
    assert_eq!(hil.last_command.unwrap().position, held, "holding means the same set point");
    // Frames return: the runtime resumes the same goal.
    hil.frames_stopped = false;
    assert!(until_mode(&mut hil, RuntimeMode::Repeating, 300), "did not resume");
    assert_ne!(hil.last_command.unwrap().position, held);
    assert_eq!(hil.status.unwrap().faults.frame_timeouts, 1);
}

/// The trial's world, a few frames of it, then its task requested and under way.
fn start_task(hil: &mut Hil, s: &TrialSetup) {
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    hil.held = Some(s.target);
    hil.run(150).unwrap();
    hil.request(&s.instruction).unwrap();
    assert!(until_mode(hil, RuntimeMode::Repeating, 300));
}

/// Requests the task and steps until the commanded speed stops rising; the peak
/// (rad/s, the fastest joint).
fn to_peak_speed(hil: &mut Hil, s: &TrialSetup) -> f64 {
    start_task(hil, s);
    let speed = |h: &Hil| h.last_command.unwrap().velocity.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut peak = 0.0;
    for _ in 0..3000 {
        hil.step().unwrap();
        let v = speed(hil);
        if v < peak * 0.999 {
            break;
        }
        peak = v;
    }
    assert!(peak > 0.1, "the arm should be moving fast ({peak} rad/s)");
    peak
}

/// The camera stops now; seconds from the last valid frame's capture until the
/// measured arm is at rest, which must be within `bound`.
fn stop_frames_and_time_rest(hil: &mut Hil, bound: f64) -> f64 {
    hil.frames_stopped = true;
    let last_frame = *hil.frame_ticks.back().unwrap();
    let mut rest_at = None;
    for _ in 0..((bound * 1000.0) as u64 + 500) {
        hil.step().unwrap();
        if hil.at_rest() {
            rest_at = Some(hil.tick);
            break;
        }
    }
    let t = (rest_at.expect("the arm came to rest") - last_frame) as f64 * 1e-3;
    assert!(t <= bound, "at rest {t} s after the last frame, bound {bound} s");
    let st = hil.status.unwrap();
    assert_eq!(st.last_fault(), Some(FaultCode::FrameTimeout));
    assert_eq!(st.faults.brakes, 1);
    t
}

/// Safe stop (`docs/closed-loop.md`): the camera stops at the fastest point of a task's
/// motion; the measured arm is at rest (every joint under 1e-4 rad/s) within the bound
/// the limits impose, counted from the last valid frame's capture, and every command on
/// the way passes the derivative-checked limits.
#[test]
fn safe_stop_from_the_fastest_motion_is_within_the_bound() {
    let config = lockstep_config(&prefix("safe-stop"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::In, 5002);
    let peak = to_peak_speed(&mut hil, &s);
    let bound = config.safe_stop_bound(hil.arm(), 0.05);
    let t = stop_frames_and_time_rest(&mut hil, bound);
    eprintln!("safe stop: peak {peak:.3} rad/s, at rest {t:.3} s after the last frame (bound {bound:.3} s)");
}

/// Safe stop at the worst state the limits allow: a joint cruising at its velocity
/// limit when the camera stops. A task's motion peaks under the default limits, so the
/// limits are scaled down (`limits.velocity_scale` 0.25) until it runs into them; the
/// bound is the one those limits impose.
#[test]
fn safe_stop_from_the_velocity_limit_is_within_the_bound() {
    let mut config = lockstep_config(&prefix("safe-stop-vmax"));
    config.limits.velocity_scale = 0.25;
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::In, 5002);
    let vmax = config.control(hil.arm()).max_velocity;
    start_task(&mut hil, &s);
    let at_limit = |h: &Hil| {
        let v = h.last_command.unwrap().velocity;
        (0..v.len()).find(|&d| v[d].abs() >= vmax[d] * (1.0 - 1e-9))
    };
    let mut cruising = 0;
    for _ in 0..5000 {
        hil.step().unwrap();
        cruising = if at_limit(&hil).is_some() { cruising + 1 } else { 0 };
        if cruising == 20 {
            break;
        }
    }
    let joint = at_limit(&hil).expect("a joint cruises at its velocity limit");
    let bound = config.safe_stop_bound(hil.arm(), 0.05);
    let t = stop_frames_and_time_rest(&mut hil, bound);
    eprintln!(
        "safe stop at joint {joint}'s limit {:.3} rad/s: at rest {t:.3} s after the last frame (bound {bound:.3} s)",
        vmax[joint]
    );
}

/// A lost joint-state port in lockstep: no joint state paces the runtime any more, so
/// it brakes on its own clock (the simulator follows, checking every command), latches
/// the fault, and ends with the port's error.
#[test]
fn a_lost_joint_port_in_lockstep_brakes_then_ends_with_its_error() {
    let config = lockstep_config(&prefix("port-lost"));
    let inject = std::sync::Arc::new(runtime::FaultInjection::new());
    let mut runtime = RuntimeThread::start_with(&config, model(), inject.clone()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::In, 5002);
    let peak = to_peak_speed(&mut hil, &s);
    let paced = hil.last_command.unwrap().stamp.timestamp_ns;
    inject.joint_port_fault();
    // The simulator may miss commands under load (its queue keeps the newest 8); the
    // checker judges across such gaps by the stamps, and the stamps time the brake.
    let (n, span) = hil.follow_unpaced(std::time::Duration::from_millis(500)).unwrap();
    let last = hil.last_command.unwrap();
    assert!(n >= 1, "no command after the port was lost");
    assert!(last.velocity.iter().chain(&last.acceleration).all(|x| *x == 0.0), "the brake ends at rest: {last:?}");
    let braked = (last.stamp.timestamp_ns - paced) as f64 * 1e-9;
    let bound = config.safe_stop_bound(hil.arm(), 0.0);
    // From 1.4 rad/s no jerk-limited brake within these limits is shorter than 0.1 s.
    assert!(
        braked > 0.1 && braked <= bound,
        "braked {braked:.3} s from {peak:.3} rad/s (bound {bound:.3} s, {n} commands seen)"
    );
    // Published at the control period, not as fast as it could: the arm executes a
    // command when it comes, so the brake must take the wall-clock time its stamps say.
    assert!(span.as_secs_f64() >= 0.5 * braked, "a {braked:.3} s brake arrived within {span:?} ({n} commands)");
    assert_eq!(hil.status.unwrap().latched(), Some(FaultCode::PortLost));
    let e = runtime.join().unwrap_err().to_string();
    assert!(e.contains("injected"), "{e}");
}

#[test]
fn corrupt_frames_are_rejected_counted_and_never_encoded() {
    let config = lockstep_config(&prefix("bad-frames"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::Facing, 5100);
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    hil.run(200).unwrap();
    let before = hil.status.unwrap();
    assert_eq!(before.faults.rejected_frames, 0);
    let faults =
        [FrameFault::NanDepth, FrameFault::UnknownId, FrameFault::EmptyMask, FrameFault::Late, FrameFault::Future];
    for (k, fault) in faults.into_iter().enumerate() {
        hil.next_fault = Some(fault);
        let explained = hil.explanations;
        let frames = hil.frames_sent;
        // Run to the corrupt frame's period, then to the next status.
        while hil.frames_sent == frames {
            hil.step().unwrap();
        }
        assert_eq!(hil.explanations, explained, "{fault:?}: a rejected frame must not be explained");
        while hil.tick % 100 != 0 {
            hil.step().unwrap();
        }
        let st = hil.status.unwrap();
        assert_eq!(st.faults.rejected_frames, k as u64 + 1, "{fault:?}");
        assert_eq!(st.last_fault(), Some(FaultCode::BadFrame), "{fault:?}");
        // The next good frame is explained again.
        let explained = hil.explanations;
        let frames = hil.frames_sent;
        while hil.frames_sent == frames {
            hil.step().unwrap();
        }
        assert_eq!(hil.explanations, explained + 1, "{fault:?}: the stream goes on");
    }
}

#[test]
fn an_unreachable_goal_holds_with_a_status() {
    // The shipped model with a pose regressor that always answers 2.5 m in front of the
    // robot: far beyond the PR2 arm's reach.
    let bytes = std::fs::read(MODEL).unwrap();
    let mut owned = OwnedArtifact::from_view(&Artifact::decode(&bytes).unwrap());
    let pose = owned.pose.as_mut().unwrap();
    pose.out_mean = [2.5, 0.0, 0.8, 0.0, std::f32::consts::FRAC_PI_2, 0.0];
    pose.out_std = [1e-6; 6]; // the validator refuses 0; the network's output is O(1)
    let bytes = owned.view().encode_to_vec().unwrap();
    let far = Model::<MODEL_SIDE, MODEL_GROUPS>::load(&Artifact::decode(&bytes).unwrap(), Isa::detect()).unwrap();
    let config = lockstep_config(&prefix("unreachable"));
    let _runtime = RuntimeThread::start(&config, far).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::On, 5002);
    let trial = repeat_over_ipc(&mut hil, &s, RobotTask::On, 5002, 5.0).unwrap();
    let st = hil.status.unwrap();
    assert_eq!(st.last_fault(), Some(FaultCode::Unreachable), "{trial:?}");
    assert_eq!(st.faults.unreachable_goals, 1);
    assert_eq!(runtime_mode(&hil), Some(RuntimeMode::Holding));
    assert!(hil.at_rest());
    let held = hil.last_command.unwrap().position;
    hil.run(100).unwrap();
    assert_eq!(hil.last_command.unwrap().position, held);
}

#[test]
fn a_restarted_simulator_and_a_restarted_runtime_are_reconnected() {
    // Given masks: this is about the restarts. Through the segmenter (the default) the
    // second world's request is refused, its yellow cube read red 0.80 by the shipped
    // model's colour head (such refusals are counted in results/repeat-segmenter/).
    let mut config = lockstep_config(&prefix("restart"));
    config.perception.source = runtime::config::PerceptionSource::Given;
    let mut runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::On, 5003);
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    hil.run(300).unwrap();
    // The simulator restarts: a new process would be a new node with new publishers.
    drop(hil);
    let (mut hil, s2) = setup(&config, RobotTask::In, 5201);
    hil.run(300).unwrap();
    // The runtime re-synchronised to the new arm (which started elsewhere) and explains
    // the new world.
    let cmd = hil.last_command.unwrap();
    for d in 0..7 {
        assert!((cmd.position[d] - s2.q0[d]).abs() < 1e-9, "joint {d}: {} vs {}", cmd.position[d], s2.q0[d]);
    }
    assert_eq!(runtime_mode(&hil), Some(RuntimeMode::Explaining));
    // The runtime restarts: the old one stops, a new one starts on the same services.
    runtime.stop_and_join().unwrap();
    assert!(hil.step().is_err(), "nobody answers while the runtime is down");
    let mut runtime = RuntimeThread::start(&config, model()).unwrap();
    let tries = hil.reconnect(20, std::time::Duration::from_millis(200)).unwrap();
    assert!(tries <= 2, "{tries}");
    hil.run(300).unwrap();
    assert_eq!(runtime_mode(&hil), Some(RuntimeMode::Explaining));
    // ... and the task still runs to the end through the new runtime.
    let trial = repeat_over_ipc(&mut hil, &s2, RobotTask::In, 5201, 10.0).unwrap();
    assert!(trial.failure.as_deref().is_none_or(|f| !f.contains("refused")), "{trial:?}");
    assert!(trial.commands > 0);
    runtime.stop_and_join().unwrap();
}

#[test]
fn the_real_time_clocks_run_over_ipc_within_limits() {
    // Wall clock: only what does not depend on this machine's timing is asserted.
    let mut config = lockstep_config(&prefix("real-time"));
    config.clock = runtime::config::ClockMode::RealTime;
    let mut runtime = RuntimeThread::start(&config, model()).unwrap();
    let setups = hil_sim::realtime_setups(&config, 2.0).unwrap();
    let r = hil_sim::run_realtime_world(&config, 2.0, &setups).unwrap();
    let t = runtime.stop_and_join().unwrap();
    assert_eq!(r.violations, 0, "{r:?}");
    assert!(r.commands > 500, "{r:?}");
    assert!(t.control.len() > 500 && t.perception.len() > 10, "{} {}", t.control.len(), t.perception.len());
    assert!(!t.frame_to_command.is_empty(), "commands followed explained frames");
}

#[test]
fn task_requests_naming_no_object_in_view_or_not_parsing_are_refused_and_counted() {
    let config = lockstep_config(&prefix("bad-task"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::On, 5004);
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    hil.run(200).unwrap();
    let start = hil.last_command.unwrap().position;
    for (k, text) in ["put the green sphere on the purple cup", "put the red cube", "dance"].into_iter().enumerate() {
        hil.request(text).unwrap();
        hil.run(100).unwrap();
        let st = hil.status.unwrap();
        assert_eq!(st.faults.rejected_tasks, k as u64 + 1, "{text:?}");
        assert_eq!(st.last_fault(), Some(FaultCode::BadTask), "{text:?}");
        assert_ne!(runtime_mode(&hil), Some(RuntimeMode::Repeating), "{text:?}");
        // The reason comes back with the explanations, for this request.
        let why = hil.refusal_of_last_request(100).unwrap().expect("a reason");
        let r = hil.explanation.unwrap().last_refusal;
        assert_eq!(r.request.sequence, k as u64 + 1, "{text:?}: {why}");
        let want = ["the target: the description matches no object in view: object", "", ""][k];
        assert!(!why.is_empty() && why.starts_with(want), "{text:?}: {why}");
    }
    // Nothing moved; the valid request that follows is carried out.
    assert_eq!(hil.last_command.unwrap().position, start);
    hil.request(&s.instruction).unwrap();
    assert!(until_mode(&mut hil, RuntimeMode::Repeating, 300));
}

/// The camera service has one owner: frames from a second publisher (a stray camera or
/// simulator) are ignored and counted while the owner streams, never explained.
#[test]
fn a_second_camera_publisher_is_ignored_and_counted() {
    use shared::messages::CameraFrame;
    let config = lockstep_config(&prefix("stray-camera"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::On, 5004);
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    hil.run(200).unwrap();
    let node = runtime::ipc::node("stray-camera", &config.services).unwrap();
    let stray = runtime::ipc::publisher::<CameraFrame<MODEL_SIDE, MODEL_SIDE>>(
        &node,
        &config.service_name(&config.services.camera),
    )
    .unwrap();
    let before = hil.status.unwrap();
    let explained = hil.explanations;
    let frame = Box::new(CameraFrame::<MODEL_SIDE, MODEL_SIDE>::zeroed());
    for _ in 0..5 {
        runtime::ipc::send_frame(&stray, &frame).unwrap();
        hil.run(40).unwrap();
    }
    while hil.tick % 100 != 0 {
        hil.step().unwrap();
    }
    let st = hil.status.unwrap();
    assert_eq!(st.faults.ignored_samples - before.faults.ignored_samples, 5, "{st:?}");
    assert_eq!(st.faults.rejected_frames, before.faults.rejected_frames, "the stray frames were not even checked");
    assert!(hil.explanations >= explained + 5, "the owner's frames are still explained");
    assert_eq!(runtime_mode(&hil), Some(RuntimeMode::Explaining));
}

/// The task service has one owner: a request from a second publisher (a stray console
/// or simulator on the same prefix) is ignored and counted, never carried out, while
/// the owner's publisher is on the service.
#[test]
fn a_task_from_a_second_publisher_is_ignored_and_counted() {
    use shared::messages::{Stamp, TaskRequest};
    let config = lockstep_config(&prefix("stray-task"));
    let _runtime = RuntimeThread::start(&config, model()).unwrap();
    let (mut hil, s) = setup(&config, RobotTask::On, 5004);
    hil.reset_world(s.scene.clone(), s.q0).unwrap();
    hil.held = Some(s.target);
    hil.run(200).unwrap();
    // The owner: the simulator's first request (refused: nothing by that name in view).
    hil.request("put the green sphere on the purple cup").unwrap();
    hil.run(100).unwrap();
    let before = hil.status.unwrap();
    let node = runtime::ipc::node("stray-console", &config.services).unwrap();
    let stray = runtime::ipc::publisher::<TaskRequest>(&node, &config.service_name(&config.services.task)).unwrap();
    let request = TaskRequest::new(Stamp::new(1, hil.now_ns()), &s.instruction).unwrap();
    runtime::ipc::send(&stray, &request).unwrap();
    hil.run(300).unwrap();
    let st = hil.status.unwrap();
    assert_eq!(st.faults.ignored_samples - before.faults.ignored_samples, 1, "{st:?}");
    assert_ne!(runtime_mode(&hil), Some(RuntimeMode::Repeating), "the stray request must not move the arm");
    // The owner's own request is carried out.
    hil.request(&s.instruction).unwrap();
    assert!(until_mode(&mut hil, RuntimeMode::Repeating, 300));
}
