//! The training loop: seeded data order and noise (so the same seed and data give the
//! same weights, with or without a resume in between), Adam, a progress bar with every
//! loss term, a per-step metrics CSV, a checkpoint each epoch and on Ctrl-C, then K,
//! the held-out quality, the artifact, the loss curve and the violin plots.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use shared::artifact::{Ablation, OwnedArtifact, OwnedMetadata, Quality};

use crate::evaluation::plot;
use crate::net::loss::{self, TermValues, Weights};
use crate::net::model::{HeadInput, HeadKind, Net, NetConfig};
use crate::net::profile::Profile;
use crate::training::data::{Batch, Dataset, epoch_items};
use crate::training::export;
use crate::training::k_fit;
use crate::training::latents::{Latents, latents};

/// What to train.
#[derive(Clone, Debug)]
pub struct TrainOptions {
    /// Dataset or robot demo set directory.
    pub data: PathBuf,
    /// Profile.
    pub profile: Profile,
    /// Ablation.
    pub ablation: Ablation,
    /// Loss weights (the paper's for the ablation unless overridden).
    pub weights: Weights,
    /// Seed of the split, the order, the initialisation and the noise.
    pub seed: u64,
    /// Artifact path; the checkpoint, CSV, plots and summary go beside it.
    pub out: PathBuf,
    /// Continue from the checkpoint beside `out`.
    pub resume: bool,
    /// Show the progress bar.
    pub progress: bool,
    /// Stop (as if interrupted) after this many steps in total: for tests of resume.
    pub stop_after: Option<u64>,
    /// Epochs, if not the profile's.
    pub epochs: Option<u32>,
    /// Where the tensors live.
    pub device: crate::net::device::DeviceChoice,
    /// What the object heads read while training.
    pub heads: HeadInput,
    /// The form of the object heads.
    pub head_kind: HeadKind,
}

/// Why training failed.
#[derive(Debug)]
pub enum TrainError {
    /// The data.
    Data(crate::training::data::DataError),
    /// A file could not be written or read.
    Io(String),
    /// A plot could not be written.
    Plot(canvas::CanvasError),
    /// The device asked for is not in this build.
    Device(crate::net::device::DeviceError),
    /// K could not be fitted (a group lacks a label in the held-out data).
    Gaussians(String),
    /// The loss became NaN or infinite.
    Diverged {
        /// Global step.
        step: u64,
    },
}

impl std::fmt::Display for TrainError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TrainError::Data(e) => write!(f, "{e}"),
            TrainError::Io(m) => write!(f, "{m}"),
            TrainError::Plot(e) => write!(f, "{e}"),
            TrainError::Device(m) => write!(f, "{m}"),
            TrainError::Gaussians(m) => write!(f, "fitting K: {m}"),
            TrainError::Diverged { step } => write!(f, "the loss is not finite at step {step} (diverged)"),
        }
    }
}

impl std::error::Error for TrainError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            TrainError::Data(e) => Some(e),
            TrainError::Plot(e) => Some(e),
            _ => None,
        }
    }
}

impl From<crate::training::data::DataError> for TrainError {
    fn from(e: crate::training::data::DataError) -> Self {
        TrainError::Data(e)
    }
}

/// How a run ended.
pub enum Outcome {
    /// Trained and exported.
    Finished(Box<TrainSummary>),
    /// Stopped early (Ctrl-C or `stop_after`) with a checkpoint to resume from.
    Interrupted {
        /// Global step reached.
        step: u64,
        /// Checkpoint directory.
        checkpoint: PathBuf,
    },
}

/// A finished run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TrainSummary {
    /// Profile.
    pub profile: String,
    /// Ablation.
    pub ablation: String,
    /// Seed.
    pub seed: u64,
    /// alpha, beta, gamma_obj, gamma_rel.
    pub loss_weights: [f32; 4],
    /// Each weighted term's mean share of the loss over the second half of training.
    pub loss_shares: Vec<(String, f32)>,
    /// The trainer's source revision ("+dirty" if modified).
    pub source_revision: String,
    /// The device it trained on (`--device`).
    pub device: String,
    /// Dataset identifier.
    pub dataset: String,
    /// Epochs.
    pub epochs: u32,
    /// Steps.
    pub steps: u64,
    /// Training time (seconds, this and earlier sessions of a resumed run).
    pub train_seconds: f64,
    /// Mean ms per step.
    pub ms_per_step: f64,
    /// Loss terms of the last step.
    pub last_total: f32,
    /// Per group: name and K's held-out accuracy.
    pub group_accuracy: Vec<(String, f32)>,
    /// Per object head: name and held-out accuracy.
    pub object_accuracy: Vec<(String, f32)>,
    /// Per object head: name and held-out confusion counts, `[true label][predicted]`
    /// in the vocabulary's order.
    pub object_confusion: Vec<(String, Vec<Vec<u32>>)>,
    /// What the object heads read while training (`sample` or `mean`).
    pub heads_read: String,
    /// The form of the object heads (`linear` or `quadratic`).
    pub object_heads: String,
    /// Held-out labelled pairs.
    pub validation_pairs: usize,
    /// What K was fitted on.
    pub k_fitted_on: String,
    /// The artifact.
    pub artifact: PathBuf,
}

/// Where the checkpoint of an artifact path lives.
pub fn checkpoint_dir(out: &Path) -> PathBuf {
    with_suffix(out, ".ckpt")
}

/// `out` with `suffix` appended to its file name.
pub fn with_suffix(out: &Path, suffix: &str) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

#[derive(serde::Serialize, serde::Deserialize, Debug, Clone, PartialEq)]
struct State {
    epoch: u32,
    step_in_epoch: usize,
    global_step: u64,
    train_seconds: f64,
    seed: u64,
    profile: String,
    ablation: String,
    dataset: String,
    /// alpha, beta, gamma_obj, gamma_rel (absent in checkpoints made before they were
    /// recorded: such a checkpoint is refused).
    #[serde(default)]
    loss_weights: Option<[f32; 4]>,
    /// What the object heads read (checkpoints made before the choice read the sample).
    #[serde(default = "paper_heads")]
    heads: HeadInput,
    /// The form of the object heads (checkpoints made before the choice: linear).
    #[serde(default = "paper_head_kind")]
    head_kind: HeadKind,
}

fn paper_head_kind() -> HeadKind {
    HeadKind::Linear
}

fn paper_heads() -> HeadInput {
    HeadInput::Sample
}

impl State {
    /// A run of `opts` on `ds` that has not stepped yet.
    fn fresh(opts: &TrainOptions, ds: &Dataset) -> State {
        State {
            epoch: 0,
            step_in_epoch: 0,
            global_step: 0,
            train_seconds: 0.0,
            seed: opts.seed,
            profile: opts.profile.name.into(),
            ablation: opts.ablation.name().into(),
            dataset: ds.id.clone(),
            loss_weights: Some(weights_of(&opts.weights)),
            heads: opts.heads,
            head_kind: opts.head_kind,
        }
    }

    /// The checkpoint's state in `ckpt`, refused naming every field where it is not of
    /// the run `run` describes.
    fn saved(ckpt: &Path, run: &State) -> Result<State, TrainError> {
        let sp = ckpt.join("state.json");
        let text = std::fs::read_to_string(&sp).map_err(io(&sp))?;
        let saved: State = serde_json::from_str(&text).map_err(io(&sp))?;
        let differ = saved.differences(run);
        if !differ.is_empty() {
            let what: Vec<String> =
                differ.iter().map(|(name, was, now)| format!("{name}: checkpoint {was}, this run {now}")).collect();
            return Err(TrainError::Io(format!(
                "{}: the checkpoint is of another run ({}); resume with the same values or train afresh",
                sp.display(),
                what.join("; ")
            )));
        }
        Ok(saved)
    }

    /// What a resume must match, by name: `(field, checkpoint's value, this run's value)`
    /// for each that differs. The epoch count may change (it is not the run's identity).
    fn differences(&self, run: &State) -> Vec<(&'static str, String, String)> {
        let mut d = Vec::new();
        let mut check = |name: &'static str, a: String, b: String| {
            if a != b {
                d.push((name, a, b));
            }
        };
        check("seed", self.seed.to_string(), run.seed.to_string());
        check("profile", self.profile.clone(), run.profile.clone());
        check("ablation", self.ablation.clone(), run.ablation.clone());
        check("data", self.dataset.clone(), run.dataset.clone());
        check("heads-read", self.heads.word().into(), run.heads.word().into());
        check("object-heads", self.head_kind.word().into(), run.head_kind.word().into());
        let names = ["alpha", "beta", "gamma-obj", "gamma-rel"];
        match (self.loss_weights, run.loss_weights) {
            (Some(a), Some(b)) => {
                for (k, name) in names.iter().enumerate() {
                    check(name, a[k].to_string(), b[k].to_string());
                }
            }
            (a, b) => check("loss weights", format!("{a:?}"), format!("{b:?}")),
        }
        d
    }
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn install_ctrlc() {
    static ONCE: OnceLock<()> = OnceLock::new();
    ONCE.get_or_init(|| {
        // Another handler already installed (tests, embedding) is not an error: the run
        // just cannot be stopped by Ctrl-C then.
        let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    });
}

/// alpha, beta, gamma_obj, gamma_rel.
fn weights_of(w: &Weights) -> [f32; 4] {
    [w.alpha, w.beta, w.gamma_obj, w.gamma_rel]
}

/// The network shapes a profile trains on a dataset.
pub(crate) fn net_config(profile: &Profile, groups: usize, quadratic_heads: bool) -> NetConfig {
    NetConfig {
        side: profile.side,
        groups,
        object_heads: crate::training::data::OBJECT_HEADS.iter().map(|a| a.label_count()).collect(),
        quadratic_heads,
        decoder_side: profile.decoder_side,
        decoder_width: profile.decoder_width,
    }
}

fn io<E: std::fmt::Display>(p: &Path) -> impl FnOnce(E) -> TrainError + '_ {
    move |e| TrainError::Io(format!("{}: {e}", p.display()))
}

/// Per-step noise seed: a function of the run seed and the step alone, so a resumed run
/// draws what an uninterrupted one would.
fn step_seed(seed: u64, step: u64) -> u64 {
    let mut z = seed ^ step.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z ^ (z >> 27)
}

/// One optimisation step's inputs as tensors.
pub(crate) struct StepTensors {
    /// Images.
    pub images: Tensor<4>,
    /// Reconstruction targets.
    pub targets: Tensor<4>,
    /// Target image per pair.
    pub target: Tensor<1, Int>,
    /// Referent image per pair.
    pub referent: Tensor<1, Int>,
}

/// Moves a batch to `device`.
pub(crate) fn tensors(batch: &Batch, side: usize, recon_side: usize, device: &Device) -> StepTensors {
    let n = batch.n;
    let idx = |v: &[i64]| {
        let v = if v.is_empty() { vec![0] } else { v.to_vec() };
        let len = v.len();
        Tensor::<1, Int>::from_data(TensorData::new(v, [len]), device)
    };
    StepTensors {
        images: Tensor::from_data(TensorData::new(batch.images.clone(), [n, 5, side, side]), device),
        targets: Tensor::from_data(TensorData::new(batch.targets.clone(), [n, 5, recon_side, recon_side]), device),
        target: idx(&batch.target),
        referent: idx(&batch.referent),
    }
}

/// Trains, exports and reports.
pub fn train(opts: &TrainOptions) -> Result<Outcome, TrainError> {
    install_ctrlc();
    INTERRUPTED.store(false, Ordering::SeqCst);
    let p = &opts.profile;
    let epochs = opts.epochs.unwrap_or(p.epochs);
    let ds = Dataset::open(&opts.data)?;
    ds.require_side(p.side)?;
    let (train_frames, val_frames) = frames_of(opts, &ds);
    let cfg = net_config(p, ds.groups.len(), opts.head_kind == HeadKind::Quadratic);
    let device = opts.device.training_device().map_err(TrainError::Device)?;
    let mut net = Net::new(&cfg, &device, opts.seed);
    let mut optim = AdamConfig::new().with_beta_1(0.9).with_beta_2(0.999).with_epsilon(1e-8).init();

    let ckpt = checkpoint_dir(&opts.out);
    let csv_path = with_suffix(&opts.out, ".metrics.csv");
    if let Some(parent) = opts.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(io(parent))?;
    }
    let mut state = State::fresh(opts, &ds);
    let mut rows: Vec<String> = Vec::new();
    if opts.resume {
        (net, optim, state, rows) = resumed(&ckpt, &csv_path, &state, net, optim)?;
    }

    let per_epoch = epoch_items(&ds, &train_frames, p.batching, opts.seed, 0).len();
    let mut run = RunProgress::new(opts, per_epoch as u64 * u64::from(epochs), &state);
    let mut batch = Batch::default();
    let mut last = TermValues::default();
    while state.epoch < epochs {
        let items = epoch_items(&ds, &train_frames, p.batching, opts.seed, u64::from(state.epoch));
        let lr = p.lr_at(state.epoch);
        while state.step_in_epoch < items.len() {
            let t0 = Instant::now();
            batch.fill(&ds, &items[state.step_in_epoch], p.decoder_side);
            (net, last) = learn(net, &mut optim, opts, &batch, &device, (state.global_step, lr))?;
            rows.push(run.step(opts, &mut state, epochs, &last, batch.pairs(), t0.elapsed().as_secs_f64()));
            if INTERRUPTED.load(Ordering::SeqCst) || opts.stop_after.is_some_and(|s| state.global_step >= s) {
                state.train_seconds = run.seconds();
                save_checkpoint(&ckpt, &net, &optim, &state)?;
                write_csv(&csv_path, &rows)?;
                run.bar.abandon_with_message(format!("stopped at step {}; resume with --resume", state.global_step));
                return Ok(Outcome::Interrupted { step: state.global_step, checkpoint: ckpt });
            }
        }
        state.epoch += 1;
        state.step_in_epoch = 0;
        state.train_seconds = run.seconds();
        save_checkpoint(&ckpt, &net, &optim, &state)?;
        write_csv(&csv_path, &rows)?;
    }
    run.bar.finish_with_message(format!("trained: loss {:.1}", last.total));
    state.train_seconds = run.seconds();
    write_csv(&csv_path, &rows)?;
    loss_plot(&csv_path, &with_suffix(&opts.out, ".loss.png"))?;
    let finished = Finished { ds: &ds, train_frames: &train_frames, val_frames: &val_frames, epochs, rows: &rows };
    export_and_report(opts, &net.valid(), &finished, &state, &last)
}

/// The model, optimiser, state and metrics rows saved in the checkpoint `ckpt` (the
/// rows up to its step), refused if it is not this run's (`fresh`).
fn resumed(
    ckpt: &Path,
    csv_path: &Path,
    fresh: &State,
    net: Net,
    optim: burn::optim::ModuleOptimizer,
) -> Result<(Net, burn::optim::ModuleOptimizer, State, Vec<String>), TrainError> {
    let saved = State::saved(ckpt, fresh)?;
    let mp = ckpt.join("model.bpk");
    let net = net.try_load_file(&mp).map_err(|e| TrainError::Io(format!("{}: {e:?}", mp.display())))?;
    let op = ckpt.join("optim.bpk");
    let optim = optim.load(&op).map_err(|e| TrainError::Io(format!("{}: {e:?}", op.display())))?;
    let mut rows = Vec::new();
    if let Ok(text) = std::fs::read_to_string(csv_path) {
        rows = text.lines().skip(1).take(saved.global_step as usize).map(String::from).collect();
    }
    Ok((net, optim, saved, rows))
}

/// One optimisation step on `batch` at (global step, learning rate): forward with
/// the step's noise, the loss terms, backward, Adam. A loss that is not finite stops
/// the run.
fn learn(
    net: Net,
    optim: &mut burn::optim::ModuleOptimizer,
    opts: &TrainOptions,
    batch: &Batch,
    device: &Device,
    (step, lr): (u64, f64),
) -> Result<(Net, TermValues), TrainError> {
    let p = &opts.profile;
    let decode = opts.weights.alpha != 0.0;
    let t = tensors(batch, p.side, p.decoder_side, device);
    let noise = step_seed(opts.seed, step);
    let f = net.forward(t.images, t.target, t.referent, Some(noise), decode.then_some(p.decoder_side), opts.heads);
    let terms = loss::loss_terms(&f, batch, decode.then_some(t.targets), opts.weights);
    let last = terms.values();
    if !last.total.is_finite() {
        return Err(TrainError::Diverged { step });
    }
    let grads = GradientsParams::from_grads(terms.total.backward(), &net);
    Ok((optim.step(lr, net, grads), last))
}

/// The training and held-out frames of a run (the profile's cap spread evenly over each).
fn frames_of(opts: &TrainOptions, ds: &Dataset) -> (Vec<usize>, Vec<usize>) {
    let (mut train_frames, mut val_frames) = ds.split(opts.seed);
    if let Some(m) = opts.profile.max_frames {
        // Evenly spaced, so a demo set's labelled starts and ends are both represented.
        train_frames = spread(&train_frames, m);
        val_frames = spread(&val_frames, (m / 2).max(8));
    }
    if opts.progress {
        tracing::info!(
            dataset = %ds.path.display(),
            training = train_frames.len(),
            held_out = val_frames.len(),
            labels = ?ds.groups.iter().map(|g| g.word()).zip(ds.label_counts(&train_frames)).collect::<Vec<_>>(),
            "frames"
        );
    }
    (train_frames, val_frames)
}

/// A run's progress: the bar, its clock, and a plain line every 25 steps where the bar
/// cannot draw.
struct RunProgress {
    bar: ProgressBar,
    started: Instant,
    first_step: u64,
    seconds_before: f64,
    total: u64,
    stderr_is_terminal: bool,
}

impl RunProgress {
    fn new(opts: &TrainOptions, total: u64, state: &State) -> RunProgress {
        let bar = if opts.progress {
            ProgressBar::new(total)
        } else {
            ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden())
        };
        bar.set_style(
            ProgressStyle::with_template("{elapsed_precise} [{bar:28}] {pos}/{len} ETA {eta} {msg}")
                .expect("template")
                .progress_chars("=> "),
        );
        bar.set_position(state.global_step);
        RunProgress {
            bar,
            started: Instant::now(),
            first_step: state.global_step,
            seconds_before: state.train_seconds,
            total,
            stderr_is_terminal: std::io::IsTerminal::is_terminal(&std::io::stderr()),
        }
    }

    /// Seconds trained, the checkpoint's before this run included.
    fn seconds(&self) -> f64 {
        self.seconds_before + self.started.elapsed().as_secs_f64()
    }

    /// Counts a step of `dt` seconds over `pairs` pairs with terms `last`; returns its
    /// metrics CSV row.
    fn step(
        &mut self,
        opts: &TrainOptions,
        state: &mut State,
        epochs: u32,
        last: &TermValues,
        pairs: usize,
        dt: f64,
    ) -> String {
        let pairs_s = pairs as f64 / dt;
        let shares = last.shares(&opts.weights);
        let joined = |v: [f32; 5], f: fn(&f32) -> String| v.iter().map(f).collect::<Vec<_>>().join(",");
        let row = format!(
            "{},{},{:.6e},{},{pairs_s:.1},{dt:.4},{}",
            state.global_step,
            state.epoch,
            last.total,
            joined(last.terms(), |v| format!("{v:.6e}")),
            joined(shares, |v| format!("{v:.4}")),
        );
        state.step_in_epoch += 1;
        state.global_step += 1;
        self.bar.set_position(state.global_step);
        let msg = format!(
            "ep {}/{epochs} R {:.1} KLz {:.2} KLc {:.2} Qobj {:.3} Qrel {:.3} {:.0} pairs/s; shares R/KLz/KLc/Qobj/Qrel {:.0}/{:.0}/{:.0}/{:.0}/{:.0} %",
            state.epoch + 1,
            last.r,
            last.kl_z,
            last.kl_c,
            last.q_obj,
            last.q_rel,
            pairs_s,
            100.0 * shares[0],
            100.0 * shares[1],
            100.0 * shares[2],
            100.0 * shares[3],
            100.0 * shares[4]
        );
        // indicatif draws nothing when stderr is not a terminal (a log file, CI):
        // then a plain line every 25 steps keeps the run observable.
        if opts.progress && !self.stderr_is_terminal && state.global_step.is_multiple_of(25) {
            let done = (state.global_step - self.first_step) as f64;
            let eta = self.started.elapsed().as_secs_f64() / done.max(1.0) * (self.total - state.global_step) as f64;
            tracing::info!(step = state.global_step, total = self.total, eta_s = eta.round(), "{msg}");
        }
        self.bar.set_message(msg);
        row
    }
}

/// What the finished loop hands on to the export.
struct Finished<'a> {
    ds: &'a Dataset,
    train_frames: &'a [usize],
    val_frames: &'a [usize],
    epochs: u32,
    rows: &'a [String],
}

/// What the artifact says of how it was trained.
fn metadata(opts: &TrainOptions, ds: &Dataset, epochs: u32) -> OwnedMetadata {
    OwnedMetadata {
        dataset_id: ds.id.clone(),
        seed: opts.seed,
        ablation: opts.ablation,
        epochs,
        profile: opts.profile.name.into(),
        source_revision: shared::source_revision(),
        loss_weights: Some(opts.weights.into()),
    }
}

/// K fitted on the held-out pairs; only when a label is missing there (tiny smoke
/// runs) are the training pairs added to fit it. The accuracy is always held-out.
/// Also says which pairs K was fitted on.
fn fit_k_held_out(
    valid: &Net,
    f: &Finished<'_>,
    lat: &Latents,
    plain: &Device,
) -> Result<(Vec<shared::artifact::GroupGaussians>, Quality, &'static str), TrainError> {
    match fit_k(lat, lat, &f.ds.groups) {
        Ok((k, q)) => Ok((k, q, "held-out pairs")),
        Err(TrainError::Gaussians(_)) => {
            let mut both = latents(valid, f.ds, f.train_frames, plain);
            both.c.extend_from_slice(&lat.c);
            both.pair_labels.extend_from_slice(&lat.pair_labels);
            both.pair_applies.extend_from_slice(&lat.pair_applies);
            let (k, q) = fit_k(&both, lat, &f.ds.groups)?;
            Ok((k, q, "held-out and training pairs (a label was missing in the held-out ones)"))
        }
        Err(e) => Err(e),
    }
}

/// K from the held-out latents, the violin plots, the artifact and the summary.
fn export_and_report(
    opts: &TrainOptions,
    valid: &Net,
    f: &Finished<'_>,
    state: &State,
    last: &TermValues,
) -> Result<Outcome, TrainError> {
    let (p, ds, epochs) = (&opts.profile, f.ds, f.epochs);
    let plain = opts.device.device().map_err(TrainError::Device)?;
    let lat = latents(valid, ds, f.val_frames, &plain);
    let (k, quality, k_source) = fit_k_held_out(valid, f, &lat, &plain)?;
    violin_plot(&lat, &ds.groups, &k, &with_suffix(&opts.out, ".violins.png"))?;
    let art = export::export_artifact(valid, p.side, &ds.groups, k, quality.clone(), metadata(opts, ds, epochs));
    write_artifact(&art, &opts.out)?;
    let summary = TrainSummary {
        profile: p.name.into(),
        ablation: opts.ablation.name().into(),
        seed: opts.seed,
        loss_weights: weights_of(&opts.weights),
        loss_shares: second_half_shares(f.rows),
        source_revision: shared::source_revision(),
        device: opts.device.name(),
        dataset: ds.id.clone(),
        epochs,
        steps: state.global_step,
        train_seconds: state.train_seconds,
        ms_per_step: 1e3 * state.train_seconds / state.global_step.max(1) as f64,
        last_total: last.total,
        group_accuracy: ds
            .groups
            .iter()
            .zip(&quality.group_accuracy)
            .map(|(g, a)| (g.word().to_string(), *a))
            .collect(),
        object_accuracy: crate::training::data::OBJECT_HEADS
            .iter()
            .zip(&quality.object_accuracy)
            .map(|(h, a)| (h.word().to_string(), *a))
            .collect(),
        object_confusion: crate::training::data::OBJECT_HEADS
            .iter()
            .enumerate()
            .map(|(k, h)| (h.word().to_string(), lat.confusion(k, h.label_count())))
            .collect(),
        heads_read: opts.heads.word().into(),
        object_heads: opts.head_kind.word().into(),
        validation_pairs: quality.pairs as usize,
        k_fitted_on: k_source.into(),
        artifact: opts.out.clone(),
    };
    let sp = with_suffix(&opts.out, ".summary.json");
    std::fs::write(&sp, serde_json::to_string_pretty(&summary).expect("json")).map_err(io(&sp))?;
    Ok(Outcome::Finished(Box::new(summary)))
}

/// At most `m` entries of `v`, evenly spaced.
fn spread(v: &[usize], m: usize) -> Vec<usize> {
    if v.len() <= m {
        return v.to_vec();
    }
    (0..m).map(|i| v[i * v.len() / m]).collect()
}

/// Encodes and writes an artifact.
pub(crate) fn write_artifact(art: &OwnedArtifact, path: &Path) -> Result<(), TrainError> {
    let bytes = art.view().encode_to_vec().map_err(|e| TrainError::Io(format!("{}: {e}", path.display())))?;
    std::fs::write(path, bytes).map_err(io(path))
}

/// K per group, fitted on `fit`, and its accuracies on `lat` (the held-out latents).
pub(crate) fn fit_k(
    fit: &Latents,
    lat: &Latents,
    groups: &[shared::ConceptGroup],
) -> Result<(Vec<shared::artifact::GroupGaussians>, Quality), TrainError> {
    let mut k = Vec::new();
    let mut acc = heapless::Vec::new();
    let mut unknown = heapless::Vec::new();
    for (g, group) in groups.iter().enumerate() {
        let (fc, fl) = fit.group(g);
        let (c, labels) = lat.group(g);
        let kg = k_fit::fit_k(&fc, &fl).map_err(|m| {
            TrainError::Gaussians(format!(
                "group {} has fewer than two held-out pairs labelled \"{}\"",
                group.word(),
                group.labels()[m.label]
            ))
        })?;
        let (a, u) = k_fit::scores(&kg, &c, &labels);
        let _ = acc.push(a);
        let _ = unknown.push(u);
        k.push(kg);
    }
    let object_accuracy = (0..crate::training::data::OBJECT_HEADS.len()).map(|h| lat.object_accuracy(h)).collect();
    let pairs = lat.pair_labels.iter().filter(|l| l[..groups.len()].iter().any(|&x| x >= 0)).count() as u32;
    Ok((k, Quality { group_accuracy: acc, group_unknown: unknown, object_accuracy, pairs }))
}

fn save_checkpoint(
    dir: &Path,
    net: &Net,
    optim: &burn::optim::ModuleOptimizer,
    state: &State,
) -> Result<(), TrainError> {
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    // Written under temporary names and renamed, so a crash mid-write keeps the last
    // good checkpoint.
    let (m, o, s) = (dir.join("model.bpk"), dir.join("optim.bpk"), dir.join("state.json"));
    let (mt, ot, st) = (dir.join("model.bpk.tmp"), dir.join("optim.bpk.tmp"), dir.join("state.json.tmp"));
    net.clone().save_file(&mt).map_err(|e| TrainError::Io(format!("{}: {e:?}", mt.display())))?;
    optim.save(&ot).map_err(|e| TrainError::Io(format!("{}: {e:?}", ot.display())))?;
    std::fs::write(&st, serde_json::to_string_pretty(state).expect("json")).map_err(io(&st))?;
    for (from, to) in [(mt, m), (ot, o), (st, s)] {
        std::fs::rename(&from, &to).map_err(io(&to))?;
    }
    Ok(())
}

const CSV_HEADER: &str = "step,epoch,total,r,kl_z,kl_c,q_obj,q_rel,pairs_per_s,seconds,share_r,share_kl_z,share_kl_c,share_q_obj,share_q_rel";

/// Each weighted term's mean share of the loss over the second half of the steps in
/// `rows` (the CSV rows), by name.
fn second_half_shares(rows: &[String]) -> Vec<(String, f32)> {
    let half = &rows[rows.len() / 2..];
    let mut sum = [0.0f64; 5];
    let mut n = 0usize;
    for r in half {
        let v: Vec<f64> = r.split(',').skip(10).filter_map(|x| x.parse().ok()).collect();
        if v.len() == 5 {
            for (s, x) in sum.iter_mut().zip(&v) {
                *s += x;
            }
            n += 1;
        }
    }
    loss::SHARE_NAMES.iter().zip(sum).map(|(name, s)| (name.to_string(), (s / n.max(1) as f64) as f32)).collect()
}

fn write_csv(path: &Path, rows: &[String]) -> Result<(), TrainError> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(io(path))?);
    writeln!(f, "{CSV_HEADER}").map_err(io(path))?;
    for r in rows {
        writeln!(f, "{r}").map_err(io(path))?;
    }
    f.flush().map_err(io(path))
}

/// The loss curves (each term, log scale, smoothed over 20 steps) from the metrics CSV.
pub(crate) fn loss_plot(csv: &Path, png: &Path) -> Result<(), TrainError> {
    let text = std::fs::read_to_string(csv).map_err(io(csv))?;
    let names = ["total", "R", "KL z", "KL c", "Q obj", "Q rel"];
    let mut cols: Vec<Vec<(f64, f64)>> = vec![Vec::new(); names.len()];
    for line in text.lines().skip(1) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap_or(f64::NAN)).collect();
        if v.len() >= 8 {
            for (k, col) in cols.iter_mut().enumerate() {
                col.push((v[0], v[2 + k]));
            }
        }
    }
    let series: Vec<plot::Series> = names
        .iter()
        .zip(cols)
        .map(|(n, col)| {
            let smooth = col
                .iter()
                .enumerate()
                .map(|(i, &(x, _))| {
                    let w = &col[i.saturating_sub(19)..=i];
                    (x, w.iter().map(|p| p.1).sum::<f64>() / w.len() as f64)
                })
                .collect();
            plot::Series { name: (*n).into(), points: smooth }
        })
        .collect();
    plot::line_chart(png, "training loss terms (unweighted, 20-step mean)", "step", "log10", &series, true)
        .map_err(TrainError::Plot)
}

/// Violin plots of c per group and label (paper appendix C).
pub(crate) fn violin_plot(
    lat: &Latents,
    groups: &[shared::ConceptGroup],
    k: &[shared::artifact::GroupGaussians],
    png: &Path,
) -> Result<(), TrainError> {
    let panels: Vec<plot::Panel> = groups
        .iter()
        .enumerate()
        .map(|(g, group)| {
            let (c, labels) = lat.group(g);
            let pick = |l: i8| c.iter().zip(&labels).filter(|(_, x)| **x == l).map(|(v, _)| *v).collect::<Vec<f32>>();
            let [a, b] = group.labels();
            let acc = k_fit::accuracy(&k[g], &c, &labels);
            (
                format!("{} acc {:.2}", group.word(), acc),
                vec![(a.name().into(), pick(0)), (b.name().into(), pick(1)), ("unk".into(), pick(-1))],
            )
        })
        .collect();
    plot::violins(png, "c per concept group on held-out pairs", &panels).map_err(TrainError::Plot)
}
