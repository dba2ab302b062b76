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
        .env_remove("RUST_LOG")
        .env_remove("XNR_LOG_FORMAT")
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
    // (The first runtime is killed: its log is not read.)
    assert!(arm.until_answered(Duration::from_secs(60)).is_some(), "the runtime never answered");
    for _ in 0..500 {
        assert!(arm.step(Duration::from_secs(2)));
    }
    // No goal: the runtime holds the arm where it found it.
    assert_eq!(arm.q, start_q);
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(!arm.step(Duration::from_millis(200)), "a killed runtime does not answer");

    let tmp = testkit::TempDir::new("binary");
    let hlog = tmp.join("binary.hlog");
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
    // Not a terminal: the log is JSON lines, one event each.
    assert!(log.lines().all(|l| l.starts_with('{') && l.ends_with('}')), "not JSON lines: {log}");
    assert!(log.contains(r#""system_allocator_calls":0"#), "{log}");
    // The report counts every cycle of the run (2000 stepped here, and the start-up's).
    let field = |line: &str, key: &str| -> Option<u64> {
        let rest = &line[line.find(&format!("\"{key}\":"))? + key.len() + 3..];
        rest.split(|c: char| !c.is_ascii_digit()).next()?.parse().ok()
    };
    let cycles = log
        .lines()
        .find(|l| l.contains(r#""series":"control-cycle""#))
        .and_then(|l| field(l, "count"))
        .unwrap_or_else(|| panic!("no control-cycle report: {log}"));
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
    let dir = testkit::TempDir::new("corrupt");
    let path = dir.join("corrupt.xnr");
    let mut bytes = std::fs::read(MODEL).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0x5a;
    std::fs::write(&path, &bytes).unwrap();
    let prefix = format!("xnr-test-{}-corrupt", std::process::id());
    let run = |rust_log: &str| {
        Command::new(env!("CARGO_BIN_EXE_runtime"))
            .args(["--clock", "lockstep", "--prefix", &prefix, "--artifact"])
            .arg(&path)
            .env("RUST_LOG", rust_log)
            .env_remove("XNR_LOG_FORMAT")
            .output()
            .expect("the runtime binary starts")
    };
    let out = run("");
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "a corrupt artifact must not run: {log}");
    assert!(log.contains("corrupt.xnr") && log.contains("checksum"), "{log}");
    assert!(log.contains(r#""level":"ERROR""#), "the refusal is an error event: {log}");
    // RUST_LOG decides what is written: nothing at all with "off".
    let quiet = run("off");
    assert!(!quiet.status.success());
    assert!(quiet.stderr.is_empty(), "{}", String::from_utf8_lossy(&quiet.stderr));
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

#[test]
fn both_binaries_answer_version() {
    for (exe, name) in [(env!("CARGO_BIN_EXE_runtime"), "runtime"), (env!("CARGO_BIN_EXE_runtime-ctl"), "runtime-ctl")]
    {
        let out = Command::new(exe).arg("--version").output().unwrap();
        assert!(out.status.success(), "{name}");
        assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), format!("{name} {}", env!("CARGO_PKG_VERSION")));
    }
}
