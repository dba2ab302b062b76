//! Why the simulator's tools stopped: one error type whose variants keep their cause
//! (`source()`), so a message names the file, the demo or the trial and what went
//! wrong underneath.

use std::path::{Path, PathBuf};

use shared::dataset::{DemoSetError, FramesError};
use world::{DemosError, WorldError};

use crate::hil::HilError;
use crate::robot_model::ModelError;
use canvas::CanvasError;
use runtime::config::ConfigError;

/// Why a simulator tool stopped.
#[derive(Debug)]
pub enum SimError {
    /// Reading or writing a file failed.
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A JSON summary could not be written.
    Json(serde_json::Error),
    /// A frames file.
    Frames(FramesError),
    /// A demo set could not be read.
    DemoSet(DemoSetError),
    /// A demo set could not be made.
    Demos(DemosError),
    /// A PNG could not be written.
    Canvas(CanvasError),
    /// A model file.
    Model(ModelError),
    /// The world's data (a dataset, a labeller file, a look at a set).
    World(WorldError),
    /// The simulated world over IPC.
    Hil(HilError),
    /// The runtime's configuration gives no arm (its robot description).
    Config(ConfigError),
    /// The runtime on a thread of this process did not start, or broke the protocol.
    Runtime(String),
    /// The runtime run on a thread of this process stopped with an error.
    Run(runtime::driver::RunError),
    /// A trial cannot start: its holding pose is out of reach, or its scene lacks an
    /// object.
    Trial(String),
    /// A thread of the simulator panicked.
    Panicked(&'static str),
}

impl SimError {
    /// An I/O error on `path`.
    pub fn io(path: &Path) -> impl FnOnce(std::io::Error) -> SimError + '_ {
        move |source| SimError::Io { path: path.to_path_buf(), source }
    }
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            SimError::Json(e) => write!(f, "{e}"),
            SimError::Frames(e) => write!(f, "{e}"),
            SimError::DemoSet(e) => write!(f, "{e}"),
            SimError::Demos(e) => write!(f, "{e}"),
            SimError::Canvas(e) => write!(f, "{e}"),
            SimError::Model(e) => write!(f, "{e}"),
            SimError::World(e) => write!(f, "{e}"),
            SimError::Hil(e) => write!(f, "{e}"),
            SimError::Run(e) => write!(f, "the runtime: {e}"),
            SimError::Config(e) => write!(f, "{e}"),
            SimError::Runtime(m) | SimError::Trial(m) => f.write_str(m),
            SimError::Panicked(what) => write!(f, "the {what} thread panicked"),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SimError::Io { source, .. } => Some(source),
            SimError::Json(e) => Some(e),
            SimError::Frames(e) => Some(e),
            SimError::DemoSet(e) => Some(e),
            SimError::Demos(e) => Some(e),
            SimError::Canvas(e) => Some(e),
            SimError::Model(e) => Some(e),
            SimError::World(e) => Some(e),
            SimError::Hil(e) => Some(e),
            SimError::Run(e) => Some(e),
            SimError::Config(e) => Some(e),
            _ => None,
        }
    }
}

macro_rules! from {
    ($($t:ty => $v:ident),+ $(,)?) => {
        $(impl From<$t> for SimError {
            fn from(e: $t) -> SimError {
                SimError::$v(e)
            }
        })+
    };
}

from!(serde_json::Error => Json, FramesError => Frames, DemoSetError => DemoSet, DemosError => Demos,
      CanvasError => Canvas, HilError => Hil, runtime::driver::RunError => Run, ModelError => Model,
      WorldError => World);

impl From<runtime::IpcError> for SimError {
    fn from(e: runtime::IpcError) -> SimError {
        SimError::Hil(HilError::Ipc(e))
    }
}
