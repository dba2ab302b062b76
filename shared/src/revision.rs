//! The source revision a tool was built from, for what it writes (an artifact's
//! metadata, a recording): `XNR_REVISION` when the build set it, else what `git` says of
//! this checkout (a commit, "+dirty" when tracked files differ), else "unknown". Asked
//! at run time: stamping it at build time would rebuild every crate on every commit.

/// The revision (see the module).
pub fn source_revision() -> std::string::String {
    use std::string::{String, ToString};
    if let Some(r) = option_env!("XNR_REVISION") {
        return r.to_string();
    }
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match run(&["rev-parse", "--short=12", "HEAD"]) {
        Some(rev) => {
            let dirty = run(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
            if dirty { std::format!("{rev}+dirty") } else { rev }
        }
        None => String::from("unknown"),
    }
}
