//! `trainer`: train a model, train its pose regressor, inspect an artifact.

use std::error::Error;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use logging::one_of;
use shared::artifact::Ablation;
use trainer::Profile;
use trainer::{Outcome, TrainOptions, train};

#[derive(Parser)]
#[command(name = "trainer", version, about = "Offline trainer for the disentangled relational model")]
struct Cli {
    #[command(subcommand)]
    command: Command,
    #[command(flatten)]
    verbosity: logging::Verbosity,
}

/// `trainer train`'s flags.
#[derive(clap::Args)]
struct TrainArgs {
    /// Dataset directory (`hil-sim dataset ...`) or robot demo set (`hil-sim demos robot`).
    #[arg(long)]
    data: PathBuf,
    /// The training profile.
    #[arg(long, value_parser = one_of(&Profile::ALL, |p| p.name), default_value = "cpu")]
    profile: Profile,
    /// The loss terms trained with (the paper's four ablations).
    #[arg(long, value_parser = one_of(&Ablation::ALL, |a| a.name()), default_value = "full")]
    ablation: Ablation,
    /// Artifact to write; checkpoint, metrics CSV, plots and summary go beside it.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the split, order, initialisation and noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Continue from the checkpoint beside `--out`.
    #[arg(long)]
    resume: bool,
    /// Epochs (default: the profile's).
    #[arg(long)]
    epochs: Option<u32>,
    /// Override alpha (reconstruction weight).
    #[arg(long)]
    alpha: Option<f32>,
    /// Override beta (KL weight).
    #[arg(long)]
    beta: Option<f32>,
    /// Override gamma_obj.
    #[arg(long)]
    gamma_obj: Option<f32>,
    /// Where to train: cpu (default), cuda[:N] (built with --features cuda) or wgpu
    /// (built with --features wgpu).
    #[arg(long, default_value = "cpu")]
    device: trainer::DeviceChoice,
    /// Override gamma_rel.
    #[arg(long)]
    gamma_rel: Option<f32>,
    /// What the object heads read while training: the sampled z (the paper's) or
    /// its mean (what the runtime names objects from).
    #[arg(long, value_enum, default_value = "sample")]
    heads_read: trainer::HeadInput,
    /// The form of the object heads: linear on their dimension of z (the paper's) or
    /// quadratic (on the dimension and its square).
    #[arg(long, value_enum, default_value = "linear")]
    object_heads: trainer::HeadKind,
}

#[derive(Subcommand)]
enum Command {
    /// Train a model on a dataset (or the robot demo set) and export its artifact.
    Train(TrainArgs),
    /// Train the pose regressor on the robot demos (model frozen) and write it into the artifact.
    TrainPose {
        /// The robot model's artifact.
        #[arg(long)]
        artifact: PathBuf,
        /// The robot demo set (`hil-sim demos robot`).
        #[arg(long)]
        demos: PathBuf,
        /// Write here instead of in place.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Seed of the initialisation and order.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Epochs.
        #[arg(long, default_value_t = 10)]
        epochs: u32,
        /// Where to train: cpu (default), cuda[:N] or wgpu (see `train --help`).
        #[arg(long, default_value = "cpu")]
        device: trainer::DeviceChoice,
    },
    /// Evaluate an artifact on the demo sets with the runtime's code (paper Table 2, figures 5 and 6).
    Eval {
        /// The BlocksWorld model's artifact.
        #[arg(long)]
        artifact: PathBuf,
        /// The robot model's artifact, with its pose regressor (for the pose MAE).
        #[arg(long)]
        robot_artifact: Option<PathBuf>,
        /// Folder holding the `repetitive`, `chained` and `robot` demo sets.
        #[arg(long)]
        demos: PathBuf,
        /// Where metrics.json, results.md and the plots go.
        #[arg(long)]
        out: PathBuf,
    },
    /// A reduced-precision instruction set against f32 on the runtime model: the
    /// largest relative gap of z and c over every object and pair of the sets' frames,
    /// and the demonstrations whose explained plan changes (JSON on stdout).
    Precision {
        /// The model's artifact.
        #[arg(long)]
        artifact: PathBuf,
        /// Folder holding the demo sets.
        #[arg(long)]
        demos: PathBuf,
        /// The sets under `demos` to run (a BlocksWorld model: repetitive, chained; the
        /// robot model: robot).
        #[arg(long, value_delimiter = ',', default_value = "repetitive,chained")]
        sets: Vec<String>,
        /// The set measured.
        #[arg(long, value_parser = one_of(&runtime_core::Isa::ALL, |i| i.name()), default_value = "avx512-bf16")]
        isa: runtime_core::Isa,
        /// The f32 set it is measured against.
        #[arg(long, value_parser = one_of(&runtime_core::Isa::ALL, |i| i.name()), default_value = "avx512")]
        baseline: runtime_core::Isa,
    },
    /// The explanation rules on perfect perception: the labeller's labels where a
    /// camera can judge them and the true motion, in place of the model (no network).
    EvalOracle {
        /// Folder holding the `repetitive` and `chained` demo sets.
        #[arg(long)]
        demos: PathBuf,
    },
    /// Refit K on a trained model (no retraining): every group's label normals, unknown
    /// component and priors from the model's latents on the dataset's held-out scenes
    /// (half of them fit, the other half measure accuracy and unknown rate); also reads
    /// format-2 artifacts and writes format 3.
    RefitK {
        /// The artifact to refit.
        #[arg(long)]
        artifact: PathBuf,
        /// The dataset it was trained on (BlocksWorld folder or robot demo set).
        #[arg(long)]
        data: PathBuf,
        /// Where the refitted artifact goes (default: over the input).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The seed of the training run (its held-out split).
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Print a markdown page comparing the results in a folder (what scripts/eval-all.sh made).
    Compare {
        /// The results folder.
        #[arg(long, default_value = "results")]
        results: PathBuf,
    },
    /// Print an artifact's metadata, shapes, per-group accuracy, K and pose regressor.
    Inspect {
        /// The artifact.
        file: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    cli.verbosity.init();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            tracing::error!("{e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<ExitCode, Box<dyn Error>> {
    match cli.command {
        Command::Train(a) => train_command(a),
        Command::TrainPose { artifact, demos, out, seed, epochs, device } => {
            let report = trainer::train_pose(&artifact, &demos, out.as_deref(), seed, epochs, device)?;
            let json = serde_json::to_string_pretty(&report).expect("json");
            let path = trainer::with_suffix(&report.artifact, ".pose.json");
            std::fs::write(&path, &json).map_err(|e| format!("{}: {e}", path.display()))?;
            println!("{json}");
            Ok(ExitCode::SUCCESS)
        }
        Command::Eval { artifact, robot_artifact, demos, out } => {
            let m = trainer::eval::run(&artifact, robot_artifact.as_deref(), &demos, &out)?;
            println!("{}", serde_json::to_string_pretty(&m).expect("json"));
            Ok(ExitCode::SUCCESS)
        }
        Command::Precision { artifact, demos, sets, isa, baseline } => {
            precision(&artifact, &demos, &sets, isa, baseline)
        }
        Command::EvalOracle { demos } => {
            let m = trainer::eval::oracle(&demos)?;
            println!("{}", serde_json::to_string_pretty(&m).expect("json"));
            Ok(ExitCode::SUCCESS)
        }
        Command::RefitK { artifact, data, out, seed } => {
            let out = out.unwrap_or_else(|| artifact.clone());
            let q = trainer::refit(&artifact, &data, seed, &out)?;
            println!("{}", serde_json::to_string_pretty(&q).expect("json"));
            Ok(ExitCode::SUCCESS)
        }
        Command::Compare { results } => {
            print!("{}", trainer::comparison_page(&results)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Inspect { file } => {
            let bytes = std::fs::read(&file).map_err(|e| format!("{}: {e}", file.display()))?;
            let text = trainer::artifact_report(&bytes).map_err(|e| format!("{}: {e}", file.display()))?;
            print!("{text}");
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// `trainer train`: the profile's weights with the flags' overrides, trained.
fn train_command(a: TrainArgs) -> Result<ExitCode, Box<dyn Error>> {
    let TrainArgs {
        data,
        profile,
        ablation,
        out,
        seed,
        resume,
        epochs,
        alpha,
        beta,
        gamma_obj,
        gamma_rel,
        device,
        heads_read,
        object_heads,
    } = a;
    let mut weights = profile.weights.ablated(ablation);
    weights.alpha = alpha.unwrap_or(weights.alpha);
    weights.beta = beta.unwrap_or(weights.beta);
    weights.gamma_obj = gamma_obj.unwrap_or(weights.gamma_obj);
    weights.gamma_rel = gamma_rel.unwrap_or(weights.gamma_rel);
    let opts = TrainOptions {
        data,
        profile,
        ablation,
        weights,
        seed,
        out,
        resume,
        progress: true,
        stop_after: None,
        epochs,
        device,
        heads: heads_read,
        head_kind: object_heads,
    };
    match train(&opts)? {
        Outcome::Finished(s) => {
            println!("{}", serde_json::to_string_pretty(&*s).expect("json"));
            Ok(ExitCode::SUCCESS)
        }
        Outcome::Interrupted { step, checkpoint } => {
            tracing::warn!(step, checkpoint = %checkpoint.display(), "interrupted; continue with --resume");
            Ok(ExitCode::from(130))
        }
    }
}

/// `trainer precision`: the reduced-precision kernels against f32 on demo sets.
fn precision(
    artifact: &std::path::Path,
    demos: &std::path::Path,
    sets: &[String],
    isa: runtime_core::Isa,
    baseline: runtime_core::Isa,
) -> Result<ExitCode, Box<dyn Error>> {
    let bytes = std::fs::read(artifact).map_err(|e| format!("{}: {e}", artifact.display()))?;
    let art = shared::artifact::Artifact::decode(&bytes).map_err(|e| format!("{}: {e}", artifact.display()))?;
    let opened: Vec<shared::dataset::DemoSet> =
        sets.iter().map(|s| shared::dataset::DemoSet::open(&demos.join(s))).collect::<Result<_, _>>()?;
    let refs: Vec<&shared::dataset::DemoSet> = opened.iter().collect();
    if !isa.available() {
        eprintln!("note: this processor lacks {}; its portable emulation runs (slowly)", isa.name());
    }
    let r = trainer::compare_precision(&art, &refs, isa, baseline)?;
    println!("{}", serde_json::to_string_pretty(&r).expect("json"));
    eprintln!("agrees within 1e-2 with no plan changed: {}", if r.agrees(1e-2) { "yes" } else { "no" });
    Ok(ExitCode::SUCCESS)
}
