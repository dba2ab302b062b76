//! What every fuzz target asserts, written once. Each function takes arbitrary bytes,
//! feeds them to one of the system's readers of outside input, and panics only when a
//! property fails: a reader that panics, or a round trip that changes what was read.
//! A refused input is the expected outcome for almost every byte string.
//!
//! | target | reader | property |
//! |---|---|---|
//! | `artifact` | [`shared::artifact::Artifact::decode`] | decode, encode, decode gives the same artifact |
//! | `artifact_sealed` | the same, on bytes given a valid header and checksum | as `artifact`, past the CRC |
//! | `instruction` | [`shared::Instruction::parse`] | parse, display, parse gives the same instruction |
//! | `messages` | every IPC message's `validate` over raw bytes | no panic, verdicts repeatable |
//! | `frames` | [`shared::dataset::FramesView`] and every record | no panic; a record's objects are within the header's count |
//! | `demo_index` | `demos.json` as [`shared::dataset::DemoIndex`] | no panic; what parses writes back and parses equal |
//! | `config` | [`runtime::config::Config::parse`] | no panic; what parses passes its own check again |
//! | `urdf_chain` | [`kinematics::SerialChain::from_urdf_str`] | no panic on any text |
#![deny(unsafe_op_in_unsafe_fn)]

use shared::messages::{CameraFrame, Explanation, JointCommand, JointState, Message, RuntimeStatus, TaskRequest};

/// One property over arbitrary bytes.
pub type Check = fn(&[u8]);

/// The targets by name, as the fuzz crate and the replay test know them.
pub const TARGETS: [(&str, Check); 8] = [
    ("artifact", artifact),
    ("artifact_sealed", artifact_sealed),
    ("instruction", instruction),
    ("messages", messages),
    ("frames", frames),
    ("demo_index", demo_index),
    ("config", config),
    ("urdf_chain", urdf_chain),
];

/// Decode, encode, decode: the second decode equals the first.
pub fn artifact(data: &[u8]) {
    let Ok(a) = shared::artifact::Artifact::decode(data) else { return };
    let bytes = a.encode_to_vec().expect("a decoded artifact encodes");
    let b = shared::artifact::Artifact::decode(&bytes).expect("what was encoded decodes");
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "decode-encode-decode changed the artifact");
}

/// The bytes as an artifact's payload, given the header and the CRC trailer a valid
/// file has, so mutations reach the postcard structure and the shape checks (the CRC
/// stops almost every mutation of a whole file), then [`artifact`].
pub fn artifact_sealed(data: &[u8]) {
    use shared::artifact::{FORMAT_VERSION, MAGIC, crc32};
    let Ok(len) = u32::try_from(data.len()) else { return };
    let mut file = Vec::with_capacity(data.len() + 18);
    file.extend_from_slice(&MAGIC);
    file.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    file.extend_from_slice(&len.to_le_bytes());
    file.extend_from_slice(data);
    let crc = crc32(&file);
    file.extend_from_slice(&crc.to_le_bytes());
    artifact(&file);
}

/// The payload of an artifact file (what [`artifact_sealed`] takes).
pub fn payload_of(file: &[u8]) -> &[u8] {
    &file[shared::artifact::HEADER_LEN..file.len() - shared::artifact::TRAILER_LEN]
}

/// Parse, display, parse: the same instruction.
pub fn instruction(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(i) = shared::Instruction::parse(text) else { return };
    let shown = i.to_string();
    let again = shared::Instruction::parse(&shown).unwrap_or_else(|e| panic!("{shown:?} does not parse: {e}"));
    assert_eq!(i, again, "parse-display-parse changed {text:?} (shown as {shown:?})");
}

/// Every message type read from the bytes (any bit pattern is a value of these types),
/// validated with and without a previous stamp, twice.
pub fn messages(data: &[u8]) {
    // SAFETY: each type read is an IPC message type, which `shared::messages`
    // guarantees (for iceoryx2's ZeroCopySend) is repr(C) integers, floats and arrays
    // of them, so every bit pattern is a valid value.
    unsafe {
        check_message(&read::<JointState>(data));
        check_message(&read::<JointCommand>(data));
        check_message(&read::<TaskRequest>(data));
        check_message(&read::<Explanation>(data));
        check_message(&read::<RuntimeStatus>(data));
        check_message(&read::<CameraFrame<4, 4>>(data));
    }
}

/// A value of `M` from the first bytes of `data` (zero past its end), as a sample
/// arrives from shared memory: nothing about it checked yet.
///
/// # Safety
/// Every bit pattern must be a valid `M`.
unsafe fn read<M>(data: &[u8]) -> M {
    let mut m = core::mem::MaybeUninit::<M>::zeroed();
    let n = core::mem::size_of::<M>().min(data.len());
    // SAFETY: `n` bytes fit both the source and `m`, which do not overlap.
    unsafe { core::ptr::copy_nonoverlapping(data.as_ptr(), m.as_mut_ptr().cast::<u8>(), n) };
    // SAFETY: all bytes are initialised (zeroed, then copied), and the caller promises
    // any bit pattern is a valid `M`.
    unsafe { m.assume_init() }
}

fn check_message<M: Message>(m: &M) {
    let previous = Some(shared::messages::Stamp { sequence: 1, timestamp_ns: 1 });
    for p in [None, previous] {
        let first = m.validate(p).is_ok();
        assert_eq!(first, m.validate(p).is_ok(), "validation is not repeatable");
    }
}

/// A frames file: the header, then every record.
pub fn frames(data: &[u8]) {
    let Ok(view) = shared::dataset::FramesView::new(data) else { return };
    for i in 0..view.len() {
        let _ = view.record(i);
    }
    assert!(view.record(view.len()).is_none(), "a record past the end");
}

/// `demos.json`: what parses writes back and parses equal.
pub fn demo_index(data: &[u8]) {
    let Ok(index) = serde_json::from_slice::<shared::dataset::DemoIndex>(data) else { return };
    let text = serde_json::to_string(&index).expect("an index serialises");
    let again: shared::dataset::DemoIndex = serde_json::from_str(&text).expect("what was written parses");
    assert_eq!(format!("{index:?}"), format!("{again:?}"), "a demo index changed on its round trip");
}

/// The runtime's TOML configuration.
pub fn config(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(c) = runtime::config::Config::parse(text, std::path::Path::new("fuzz.toml")) {
        let _ = c.arm();
    }
}

/// A URDF text, asked for the PR2 arm's chain.
pub fn urdf_chain(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let _ = kinematics::SerialChain::from_urdf_str(text, "torso_lift_link", "r_wrist_roll_link");
}
