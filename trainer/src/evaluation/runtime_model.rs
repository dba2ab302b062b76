//! The runtime's model behind one object-safe trait, so offline tools (`train-pose`,
//! `eval`, the parity test) run exactly the robot's code on an artifact of any of the
//! supported shapes without naming its const generics.

use runtime_core::Isa;
use runtime_core::{LoadError, Model};
use shared::artifact::Artifact;
use shared::dataset::Record;
use shared::spec::{POSE_OUT, Z_DIM};
use shared::{ConceptGroup, Relation};

/// What the offline tools ask of a runtime model.
pub trait RuntimeModel {
    /// Image side.
    fn side(&self) -> usize;
    /// The groups of `c`.
    fn groups(&self) -> Vec<ConceptGroup>;
    /// Mean of `z` for one object's HWC input.
    fn encode(&mut self, input: &[f32]) -> [f32; Z_DIM];
    /// Mean of `c` for a pair.
    fn relate(&self, target: &[f32; Z_DIM], referent: &[f32; Z_DIM]) -> Vec<f32>;
    /// Group `g`'s label probabilities.
    fn group_probs(&self, g: usize, c: f32) -> [f32; 2];
    /// Object head `k`'s label probabilities into `out` (one per label of its attribute).
    fn object_probs(&self, k: usize, z: &[f32; Z_DIM], out: &mut [f32]);
    /// K's symbol of `c[g]`.
    fn symbol(&self, g: usize, c: f32) -> Option<Relation>;
    /// K's mean for a label.
    fn label_mean(&self, g: usize, label: Relation) -> f32;
    /// The movement test.
    fn moving(&self, c0: &[f32], c1: &[f32]) -> bool;
    /// The pose regressor.
    fn pose(&self, z_tar: &[f32; Z_DIM], z_ref: &[f32; Z_DIM], c: &[f32]) -> Result<[f32; POSE_OUT], LoadError>;
}

impl<const S: usize, const G: usize> RuntimeModel for Model<S, G> {
    fn side(&self) -> usize {
        S
    }
    fn groups(&self) -> Vec<ConceptGroup> {
        Model::groups(self).to_vec()
    }
    fn encode(&mut self, input: &[f32]) -> [f32; Z_DIM] {
        Model::encode(self, input)
    }
    fn relate(&self, target: &[f32; Z_DIM], referent: &[f32; Z_DIM]) -> Vec<f32> {
        Model::relate(self, target, referent).to_vec()
    }
    fn group_probs(&self, g: usize, c: f32) -> [f32; 2] {
        Model::group_probs(self, g, c)
    }
    fn object_probs(&self, k: usize, z: &[f32; Z_DIM], out: &mut [f32]) {
        Model::object_probs(self, k, z, out);
    }
    fn symbol(&self, g: usize, c: f32) -> Option<Relation> {
        Model::symbol(self, g, c)
    }
    fn label_mean(&self, g: usize, label: Relation) -> f32 {
        Model::label_mean(self, g, label)
    }
    fn moving(&self, c0: &[f32], c1: &[f32]) -> bool {
        Model::moving(self, &std::array::from_fn(|g| c0[g]), &std::array::from_fn(|g| c1[g]))
    }
    fn pose(&self, z_tar: &[f32; Z_DIM], z_ref: &[f32; Z_DIM], c: &[f32]) -> Result<[f32; POSE_OUT], LoadError> {
        Model::pose(self, z_tar, z_ref, &std::array::from_fn(|g| c[g]))
    }
}

/// Binds `$m` to `Model::<SIDE, G>::load($art, $isa)` (a `Result`) for the artifact's
/// shapes and evaluates `$body`; `$other` for a shape the runtime is not built for
/// (the shapes are runtime_core's, listed once in `with_model_shape!`).
macro_rules! with_model {
    ($art:expr, $isa:expr, |$m:ident| $body:expr, $other:expr) => {
        runtime_core::with_model_shape!(
            $art.shape.side,
            $art.shape.groups,
            |SIDE, G| {
                let $m = runtime_core::Model::<SIDE, G>::load($art, $isa);
                $body
            },
            $other
        )
    };
}
pub(crate) use with_model;

/// Loads `artifact` into the runtime model of its shapes, with the best instruction set
/// of this machine or `isa`.
pub fn load_runtime_model(artifact: &Artifact<'_>, isa: Option<Isa>) -> Result<Box<dyn RuntimeModel>, LoadError> {
    let isa = isa.unwrap_or_else(Isa::detect);
    with_model!(
        artifact,
        isa,
        |m| Ok(Box::new(m?) as Box<dyn RuntimeModel>),
        // Other shapes are refused by `check_spec`, with a message naming them.
        Model::<64, 6>::load(artifact, isa).map(|m| Box::new(m) as Box<dyn RuntimeModel>)
    )
}

/// One object's input in the runtime's layout (HWC) from a frames record.
pub(crate) fn fill_input_hwc(record: &Record<'_>, id: u8, out: &mut [f32]) -> usize {
    crate::training::data::fill_input_in(record, id, runtime_core::Planes::Hwc, out)
}
