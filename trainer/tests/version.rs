//! The trainer's binary says which version it is.

#[test]
fn answers_version() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_trainer")).arg("--version").output().unwrap();
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), format!("trainer {}", env!("CARGO_PKG_VERSION")));
}
