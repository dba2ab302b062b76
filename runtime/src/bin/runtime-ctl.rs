//! `runtime-ctl`: a command line for a running robot, over the same iceoryx2 services
//! as the simulator: send a task as text and wait for its outcome, echo the status or
//! the live explanation (text, or JSON lines with `--json`), list the services of the
//! domain and the nodes on each, and print a configuration with whether the running
//! robot runs exactly it (its status carries the fingerprint of its configuration).
//!
//! ```sh
//! runtime-ctl task "put the red cube on the purple cup"   # exit 0 holds, 1 failed, 2 refused (and why)
//! runtime-ctl status --json --count 5
//! runtime-ctl explain
//! runtime-ctl services
//! runtime-ctl config --config runtime.toml
//! ```

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand};
use iceoryx2::node::NodeView;
use iceoryx2::prelude::{CallbackProgression, NodeState, ZeroCopySend};
use iceoryx2::service::Service as _;
use runtime::IpcError;
use runtime::config::Config;
use runtime::ipc::{self, Sub};
use shared::Relation;
use shared::messages::{Explanation, RuntimeStatus, Stamp, TaskOutcome, TaskRequest};

/// A command line for a running robot.
#[derive(Parser, Debug)]
#[command(name = "runtime-ctl", version)]
struct Cli {
    /// The runtime's TOML configuration (its services, domain and prefix).
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    /// Overrides `services.prefix`.
    #[arg(long, global = true)]
    prefix: Option<String>,
    /// JSON lines instead of text.
    #[arg(long, global = true)]
    json: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Sends a task request and waits for its outcome (exit 0: the relation holds;
    /// 1: failed or aborted; 2: refused, or no answer in time).
    Task {
        /// The instruction, e.g. "put the red cube on the purple cup".
        text: String,
        /// Seconds to wait for the outcome.
        #[arg(long, default_value_t = 60.0)]
        timeout: f64,
    },
    /// Prints status messages as they come.
    Status {
        /// Stop after this many (0: until interrupted).
        #[arg(long, default_value_t = 0)]
        count: u64,
    },
    /// Prints the live explanation as it changes.
    Explain {
        /// Stop after this many (0: until interrupted).
        #[arg(long, default_value_t = 0)]
        count: u64,
    },
    /// Lists the services of the domain and the nodes on each.
    Services,
    /// Prints the configuration (the file's, with the defaults filled in) and whether
    /// the runtime on these services runs exactly it (exit 0), something else (1), or
    /// did not answer (2).
    Config,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    logging::init(0, 0);
    match run(&cli) {
        Ok(code) => code,
        Err(e) => {
            tracing::error!("{e}");
            ExitCode::from(2)
        }
    }
}

fn run(cli: &Cli) -> Result<ExitCode, String> {
    let mut config = match &cli.config {
        Some(p) => Config::load(p).map_err(|e| e.to_string())?,
        None => Config::default(),
    };
    if let Some(p) = &cli.prefix {
        config.services.prefix = p.clone();
    }
    let node = ipc::node("runtime-ctl", &config.services).map_err(|e| e.to_string())?;
    match &cli.command {
        Command::Task { text, timeout } => task(&node, &config, text, Duration::from_secs_f64(*timeout), cli.json),
        Command::Status { count } => echo::<RuntimeStatus>(&node, &config, &config.services.status, *count, |s| {
            if cli.json { status_json(s) } else { status_text(s) }
        }),
        Command::Explain { count } => {
            echo::<Explanation>(&node, &config, &config.services.explanation, *count, |e| explanation(e, cli.json))
        }
        Command::Services => services(&node, cli.json),
        Command::Config => show_config(&node, &config),
    }
    .map_err(|e| e.to_string())
}

fn subscriber<T: std::fmt::Debug + ZeroCopySend + 'static>(
    node: &ipc::IpcNode,
    config: &Config,
    service: &str,
) -> Result<Sub<T>, IpcError> {
    ipc::subscriber::<T>(node, &config.service_name(service))
}

/// The status (each change of task outcome or attempts) until the task ends.
fn task(node: &ipc::IpcNode, config: &Config, text: &str, timeout: Duration, json: bool) -> Result<ExitCode, Error> {
    let status = subscriber::<RuntimeStatus>(node, config, &config.services.status)?;
    // Before the request, so that the explanation carrying a refusal's reason is not missed.
    let explanations = subscriber::<Explanation>(node, config, &config.services.explanation)?;
    let tasks = ipc::publisher::<TaskRequest>(node, &config.service_name(&config.services.task))?;
    let deadline = Instant::now() + timeout;
    // The status before the request: a refusal shows as one more rejected task.
    let before = next(&status, deadline)?.ok_or(Error::NoRuntime)?;
    let request = TaskRequest::new(Stamp::new(1, runtime::monotonic_ns().max(1)), text)
        .map_err(|e| Error::Text(e.to_string()))?;
    ipc::send(&tasks, &request)?;
    let mut started = false;
    while let Some(s) = next(&status, deadline)? {
        if s.faults.rejected_tasks > before.faults.rejected_tasks {
            let why = refusal_of(&explanations, request.stamp, deadline)?;
            say(
                json,
                "refused",
                0,
                why.as_deref().unwrap_or("the runtime refused the request (no reason came in time)"),
            );
            return Ok(ExitCode::from(2));
        }
        let outcome = s.task_outcome().unwrap_or(TaskOutcome::None);
        started |= outcome == TaskOutcome::Running;
        if !started {
            continue;
        }
        let code = match outcome {
            TaskOutcome::Holds => 0,
            TaskOutcome::Failed | TaskOutcome::Aborted => 1,
            _ => continue,
        };
        say(json, outcome.word(), s.task_attempts, "");
        return Ok(ExitCode::from(code));
    }
    say(json, "timeout", 0, "no outcome in time");
    Ok(ExitCode::from(2))
}

/// Why the runtime refused the request stamped `request`: the reason the explanations
/// carry for it (it comes with the next frame's).
fn refusal_of(explanations: &Sub<Explanation>, request: Stamp, deadline: Instant) -> Result<Option<String>, Error> {
    while let Some(e) = next(explanations, deadline)? {
        let r = e.last_refusal;
        if r.request == request {
            return Ok(r.reason().ok().flatten().map(str::to_string));
        }
    }
    Ok(None)
}

/// `s` as the inside of a JSON string.
fn json_escaped(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out
}

fn say(json: bool, outcome: &str, attempts: u8, why: &str) {
    if json {
        let why = if why.is_empty() { String::new() } else { format!(r#","why":"{}""#, json_escaped(why)) };
        println!(r#"{{"outcome":"{outcome}","attempts":{attempts}{why}}}"#);
    } else if why.is_empty() {
        println!("{outcome} after {attempts} attempt(s)");
    } else {
        println!("{outcome}: {why}");
    }
}

/// The next message, waiting until `deadline`.
fn next<T: std::fmt::Debug + ZeroCopySend + Copy + 'static>(
    sub: &Sub<T>,
    deadline: Instant,
) -> Result<Option<T>, Error> {
    while Instant::now() < deadline {
        if let Some(sample) = sub.receive().map_err(|e| Error::Ipc(format!("{e:?}")))? {
            return Ok(Some(*sample));
        }
        std::thread::sleep(Duration::from_micros(200));
    }
    Ok(None)
}

fn echo<T: std::fmt::Debug + ZeroCopySend + Copy + 'static>(
    node: &ipc::IpcNode,
    config: &Config,
    service: &str,
    count: u64,
    show: impl Fn(&T) -> String,
) -> Result<ExitCode, Error> {
    let sub = subscriber::<T>(node, config, service)?;
    let mut n = 0;
    let forever = Instant::now() + Duration::from_secs(365 * 24 * 3600);
    while count == 0 || n < count {
        let Some(m) = next(&sub, forever)? else { break };
        println!("{}", show(&m));
        n += 1;
    }
    Ok(ExitCode::SUCCESS)
}

/// The status's codes as words ("?" for a code this client does not know): mode,
/// latched, last fault, task outcome.
fn words(s: &RuntimeStatus) -> [&'static str; 4] {
    [
        s.mode().map(|m| m.word()),
        s.latched().map(|f| f.word()),
        s.last_fault().map(|f| f.word()),
        s.task_outcome().map(|t| t.word()),
    ]
    .map(|w| w.unwrap_or("?"))
}

fn status_text(s: &RuntimeStatus) -> String {
    let [mode, latched, fault, task] = words(s);
    format!(
        "status {}: mode {mode}, latched {latched}, last fault {fault}, task {task} ({} attempts), cycles control {} perception {}, overruns {}/{}",
        s.stamp.sequence,
        s.task_attempts,
        s.control_cycles,
        s.perception_cycles,
        s.control_overruns,
        s.perception_overruns
    )
}

fn status_json(s: &RuntimeStatus) -> String {
    let [mode, latched, fault, task] = words(s);
    format!(
        r#"{{"sequence":{},"timestamp_ns":{},"mode":"{mode}","latched":"{latched}","last_fault":"{fault}","task_outcome":"{task}","task_attempts":{},"control_cycles":{},"perception_cycles":{},"control_overruns":{},"perception_overruns":{},"brakes":{},"rejected_tasks":{}}}"#,
        s.stamp.sequence,
        s.stamp.timestamp_ns,
        s.task_attempts,
        s.control_cycles,
        s.perception_cycles,
        s.control_overruns,
        s.perception_overruns,
        s.faults.brakes,
        s.faults.rejected_tasks
    )
}

fn explanation(e: &Explanation, json: bool) -> String {
    let rel = |c: u8| Relation::from_code(c).map_or("?", |r| r.name());
    let steps: Vec<String> = e
        .plan()
        .iter()
        .map(|s| {
            if json {
                format!(
                    r#"{{"frame":{},"target":{},"referent":{},"from":"{}","to":"{}"}}"#,
                    s.frame_sequence,
                    s.target,
                    s.referent,
                    rel(s.from),
                    rel(s.to)
                )
            } else {
                format!("frame {}: {} rel {}: {} -> {}", s.frame_sequence, s.target, s.referent, rel(s.from), rel(s.to))
            }
        })
        .collect();
    if json {
        format!(r#"{{"frame":{},"pairs":{},"plan":[{}]}}"#, e.frame_sequence, e.pair_count, steps.join(","))
    } else {
        format!("explanation at frame {} ({} pairs): {}", e.frame_sequence, e.pair_count, steps.join("; "))
    }
}

/// The configuration, then whether the runtime's status carries its fingerprint.
fn show_config(node: &ipc::IpcNode, config: &Config) -> Result<ExitCode, Error> {
    print!("{}", toml::to_string_pretty(config).map_err(|e| Error::Text(e.to_string()))?);
    let status = subscriber::<RuntimeStatus>(node, config, &config.services.status)?;
    let mine = config.fingerprint();
    let Some(s) = next(&status, Instant::now() + Duration::from_secs(5))? else {
        println!("# no runtime answered on these services");
        return Ok(ExitCode::from(2));
    };
    if s.config_fingerprint == mine {
        println!("# the runtime on these services runs this configuration (fingerprint {mine:016x})");
        Ok(ExitCode::SUCCESS)
    } else {
        println!(
            "# the runtime on these services runs another configuration (its fingerprint {:016x}, this one {mine:016x})",
            s.config_fingerprint
        );
        Ok(ExitCode::from(1))
    }
}

/// Every service of the domain, with the nodes on it.
fn services(node: &ipc::IpcNode, json: bool) -> Result<ExitCode, Error> {
    let mut rows = Vec::new();
    iceoryx2::prelude::ipc::Service::list(node.config(), |s| {
        let nodes: Vec<String> = s
            .dynamic_details
            .as_ref()
            .map(|d| {
                d.nodes
                    .iter()
                    .map(|n| match n {
                        NodeState::Alive(v) => v.details().as_ref().map_or("alive".into(), |d| d.name().to_string()),
                        NodeState::Dead(_) => "dead".into(),
                        _ => "?".into(),
                    })
                    .collect()
            })
            .unwrap_or_default();
        rows.push((s.static_details.name().to_string(), format!("{:?}", s.static_details.messaging_pattern()), nodes));
        CallbackProgression::Continue
    })
    .map_err(|e| Error::Ipc(format!("{e:?}")))?;
    rows.sort();
    for (name, pattern, nodes) in rows {
        if json {
            let nodes: Vec<String> = nodes.iter().map(|n| format!("{n:?}")).collect();
            println!(r#"{{"service":{name:?},"pattern":{pattern:?},"nodes":[{}]}}"#, nodes.join(","));
        } else {
            println!("{name}  ({pattern})  nodes: {}", nodes.join(", "));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Why a command failed.
#[derive(Debug)]
enum Error {
    Ipc(String),
    Text(String),
    NoRuntime,
}

impl From<IpcError> for Error {
    fn from(e: IpcError) -> Self {
        Error::Ipc(e.to_string())
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Error::Ipc(e) => write!(f, "iceoryx2: {e}"),
            Error::Text(e) => write!(f, "the task text: {e}"),
            Error::NoRuntime => {
                write!(f, "no status from a runtime on these services (is it running, on this prefix and domain?)")
            }
        }
    }
}
