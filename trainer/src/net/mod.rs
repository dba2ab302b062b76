//! The network and what it is trained with: the Siamese beta-VAE with its operators and
//! heads, the loss, the profiles, the device the tensors live on.

pub(crate) mod device;
#[cfg(test)]
pub(crate) mod gradient_check;
pub(crate) mod loss;
pub(crate) mod model;
pub(crate) mod profile;
