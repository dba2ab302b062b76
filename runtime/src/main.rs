//! `runtime`: the robot-PC process. Loads a model artifact, the robot description and a
//! TOML configuration once, applies the real-time settings, opens the iceoryx2
//! services and runs the perception and control cycles until SIGINT / SIGTERM; then
//! prints what it measured. After start-up every allocation is served by the pool
//! allocator, and the exit report says how many reached the system allocator in steady
//! state (0).

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

use clap::Parser;
use runtime::PoolAllocator;
use runtime::Timings;
use runtime::config::Config;
use runtime::driver::{self, Hooks};
use runtime_core::Model;
use shared::artifact::Artifact;

#[global_allocator]
static POOL: PoolAllocator<{ 32 << 20 }> = PoolAllocator::new();

static STOP: AtomicBool = AtomicBool::new(false);
static STEADY_SYSTEM_CALLS: AtomicU64 = AtomicU64::new(0);

/// The robot-PC runtime: explains what the camera sees and repeats tasks on the arm.
#[derive(Parser, Debug)]
#[command(name = "runtime", version)]
struct Cli {
    /// The TOML configuration (every key optional; see `--print-config`).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Overrides `model.artifact`.
    #[arg(long)]
    artifact: Option<PathBuf>,
    /// Overrides `clock`.
    #[arg(long, value_enum)]
    clock: Option<runtime::config::ClockMode>,
    /// Overrides `services.prefix`.
    #[arg(long)]
    prefix: Option<String>,
    /// Prints the configuration this command line would run with (the file, the
    /// overrides, paths made absolute), each key with its documentation, and exits.
    #[arg(long)]
    print_config: bool,
    #[command(flatten)]
    verbosity: logging::Verbosity,
    /// At exit, writes every cycle's timing as an HdrHistogram interval log here (plot
    /// it with HdrHistogram's HistogramLogAnalyzer or its online plotter).
    #[arg(long)]
    histograms: Option<PathBuf>,
    /// Records every message in and out, and the viewer channels, to this MCAP file
    /// (open it in Foxglove; replay it with `runtime replay`).
    #[arg(long)]
    record: Option<PathBuf>,
    /// Serves the viewer channels live over the Foxglove WebSocket protocol (default
    /// 127.0.0.1:8765; connect Foxglove to ws://ADDR).
    #[arg(long, num_args = 0..=1, default_missing_value = "127.0.0.1:8765", value_name = "ADDR")]
    live: Option<String>,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(clap::Subcommand, Debug)]
enum Command {
    /// Replays a lockstep recording without IPC and compares every output bit for bit;
    /// exits 0 when identical, 1 at the first difference (reported), 2 on bad input.
    Replay {
        /// The MCAP file `--record` wrote.
        file: PathBuf,
        /// The instruction set to run the kernels on (portable, avx2, avx512, avx512-bf16); default
        /// the recorded one.
        #[arg(long)]
        isa: Option<String>,
        /// The artifact, where it is no longer at the recorded path (its hash must match).
        #[arg(long)]
        artifact: Option<PathBuf>,
    },
}

/// The exit report: every sample of the run (HDR histograms, within 0.1 %), one log
/// event per series.
fn report(t: &Timings) {
    let ms = |ns: u64| ns as f64 / 1e6;
    for (name, s) in t.named() {
        let s = s.summary();
        if s.count > 0 {
            tracing::info!(
                series = name,
                count = s.count,
                median_ms = ms(s.median),
                p99_ms = ms(s.p99),
                p999_ms = ms(s.p999),
                max_ms = ms(s.max),
                "exit report, the whole run"
            );
        }
    }
    tracing::info!(control = t.control_overruns, perception = t.perception_overruns, "exit report: overruns");
    tracing::info!(
        system_allocator_calls = STEADY_SYSTEM_CALLS.load(Ordering::SeqCst),
        "exit report: system-allocator calls in steady state"
    );
}

fn write_histograms(t: &Timings, path: &std::path::Path, run: std::time::Duration) -> Result<(), String> {
    let mut f = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    t.write_log(&mut f, run).map_err(|e| format!("{}: {e}", path.display()))?;
    tracing::info!(path = %path.display(), "histograms written (HdrHistogram interval log)");
    Ok(())
}

/// What to record, from the command line.
struct Recording<'a> {
    file: Option<&'a std::path::Path>,
    live: Option<(String, u16)>,
    /// The artifact's bytes, whose hash the recording names.
    #[cfg_attr(not(feature = "record"), allow(dead_code))]
    artifact: &'a [u8],
}

fn start<const SIDE: usize, const G: usize>(
    config: &Config,
    art: &Artifact<'_>,
    rec: &Recording<'_>,
) -> Result<Timings, String> {
    let isa = config.model.isa().map_err(|e| e.to_string())?;
    let model = Model::<SIDE, G>::load(art, isa).map_err(|e| format!("{}: {e}", config.model.artifact.display()))?;
    let recorder = open_recorder::<SIDE>(config, rec, isa, G)?;
    if !model.has_pose() {
        tracing::warn!(artifact = %config.model.artifact.display(), "no pose regressor: task requests will be refused");
    }
    let ready = || {
        POOL.arm();
        runtime::report_pool(&POOL);
        tracing::info!(clock = ?config.clock, "started");
    };
    let steady = || {
        POOL.reset_counters();
        tracing::info!(cycles = driver::STEADY_AFTER, "steady state");
    };
    // Counted before shutdown frees start-up's blocks and the report sorts its samples.
    let stopping = || STEADY_SYSTEM_CALLS.store(POOL.system_calls(), Ordering::SeqCst);
    let hooks = Hooks { ready: &ready, steady: &steady, stopping: &stopping, inject: None, record: tap_of(&recorder) };
    let r = driver::run::<SIDE, G>(config, model, &STOP, &hooks).map_err(|e| e.to_string());
    close_recorder(recorder, rec)?;
    r
}

/// The recorder `rec` asks for, started (every buffer allocated before the cycles).
#[cfg(feature = "record")]
fn open_recorder<const SIDE: usize>(
    config: &Config,
    rec: &Recording<'_>,
    isa: runtime_core::Isa,
    groups: usize,
) -> Result<Option<runtime::Recorder>, String> {
    Ok(if rec.file.is_some() || rec.live.is_some() {
        let options = runtime::RecordOptions {
            mcap: rec.file.map(Into::into),
            live: rec.live.clone(),
            metadata: runtime::replay_metadata(config, rec.artifact, isa),
            arm: config.arm().ok(),
            groups,
        };
        let r = runtime::Recorder::start::<SIDE>(options).map_err(|e| e.to_string())?;
        if let Some(port) = r.live_port() {
            tracing::info!(url = %format!("ws://{}:{port}", rec.live.as_ref().map_or("", |l| l.0.as_str())), "live view");
        }
        Some(r)
    } else {
        None
    })
}

#[cfg(feature = "record")]
fn tap_of(recorder: &Option<runtime::Recorder>) -> Option<&runtime::RecordTap> {
    recorder.as_ref().map(runtime::Recorder::tap)
}

/// Closes the recording, saying what it holds.
#[cfg(feature = "record")]
fn close_recorder(recorder: Option<runtime::Recorder>, rec: &Recording<'_>) -> Result<(), String> {
    if let Some(recorder) = recorder {
        let report = recorder.finish().map_err(|e| e.to_string())?;
        if report.dropped > 0 {
            tracing::warn!(dropped = report.dropped, "the recording's rings were full: records dropped");
        }
        tracing::info!(
            records = report.per_channel.iter().sum::<u64>(),
            dropped = report.dropped,
            file = %rec.file.map_or(String::new(), |f| f.display().to_string()),
            "recording closed"
        );
    }
    Ok(())
}

/// Without the `record` feature no recorder exists: asking for one is refused.
#[cfg(not(feature = "record"))]
fn open_recorder<const SIDE: usize>(
    _: &Config,
    rec: &Recording<'_>,
    _: runtime_core::Isa,
    _: usize,
) -> Result<Option<()>, String> {
    if rec.file.is_some() || rec.live.is_some() {
        return Err("--record and --live need the runtime built with its `record` feature (on by default)".into());
    }
    Ok(None)
}

#[cfg(not(feature = "record"))]
fn tap_of(_: &Option<()>) -> Option<&runtime::RecordTap> {
    None
}

#[cfg(not(feature = "record"))]
fn close_recorder(_: Option<()>, _: &Recording<'_>) -> Result<(), String> {
    Ok(())
}

/// `--live`'s address as (host, port).
fn live_address(addr: &str) -> Result<(String, u16), String> {
    let (host, port) = addr.rsplit_once(':').ok_or_else(|| format!("--live {addr:?}: expected HOST:PORT"))?;
    let port = port.parse().map_err(|e| format!("--live {addr:?}: port: {e}"))?;
    Ok((host.to_string(), port))
}

#[cfg(feature = "record")]
/// `runtime replay`: exit 0 identical, 1 different, 2 bad input.
fn replay(file: &std::path::Path, isa: Option<&str>, artifact: Option<&std::path::Path>) -> Result<bool, String> {
    let recording = runtime::replay::Recording::read(file).map_err(|e| e.to_string())?;
    let mut config = recording.config().map_err(|e| e.to_string())?;
    let (recorded_path, hash) = recording.artifact().map_err(|e| e.to_string())?;
    let path = artifact.map_or(recorded_path, Into::into);
    let bytes = std::fs::read(&path).map_err(|e| format!("artifact {}: {e}", path.display()))?;
    if shared::recording::fnv1a64(&bytes) != hash {
        return Err(format!("artifact {}: not the one recorded (FNV-1a {hash:016x})", path.display()));
    }
    config.model.artifact = path.clone();
    let isa_name = isa.unwrap_or(recording.isa().map_err(|e| e.to_string())?).to_string();
    let isa = runtime_core::Isa::named(&isa_name)
        .ok_or_else(|| format!("instruction set {isa_name:?}: not one of {}", runtime_core::Isa::names()))?;
    if !isa.available() {
        return Err(format!("instruction set {isa_name}: this processor lacks it"));
    }
    let art = Artifact::decode(&bytes).map_err(|e| format!("artifact {}: {e}", path.display()))?;
    let counts = recording.counts.clone();
    let (side, groups) = (art.shape.side, art.shape.groups);
    let report = runtime_core::with_model_shape!(
        side,
        groups,
        |S, G| replay_on::<S, G>(&config, &art, isa, recording),
        Err(format!("a {side}x{side} model with {groups} groups is not built in"))
    )?;
    let topics = shared::recording::RAW_CHANNELS;
    for (topic, n) in topics.iter().zip(report.compared) {
        if n > 0 {
            tracing::info!(topic, compared = n, recorded = counts.get(*topic).copied().unwrap_or(0), "replayed");
        }
    }
    match &report.first_difference {
        None => {
            println!(
                "bit-identical: {} inbound messages replayed on {isa_name}, {} outputs compared",
                report.inbound,
                report.compared.iter().sum::<usize>()
            );
            Ok(true)
        }
        Some(d) => {
            println!(
                "differs: {d} ({} outputs differ of {})",
                report.differences,
                report.compared.iter().sum::<usize>()
            );
            Ok(false)
        }
    }
}

/// Without the `record` feature there is nothing to replay with.
#[cfg(not(feature = "record"))]
fn replay(_: &std::path::Path, _: Option<&str>, _: Option<&std::path::Path>) -> Result<bool, String> {
    Err("replay needs the runtime built with its `record` feature (on by default)".into())
}

#[cfg(feature = "record")]
fn replay_on<const SIDE: usize, const G: usize>(
    config: &Config,
    art: &Artifact<'_>,
    isa: runtime_core::Isa,
    recording: runtime::replay::Recording,
) -> Result<runtime::replay::ReplayReport, String> {
    let model = Model::<SIDE, G>::load(art, isa).map_err(|e| e.to_string())?;
    runtime::replay::replay(config, model, recording).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    cli.verbosity.init();
    if let Some(Command::Replay { file, isa, artifact }) = &cli.command {
        return match replay(file, isa.as_deref(), artifact.as_deref()) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::FAILURE,
            Err(e) => {
                tracing::error!("{e}");
                ExitCode::from(2)
            }
        };
    }
    let (config, live) = match configured(&cli) {
        Ok(c) => c,
        Err(e) => {
            tracing::error!("{e}");
            return ExitCode::from(2);
        }
    };
    if cli.print_config {
        return print_config(config);
    }
    serve(&cli, &config, live)
}

/// The configuration the command line resolves to (file or defaults, then the flags
/// that override it), and the live view's address.
fn configured(cli: &Cli) -> Result<(Config, Option<(String, u16)>), String> {
    let live = cli.live.as_deref().map(live_address).transpose()?;
    let mut config = match &cli.config {
        Some(p) => Config::load(p).map_err(|e| e.to_string())?,
        None => Config::default(),
    };
    if let Some(a) = &cli.artifact {
        config.model.artifact = a.clone();
    }
    if let Some(p) = &cli.prefix {
        config.services.prefix = p.clone();
    }
    if let Some(c) = cli.clock {
        config.clock = c;
    }
    Ok((config, live))
}

/// Runs the robot process until it is stopped: the model loaded, the cycles started
/// at its shape, the timings reported at the end.
fn serve(cli: &Cli, config: &Config, live: Option<(String, u16)>) -> ExitCode {
    if let Err(e) = ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed)) {
        tracing::warn!("no SIGINT/SIGTERM handler ({e}); stop the runtime with SIGKILL");
    }
    runtime::lock_memory(config.realtime.lock_memory).log("process");
    let artifact = config.model.artifact.display();
    let bytes = match std::fs::read(&config.model.artifact) {
        Ok(b) => b,
        Err(e) => {
            tracing::error!(artifact = %artifact, "model artifact: {e}");
            return ExitCode::from(2);
        }
    };
    let art = match Artifact::decode(&bytes) {
        Ok(a) => a,
        Err(e) => {
            tracing::error!(artifact = %artifact, "model artifact: {e}");
            return ExitCode::from(2);
        }
    };
    let (side, groups) = (art.shape.side, art.shape.groups);
    let started = std::time::Instant::now();
    let rec = Recording { file: cli.record.as_deref(), live, artifact: &bytes };
    let r = runtime_core::with_model_shape!(
        side,
        groups,
        |S, G| start::<S, G>(config, &art, &rec),
        Err(format!(
            "{artifact}: a {side}x{side} model with {groups} groups; the runtime is built for sides 32, 64 and 128 with 3 or 6 groups"
        ))
    );
    let written = r.and_then(|t| {
        report(&t);
        cli.histograms.as_ref().map_or(Ok(()), |p| write_histograms(&t, p, started.elapsed()))
    });
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("{e}");
            ExitCode::FAILURE
        }
    }
}

/// `--print-config`: the resolved configuration, its paths absolute so that the printed
/// file runs the same from wherever it is saved.
fn print_config(mut config: Config) -> ExitCode {
    for p in [&mut config.model.artifact, &mut config.robot.description] {
        if !p.as_os_str().is_empty()
            && let Ok(a) = std::path::absolute(&*p)
        {
            *p = a;
        }
    }
    match config.commented_toml() {
        Ok(text) => {
            print!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            tracing::error!("{e}");
            ExitCode::from(2)
        }
    }
}
