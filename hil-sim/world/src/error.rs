//! Why making or reading the world's data stopped: the file or demo named, and the
//! error underneath (`source()`). Making a demo set has its own [`DemosError`].

use std::path::{Path, PathBuf};

use shared::dataset::{DemoSetError, FramesError};

use canvas::CanvasError;

/// Why a dataset, a labeller file or a look at the data stopped.
#[derive(Debug)]
pub enum WorldError {
    /// Reading or writing a file failed.
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A labeller thresholds file is not valid TOML for them.
    Labels {
        /// The file (`None` for text given directly).
        path: Option<PathBuf>,
        /// The parser's error.
        source: toml::de::Error,
    },
    /// A JSON summary could not be written.
    Json(serde_json::Error),
    /// A frames file.
    Frames(FramesError),
    /// A demo set could not be read.
    DemoSet(DemoSetError),
    /// A PNG could not be written.
    Canvas(CanvasError),
    /// A demo asked for is not in the set (the name and the set).
    NoSuchDemo(String),
}

impl WorldError {
    /// An I/O error on `path`.
    pub fn io(path: &Path) -> impl FnOnce(std::io::Error) -> WorldError + '_ {
        move |source| WorldError::Io { path: path.to_path_buf(), source }
    }
}

impl std::fmt::Display for WorldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WorldError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            WorldError::Labels { path: Some(p), source } => write!(f, "{}: {source}", p.display()),
            WorldError::Labels { path: None, source } => write!(f, "labeller thresholds: {source}"),
            WorldError::Json(e) => write!(f, "{e}"),
            WorldError::Frames(e) => write!(f, "{e}"),
            WorldError::DemoSet(e) => write!(f, "{e}"),
            WorldError::Canvas(e) => write!(f, "{e}"),
            WorldError::NoSuchDemo(d) => write!(f, "no demo {d}"),
        }
    }
}

impl std::error::Error for WorldError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            WorldError::Io { source, .. } => Some(source),
            WorldError::Labels { source, .. } => Some(source),
            WorldError::Json(e) => Some(e),
            WorldError::Frames(e) => Some(e),
            WorldError::DemoSet(e) => Some(e),
            WorldError::Canvas(e) => Some(e),
            WorldError::NoSuchDemo(_) => None,
        }
    }
}

impl From<serde_json::Error> for WorldError {
    fn from(e: serde_json::Error) -> WorldError {
        WorldError::Json(e)
    }
}

impl From<FramesError> for WorldError {
    fn from(e: FramesError) -> WorldError {
        WorldError::Frames(e)
    }
}

impl From<DemoSetError> for WorldError {
    fn from(e: DemoSetError) -> WorldError {
        WorldError::DemoSet(e)
    }
}

impl From<CanvasError> for WorldError {
    fn from(e: CanvasError) -> WorldError {
        WorldError::Canvas(e)
    }
}
