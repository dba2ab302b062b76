//! `services.domain` and `services.root`: two robots (or a stray simulator) on one PC
//! with the same service names stay apart when their iceoryx2 domains differ, and the
//! root folder is where iceoryx2 keeps its files.

use runtime::config::Config;
use runtime::ipc::{node, publisher, send, subscriber};
use shared::messages::{JOINTS, JointState, Stamp};

fn config(domain: &str) -> Config {
    let mut c = Config::default();
    c.services.domain = domain.into();
    c.services.prefix = format!("xnr-test-{}-domains", std::process::id());
    c
}

fn state(seq: u64) -> JointState {
    JointState {
        stamp: Stamp::new(seq, seq * 1_000_000),
        position: [0.1; JOINTS],
        velocity: [0.0; JOINTS],
        effort: [0.0; JOINTS],
    }
}

#[test]
fn the_same_service_in_another_domain_is_another_service() {
    let pid = std::process::id();
    let (a, b) = (config(&format!("xnr{pid}a_")), config(&format!("xnr{pid}b_")));
    let name = a.service_name(&a.services.joint_state);
    assert_eq!(name, b.service_name(&b.services.joint_state), "same names in both");
    let (na, nb) = (node("robot-a", &a.services).unwrap(), node("robot-b", &b.services).unwrap());
    let in_a = subscriber::<JointState>(&na, &name).unwrap();
    let in_b = subscriber::<JointState>(&nb, &name).unwrap();
    let from_a = publisher::<JointState>(&na, &name).unwrap();
    send(&from_a, &state(1)).unwrap();
    let got = in_a.receive().unwrap().expect("the same domain receives");
    assert_eq!(got.stamp.sequence, 1);
    assert!(in_b.receive().unwrap().is_none(), "another domain must not receive robot A's state");
    // And the other way: robot B's publisher reaches only B.
    let from_b = publisher::<JointState>(&nb, &name).unwrap();
    send(&from_b, &state(7)).unwrap();
    assert_eq!(in_b.receive().unwrap().expect("B receives its own").stamp.sequence, 7);
    assert!(in_a.receive().unwrap().is_none(), "A must not receive robot B's state");
}

#[test]
fn iceoryx2_keeps_its_files_under_the_configured_root() {
    // Made empty here; iceoryx2 fills it.
    let root = testkit::TempDir::new("root");
    let mut c = config(&format!("xnr{}r_", std::process::id()));
    c.services.root = root.to_str().unwrap().into();
    c.check().unwrap();
    let n = node("rooted", &c.services).unwrap();
    let _sub = subscriber::<JointState>(&n, &c.service_name(&c.services.joint_state)).unwrap();
    let files = std::fs::read_dir(&root).map(|d| d.count()).unwrap_or(0);
    assert!(files > 0, "nothing under {}", root.display());
    drop(_sub);
    drop(n);
}

#[test]
fn a_bad_domain_or_root_is_refused_by_key() {
    for (domain, root, key) in [
        ("", "", "services.domain"),
        ("a/b", "", "services.domain"),
        (".hidden", "", "services.domain"),
        ("robot_a_", "relative/path", "services.root"),
    ] {
        let mut c = Config::default();
        c.services.domain = domain.into();
        c.services.root = root.into();
        let e = c.check().unwrap_err().to_string();
        assert!(e.contains(key), "{domain:?} {root:?}: {e}");
    }
    let mut c = Config::default();
    c.services.domain = "x".repeat(runtime::config::MAX_DOMAIN + 1);
    assert!(c.check().unwrap_err().to_string().contains("services.domain"));
}
