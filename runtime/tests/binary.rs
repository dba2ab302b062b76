//! The `runtime` binary as a separate process over iceoryx2: it answers each joint state
//! in lockstep; killed with SIGKILL (no clean-up) and started again, the new process
//! takes over the same services (iceoryx2 removes the dead node's resources) and the
//! peer reconnects; on SIGINT it exits cleanly and reports that its steady state made
//! no system-allocator call (counted from `driver::STEADY_AFTER` cycles on).

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use runtime::config::{ClockMode, Config};
use runtime::ipc::{SimPorts, node, send};
use shared::messages::{JointState, Stamp};

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../results/models/robot-full.xnr");

fn spawn(prefix: &str, extra: &[&std::ffi::OsStr]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_runtime"))
        .args(["--clock", "lockstep", "--prefix", prefix, "--artifact", MODEL])
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the runtime binary starts")
}

struct Arm {
    ports: SimPorts<64>,
    tick: u64,
    q: [f64; 7],
}

impl Arm {
    /// Publishes the next joint state and waits up to `timeout` for its command.
    fn step(&mut self, timeout: Duration) -> bool {
        self.tick += 1;
        let t = self.tick * 1_000_000;
        let s = JointState { stamp: Stamp::new(self.tick, t), position: self.q, velocity: [0.0; 7], effort: [0.0; 7] };
        send(&self.ports.joints, &s).unwrap();
        let end = Instant::now() + timeout;
        while Instant::now() < end {
            if let Some((c, _)) = self.ports.commands.receive().unwrap()
                && c.stamp.timestamp_ns == t + 1_000_000
            {
                self.q = c.position;
                return true;
            }
            std::thread::yield_now();
        }
        false
    }

    /// Steps until answered; returns the periods it took.
    fn until_answered(&mut self, within: Duration) -> Option<u32> {
        let end = Instant::now() + within;
        let mut n = 0;
        while Instant::now() < end {
            n += 1;
            if self.step(Duration::from_millis(100)) {
                return Some(n);
            }
        }
        None
    }
}

#[test]
fn the_binary_is_reconnected_after_a_kill_and_exits_cleanly_without_steady_state_allocations() {
    let prefix = format!("xnr-test-{}-binary", std::process::id());
    let mut config = Config { clock: ClockMode::Lockstep, ..Config::default() };
    config.services.prefix = prefix.clone();
    let n = node("binary-test-arm", &config.services).unwrap();
    let mut arm =
        Arm { ports: SimPorts::open(&n, &config).unwrap(), tick: 0, q: [-0.3, 0.2, -1.0, -1.2, 0.0, -0.8, 0.0] };
    let start_q = arm.q;

    let mut first = spawn(&prefix, &[]);
    assert!(arm.until_answered(Duration::from_secs(60)).is_some(), "the runtime never answered");
    for _ in 0..500 {
        assert!(arm.step(Duration::from_secs(2)));
    }
    // No goal: the runtime holds the arm where it found it.
    assert_eq!(arm.q, start_q);
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(!arm.step(Duration::from_millis(200)), "a killed runtime does not answer");

    let hlog = std::env::temp_dir().join(format!("xnr-test-{}-binary.hlog", std::process::id()));
    let second = spawn(&prefix, &["--histograms".as_ref(), hlog.as_os_str()]);
    assert!(arm.until_answered(Duration::from_secs(60)).is_some(), "the restarted runtime was not reconnected");
    for _ in 0..2000 {
        assert!(arm.step(Duration::from_secs(2)));
    }
    assert_eq!(arm.q, start_q);
    // SAFETY: sending SIGINT to our own child process.
    unsafe { libc_kill(second.id() as i32, 2) };
    let out = second.wait_with_output().unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{log}");
    assert!(log.contains("system allocator calls in steady state: 0"), "{log}");
    // The report counts every cycle of the run (2000 stepped here, and the start-up's).
    let cycles: u64 = log
        .lines()
        .find_map(|l| {
            l.trim().strip_prefix("control-cycle")?.trim().strip_prefix("n=")?.split_whitespace().next()?.parse().ok()
        })
        .unwrap_or_else(|| panic!("no control-cycle line: {log}"));
    assert!(cycles >= 2000, "{cycles} cycles in the report: {log}");
    let histograms = std::fs::read_to_string(&hlog).unwrap_or_default();
    let _ = std::fs::remove_file(&hlog);
    assert!(histograms.contains("Tag=control-cycle,"), "the histogram log: {histograms}");
}

unsafe extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, sig: i32) -> i32;
}

/// A corrupt artifact: the binary refuses it by name and exits before opening any
/// service, so no peer can mistake it for a running robot.
#[test]
fn a_corrupt_artifact_is_refused_and_no_service_is_opened() {
    use iceoryx2::prelude::{MessagingPattern, ServiceName, ipc};
    use iceoryx2::service::Service as _;
    let dir = std::env::temp_dir().join(format!("xnr-corrupt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("corrupt.xnr");
    let mut bytes = std::fs::read(MODEL).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0x5a;
    std::fs::write(&path, &bytes).unwrap();
    let prefix = format!("xnr-test-{}-corrupt", std::process::id());
    let out = Command::new(env!("CARGO_BIN_EXE_runtime"))
        .args(["--clock", "lockstep", "--prefix", &prefix, "--artifact"])
        .arg(&path)
        .output()
        .expect("the runtime binary starts");
    let _ = std::fs::remove_dir_all(&dir);
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "a corrupt artifact must not run: {log}");
    assert!(log.contains("corrupt.xnr") && log.contains("checksum"), "{log}");
    let mut config = Config::default();
    config.services.prefix = prefix;
    for s in [&config.services.command, &config.services.joint_state, &config.services.status] {
        let name: ServiceName = config.service_name(s).as_str().try_into().unwrap();
        let exists = ipc::Service::does_exist(
            &name,
            iceoryx2::config::Config::global_config(),
            MessagingPattern::PublishSubscribe,
        )
        .unwrap();
        assert!(!exists, "{s}: the refused runtime opened a service");
    }
}
