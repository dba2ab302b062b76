//! The robot model the simulator runs: its shapes (64 x 64 images, 3 groups) and
//! loading it from an artifact file, refused with the file named.

use std::path::{Path, PathBuf};

use runtime_core::Model;
use shared::artifact::ArtifactError;

/// Image side of the robot model.
pub const MODEL_SIDE: usize = 64;
/// The robot model's groups.
pub const MODEL_GROUPS: usize = 3;

/// The robot model the repository ships, from the repository's root.
pub const SHIPPED_ROBOT_MODEL: &str = "results/models/robot-full.xnr";

/// Where the shipped model is: [`SHIPPED_ROBOT_MODEL`] under the working directory or
/// the nearest folder above it that has one, else under the folders above the running
/// binary (`target/release/hil-sim` of a clone); else the bare relative path, which
/// the loader then refuses by name. Nothing of the build machine is compiled in.
pub fn shipped_robot_model() -> PathBuf {
    let from = |dir: Option<PathBuf>| {
        dir.and_then(|d| d.ancestors().map(|a| a.join(SHIPPED_ROBOT_MODEL)).find(|p| p.is_file()))
    };
    let exe_dir = std::env::current_exe().ok().and_then(|e| e.parent().map(Path::to_path_buf));
    from(std::env::current_dir().ok()).or_else(|| from(exe_dir)).unwrap_or_else(|| PathBuf::from(SHIPPED_ROBOT_MODEL))
}

/// A model file refused: the file, and what is wrong with it.
#[derive(Debug)]
pub struct ModelError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub fault: ModelFault,
}

/// What is wrong with a model file.
#[derive(Debug)]
pub enum ModelFault {
    /// It could not be read.
    Io(std::io::Error),
    /// It is not a valid artifact.
    Artifact(ArtifactError),
    /// Its shapes are not the robot model's.
    Load(runtime_core::LoadError),
    /// It has no pose regressor (run `trainer train-pose`).
    NoPose,
}

impl std::fmt::Display for ModelFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelFault::Io(e) => write!(f, "{e}"),
            ModelFault::Artifact(e) => write!(f, "{e}"),
            ModelFault::Load(e) => write!(f, "{e}"),
            ModelFault::NoPose => f.write_str("no pose regressor (run `trainer train-pose`)"),
        }
    }
}

impl std::error::Error for ModelFault {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ModelFault::Io(e) => Some(e),
            ModelFault::Artifact(e) => Some(e),
            ModelFault::Load(e) => Some(e),
            ModelFault::NoPose => None,
        }
    }
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.fault)
    }
}

impl std::error::Error for ModelError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.fault)
    }
}

/// Loads a robot artifact into the runtime model (64 x 64, 3 groups).
pub fn load_model(path: &Path) -> Result<Model<MODEL_SIDE, MODEL_GROUPS>, ModelError> {
    let fault = |fault| ModelError { path: path.to_path_buf(), fault };
    let bytes = std::fs::read(path).map_err(|e| fault(ModelFault::Io(e)))?;
    let art = shared::artifact::Artifact::decode(&bytes).map_err(|e| fault(ModelFault::Artifact(e)))?;
    let m = Model::<MODEL_SIDE, MODEL_GROUPS>::load(&art, runtime_core::Isa::detect())
        .map_err(|e| fault(ModelFault::Load(e)))?;
    if !m.has_pose() {
        return Err(fault(ModelFault::NoPose));
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_model_is_found_from_a_folder_below_the_clone_and_loads() {
        // Tests run in the crate's folder, one below the repository's root.
        let p = shipped_robot_model();
        assert!(p.is_absolute() && p.ends_with(SHIPPED_ROBOT_MODEL), "{}", p.display());
        load_model(&p).expect("the shipped model loads");
    }
}
