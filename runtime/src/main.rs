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
use runtime::Isa;
use runtime::Model;
use runtime::PoolAllocator;
use runtime::Timings;
use runtime::config::Config;
use runtime::driver::{self, Hooks};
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
    /// Overrides `clock` ("lockstep" or "real-time").
    #[arg(long)]
    clock: Option<String>,
    /// Overrides `services.prefix`.
    #[arg(long)]
    prefix: Option<String>,
    /// Prints the default configuration and exits.
    #[arg(long)]
    print_config: bool,
    /// More log detail (-v debug, -vv trace); `RUST_LOG` overrides.
    #[arg(short, long, action = clap::ArgAction::Count)]
    verbose: u8,
    /// Less log detail (-q warnings, -qq errors only).
    #[arg(short, long, action = clap::ArgAction::Count)]
    quiet: u8,
    /// At exit, writes every cycle's timing as an HdrHistogram interval log here (plot
    /// it with HdrHistogram's HistogramLogAnalyzer or its online plotter).
    #[arg(long)]
    histograms: Option<PathBuf>,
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

fn start<const SIDE: usize, const G: usize>(config: &Config, art: &Artifact<'_>) -> Result<Timings, String> {
    let model =
        Model::<SIDE, G>::load(art, Isa::detect()).map_err(|e| format!("{}: {e}", config.model.artifact.display()))?;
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
    let hooks = Hooks { ready: &ready, steady: &steady, stopping: &stopping, inject: None };
    driver::run::<SIDE, G>(config, model, &STOP, &hooks).map_err(|e| e.to_string())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    logging::init(cli.verbose, cli.quiet);
    if cli.print_config {
        print!("{}", Config::default_toml());
        return ExitCode::SUCCESS;
    }
    let mut config = match &cli.config {
        Some(p) => match Config::load(p) {
            Ok(c) => c,
            Err(e) => {
                tracing::error!("{e}");
                return ExitCode::from(2);
            }
        },
        None => Config::default(),
    };
    if let Some(a) = cli.artifact {
        config.model.artifact = a;
    }
    if let Some(p) = cli.prefix {
        config.services.prefix = p;
    }
    if let Some(c) = cli.clock {
        match Config::parse(&format!("clock = {c:?}\n"), std::path::Path::new("--clock")) {
            Ok(parsed) => config.clock = parsed.clock,
            Err(e) => {
                tracing::error!("{e}");
                return ExitCode::from(2);
            }
        }
    }
    if let Err(e) = ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed)) {
        tracing::warn!("no SIGINT/SIGTERM handler ({e}); stop the runtime with SIGKILL");
    }
    runtime::lock_memory(config.realtime.lock_memory).log("process");
    let bytes = match std::fs::read(&config.model.artifact) {
        Ok(b) => b,
        Err(e) => {
            tracing::error!(artifact = %config.model.artifact.display(), "model artifact: {e}");
            return ExitCode::from(2);
        }
    };
    let art = match Artifact::decode(&bytes) {
        Ok(a) => a,
        Err(e) => {
            tracing::error!(artifact = %config.model.artifact.display(), "model artifact: {e}");
            return ExitCode::from(2);
        }
    };
    let (side, groups) = (art.shape.side, art.shape.groups);
    let started = std::time::Instant::now();
    let r = match (side, groups) {
        (64, 3) => start::<64, 3>(&config, &art),
        (64, 6) => start::<64, 6>(&config, &art),
        (128, 3) => start::<128, 3>(&config, &art),
        (128, 6) => start::<128, 6>(&config, &art),
        _ => Err(format!(
            "{}: a {side}x{side} model with {groups} groups; the runtime is built for 64 or 128 and 3 or 6",
            config.model.artifact.display()
        )),
    };
    match r {
        Ok(t) => {
            report(&t);
            match cli.histograms.map(|p| write_histograms(&t, &p, started.elapsed())) {
                Some(Err(e)) => {
                    tracing::error!("{e}");
                    ExitCode::FAILURE
                }
                _ => ExitCode::SUCCESS,
            }
        }
        Err(e) => {
            tracing::error!("{e}");
            ExitCode::FAILURE
        }
    }
}
