//! The logs of every binary (`runtime`, `hil-sim`, `trainer`): `tracing` events on
//! standard error, filtered by `RUST_LOG` when it is set (its directives, e.g.
//! `RUST_LOG=runtime=debug,iceoryx2=warn`) and otherwise by `-v`/`-q` around `info`;
//! human-readable on a terminal, one JSON object per line otherwise (a pipe, a file, a
//! service manager's journal), so logs read by a program need no parsing of prose.
//! `XNR_LOG_FORMAT=human|json` overrides the choice.

use std::io::IsTerminal;

use tracing_subscriber::EnvFilter;

/// How events are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// One line of text an operator reads, coloured.
    Human,
    /// One JSON object per line: timestamp, level, target, fields.
    Json,
}

/// The format for standard error: `XNR_LOG_FORMAT` if set to `human` or `json`, else
/// human on a terminal and JSON otherwise.
pub fn format() -> Format {
    match std::env::var("XNR_LOG_FORMAT").as_deref() {
        Ok("human") => Format::Human,
        Ok("json") => Format::Json,
        _ if std::io::stderr().is_terminal() => Format::Human,
        _ => Format::Json,
    }
}

/// The level `-v` (`verbose` times) and `-q` (`quiet` times) select around `info`.
pub fn level(verbose: u8, quiet: u8) -> &'static str {
    match i16::from(verbose) - i16::from(quiet) {
        ..=-3 => "off",
        -2 => "error",
        -1 => "warn",
        0 => "info",
        1 => "debug",
        _ => "trace",
    }
}

/// Installs the process's subscriber (once; later calls do nothing). An unreadable
/// `RUST_LOG` is reported and the `-v`/`-q` level used instead.
pub fn init(verbose: u8, quiet: u8) {
    let fallback = level(verbose, quiet);
    let (filter, bad) = match std::env::var("RUST_LOG") {
        Ok(spec) if !spec.trim().is_empty() => match EnvFilter::try_new(&spec) {
            Ok(f) => (f, None),
            Err(e) => (EnvFilter::new(fallback), Some(format!("RUST_LOG={spec:?} ignored: {e}"))),
        },
        _ => (EnvFilter::new(fallback), None),
    };
    let builder = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr);
    let installed = match format() {
        Format::Human => builder.with_target(false).try_init(),
        Format::Json => builder.json().flatten_event(true).with_current_span(false).try_init(),
    };
    if let (Ok(()), Some(bad)) = (installed, bad) {
        tracing::warn!("{bad}");
    }
}

/// A progress bar with rate and ETA, on standard error, for long work (datasets,
/// trials, soaks); indicatif draws nothing when standard error is not a terminal.
pub fn progress(len: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    bar.set_style(
        // A constant template: it parses.
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {per_sec} ETA {eta}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verbosity_moves_the_level_around_info() {
        assert_eq!(level(0, 0), "info");
        assert_eq!(level(1, 0), "debug");
        assert_eq!(level(5, 0), "trace");
        assert_eq!(level(0, 1), "warn");
        assert_eq!(level(0, 2), "error");
        assert_eq!(level(0, 9), "off");
        assert_eq!(level(2, 1), "debug");
    }
}
