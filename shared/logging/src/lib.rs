//! The logs of every binary (`runtime`, `hil-sim`, `trainer`): `tracing` events on
//! standard error, filtered by `RUST_LOG` when it is set (its directives, e.g.
//! `RUST_LOG=runtime=debug,iceoryx2=warn`) and otherwise by `-v`/`-q` around `info`;
//! human-readable on a terminal, one JSON object per line otherwise (a pipe, a file, a
//! service manager's journal), so logs read by a program need no parsing of prose.
//! `XNR_LOG_FORMAT=human|json` overrides the choice.
//!
//! iceoryx2's own logs come through `tracing` too (target `iceoryx2_bb_loggers`), at
//! errors only unless a directive names them (`iceoryx2=warn`): it warns on every start
//! that no configuration file exists, and its defaults are ours.
//!
//! The command-line pieces every binary shares live here too: the `-v`/`-q` flags
//! ([`Verbosity`], flattened into each binary's arguments), a flag that takes one word
//! of a closed vocabulary ([`one_of`]) and the progress bar of long work ([`progress`]).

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

/// The `-v`/`-q` flags of every binary (`#[command(flatten)]`).
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct Verbosity {
    /// More log detail (-v debug, -vv trace); `RUST_LOG` overrides.
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub verbose: u8,
    /// Less log detail (-q warnings, -qq errors only).
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    pub quiet: u8,
}

impl Verbosity {
    /// Installs the process's subscriber at this verbosity ([`init`]).
    pub fn init(self) {
        init(self.verbose, self.quiet);
    }
}

/// The filter directives: `RUST_LOG`'s, else the `-v`/`-q` level; iceoryx2 at errors
/// unless they name it.
pub fn directives(rust_log: Option<&str>, verbose: u8, quiet: u8) -> String {
    let base = match rust_log {
        Some(spec) if !spec.trim().is_empty() => spec.to_string(),
        _ => level(verbose, quiet).to_string(),
    };
    if base.contains("iceoryx2") { base } else { format!("{base},iceoryx2=error") }
}

/// Installs the process's subscriber (once; later calls do nothing). An unreadable
/// `RUST_LOG` is reported and the `-v`/`-q` level used instead.
pub fn init(verbose: u8, quiet: u8) {
    let fallback = directives(None, verbose, quiet);
    let (filter, bad) = match std::env::var("RUST_LOG") {
        Ok(spec) if !spec.trim().is_empty() => match EnvFilter::try_new(directives(Some(&spec), verbose, quiet)) {
            Ok(f) => (f, None),
            Err(e) => (EnvFilter::new(&fallback), Some(format!("RUST_LOG={spec:?} ignored: {e}"))),
        },
        _ => (EnvFilter::new(&fallback), None),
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

/// A command-line value that is one of `all`, by its word: `--help` lists the words,
/// and clap refuses any other naming the ones it takes. For the closed vocabularies of
/// crates that build without clap (`shared`'s set kinds, ablations, instruction sets).
pub fn one_of<T: Clone + Send + Sync + 'static>(
    all: &'static [T],
    word: fn(&T) -> &'static str,
) -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(all.iter().map(word)).map(move |w| {
        // The parser let through only the words of `all`.
        all.iter().find(|v| word(v) == w).cloned().expect("a listed word")
    })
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

    #[test]
    fn iceoryx2_stays_at_errors_unless_named() {
        assert_eq!(directives(None, 1, 0), "debug,iceoryx2=error");
        assert_eq!(directives(Some("runtime=trace"), 0, 0), "runtime=trace,iceoryx2=error");
        assert_eq!(directives(Some("info,iceoryx2=warn"), 0, 0), "info,iceoryx2=warn");
        assert_eq!(directives(Some("  "), 0, 1), "warn,iceoryx2=error");
    }
}
