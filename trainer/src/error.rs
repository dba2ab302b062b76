//! Why evaluation, refitting or a report stopped, with its cause (`source()`): the file,
//! demo or group named, and the error underneath. Training's own errors are
//! [`TrainError`], data's [`DataError`].

use std::path::PathBuf;

use runtime_core::CapacityError;
use runtime_core::LoadError;
use shared::artifact::ArtifactError;
use shared::dataset::DemoSetError;

use crate::training::data::DataError;
use crate::training::train::TrainError;

/// Why evaluation, a refit or a report stopped.
#[derive(Debug)]
pub enum EvalError {
    /// Reading or writing a file failed.
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A JSON file is not what it should be, or could not be written.
    Json {
        /// The file (empty when writing to memory).
        path: PathBuf,
        /// The parser's error.
        source: serde_json::Error,
    },
    /// An artifact was refused (this build reads formats 2 to the current one).
    Artifact {
        /// The file.
        path: PathBuf,
        /// Why.
        source: ArtifactError,
    },
    /// The artifact's shapes have no runtime build, or the model refused them.
    Model(LoadError),
    /// No runtime build for these shapes.
    NoRuntimeBuild {
        /// Image side.
        side: usize,
        /// Concept groups.
        groups: usize,
    },
    /// The robot model has no pose regressor (run `trainer train-pose`).
    NoPose(PathBuf),
    /// A demo set was refused.
    DemoSet(DemoSetError),
    /// A dataset was refused.
    Data(DataError),
    /// A demo set records no truth labels (written before they were recorded).
    NoTruthLabels {
        /// The set's frames file.
        path: PathBuf,
        /// The first demo without them.
        demo: String,
    },
    /// A plan outgrew a capacity.
    Capacity {
        /// The demo or behaviour.
        what: String,
        /// Which capacity.
        source: CapacityError,
    },
    /// K could not be fitted: a group lacks two held-out pairs of a label.
    KFit {
        /// The group.
        group: &'static str,
        /// The label.
        label: &'static str,
    },
    /// A results directory lacks what a report needs.
    Missing(PathBuf, &'static str),
    /// A plot could not be written.
    Canvas(canvas::CanvasError),
    /// The artifact could not be written.
    Train(TrainError),
}

impl std::fmt::Display for EvalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EvalError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            EvalError::Json { path, source } => write!(f, "{}: {source}", path.display()),
            EvalError::Artifact { path, source } => write!(f, "{}: {source}", path.display()),
            EvalError::Model(e) => write!(f, "{e}"),
            EvalError::NoRuntimeBuild { side, groups } => {
                write!(f, "no runtime build for {side} x {side} images with {groups} groups")
            }
            EvalError::NoPose(p) => write!(f, "{}: no pose regressor (run `trainer train-pose`)", p.display()),
            EvalError::DemoSet(e) => write!(f, "{e}"),
            EvalError::Data(e) => write!(f, "{e}"),
            EvalError::NoTruthLabels { path, demo } => write!(
                f,
                "{}: demo {demo} records no truth labels (a set written before they were recorded): \
                 regenerate it with `hil-sim demos`",
                path.display()
            ),
            EvalError::Capacity { what, source } => write!(f, "{what}: {source}"),
            EvalError::KFit { group, label } => {
                write!(f, "group {group}: fewer than two held-out pairs labelled \"{label}\"")
            }
            EvalError::Missing(dir, what) => write!(f, "{}: no {what}", dir.display()),
            EvalError::Canvas(e) => write!(f, "{e}"),
            EvalError::Train(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for EvalError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            EvalError::Io { source, .. } => Some(source),
            EvalError::Json { source, .. } => Some(source),
            EvalError::Artifact { source, .. } => Some(source),
            EvalError::Model(e) => Some(e),
            EvalError::DemoSet(e) => Some(e),
            EvalError::Data(e) => Some(e),
            EvalError::Capacity { source, .. } => Some(source),
            EvalError::Canvas(e) => Some(e),
            EvalError::Train(e) => Some(e),
            _ => None,
        }
    }
}

impl EvalError {
    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> EvalError + '_ {
        move |source| EvalError::Io { path: path.to_path_buf(), source }
    }
}

macro_rules! from {
    ($($t:ty => $v:ident),+ $(,)?) => {
        $(impl From<$t> for EvalError {
            fn from(e: $t) -> EvalError {
                EvalError::$v(e)
            }
        })+
    };
}

from!(LoadError => Model, DemoSetError => DemoSet, DataError => Data, canvas::CanvasError => Canvas,
      TrainError => Train);

impl From<CapacityError> for EvalError {
    fn from(source: CapacityError) -> EvalError {
        EvalError::Capacity { what: "an essence".into(), source }
    }
}
