//! The closed loop over iceoryx2 in lockstep: the runtime's cycles (the code the
//! `runtime` binary runs) on one thread, the simulator on the test's, talking only
//! through shared-memory services under a prefix unique to the test. The simulator
//! checks every command of every test against position, velocity, acceleration and jerk
//! limits (`Hil::step` fails on a violation), so each test also asserts that.

use std::path::Path;

use hil_sim::closed_loop::{RuntimeThread, TrialSetup, lockstep_config, mode, repeat_over_ipc, trial_setup};
use hil_sim::hil::{FrameFault, Hil};
use hil_sim::repeat::{GROUPS, SIDE, load_model};
use runtime::config::Config;
use runtime::kernels::Isa;
use runtime::model::Model;
use shared::Relation;
use shared::artifact::{Artifact, OwnedArtifact};
use shared::messages::{FaultCode, RuntimeMode};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../results/models/robot-full.xnr");

fn prefix(name: &str) -> String {
    format!("xnr-test-{}-{name}", std::process::id())
}

fn model() -> Model<SIDE, GROUPS> {
    load_model(Path::new(MODEL)).unwrap()
}

fn setup(config: &Config, task: &str, stream: u64) -> (Hil, TrialSetup) {
    let arm = config.arm().unwrap();
    let s = trial_setup(&arm, task, stream, 0).unwrap();
    let hil = Hil::new(config, s.scene.clone(), s.q0).unwrap();
    (hil, s)
}

#[test]
fn lockstep_schedule_is_exact() {
    let config = lockstep_config(&prefix("schedule"));
    let _runtime = RuntimeThread::start(&config, model(), 1000).unwrap();
    let (mut hil, s) = setup(&config, "on", 5000);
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
    assert_eq!(mode(&hil), Some(RuntimeMode::Explaining));
    assert!(hil.at_rest());
}

#[test]
fn explain_and_repeat_a_task_over_ipc() {
    let config = lockstep_config(&prefix("repeat"));
    let _runtime = RuntimeThread::start(&config, model(), 1000).unwrap();
    let (mut hil, s) = setup(&config, "in", 5200);
    let trial = repeat_over_ipc(&mut hil, &s, "in", 5200, Relation::In, 10.0).unwrap();
    assert!(trial.commands > 1000, "{trial:?}");
    assert!(trial.failure.is_none() || !trial.failure.as_deref().unwrap().contains("refused"), "{trial:?}");
    // The runtime explained what it saw, with the pairs of both objects in view.
    let e = hil.explanation.unwrap();
    assert!(e.pairs().iter().any(|p| p.target == 1 && p.referent == 2), "{e:?}");
    assert!(trial.success, "{trial:?}");
}
