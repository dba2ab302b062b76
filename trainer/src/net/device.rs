//! The one place that chooses where the trainer's tensors live: `--device cpu` (burn's
//! flex, the default, always built), `cuda[:N]` (the `cuda` feature) or `wgpu` (the
//! `wgpu` feature; on a machine without a GPU, Mesa's software adapter, slowly).

use burn::prelude::Device;

/// A device named on the command line.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DeviceChoice {
    /// burn flex on the CPU.
    #[default]
    Cpu,
    /// CUDA device N.
    Cuda(usize),
    /// The default wgpu adapter.
    Wgpu,
}

impl DeviceChoice {
    /// Parses `cpu`, `cuda`, `cuda:N` or `wgpu`.
    pub fn parse(text: &str) -> Result<DeviceChoice, DeviceError> {
        match text {
            "cpu" => Ok(DeviceChoice::Cpu),
            "cuda" => Ok(DeviceChoice::Cuda(0)),
            "wgpu" => Ok(DeviceChoice::Wgpu),
            _ => match text.strip_prefix("cuda:").map(str::parse::<usize>) {
                Some(Ok(n)) => Ok(DeviceChoice::Cuda(n)),
                _ => Err(DeviceError::Unknown(text.into())),
            },
        }
    }

    /// The name it parses from.
    pub fn name(self) -> String {
        match self {
            DeviceChoice::Cpu => "cpu".into(),
            DeviceChoice::Cuda(n) => format!("cuda:{n}"),
            DeviceChoice::Wgpu => "wgpu".into(),
        }
    }

    /// The burn device (without autodiff), or why this build has none of that kind.
    pub fn device(self) -> Result<Device, DeviceError> {
        match self {
            DeviceChoice::Cpu => Ok(Device::flex()),
            #[cfg(feature = "cuda")]
            DeviceChoice::Cuda(n) => Ok(Device::cuda(n)),
            #[cfg(feature = "wgpu")]
            DeviceChoice::Wgpu => Ok(Device::wgpu(burn::tensor::DeviceKind::DefaultDevice)),
            #[allow(unreachable_patterns)]
            other => Err(DeviceError::NotBuilt {
                device: other.name(),
                feature: if matches!(other, DeviceChoice::Wgpu) { "wgpu" } else { "cuda" },
            }),
        }
    }

    /// The device with autodiff, for training.
    pub fn training_device(self) -> Result<Device, DeviceError> {
        self.device().map(Device::autodiff)
    }
}

impl std::str::FromStr for DeviceChoice {
    type Err = DeviceError;
    fn from_str(s: &str) -> Result<Self, DeviceError> {
        DeviceChoice::parse(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back() {
        for d in [DeviceChoice::Cpu, DeviceChoice::Cuda(0), DeviceChoice::Cuda(3), DeviceChoice::Wgpu] {
            assert_eq!(DeviceChoice::parse(&d.name()), Ok(d));
        }
        assert_eq!(DeviceChoice::parse("cuda"), Ok(DeviceChoice::Cuda(0)));
        for bad in ["gpu", "cuda:", "cuda:x", "CPU", ""] {
            let e = DeviceChoice::parse(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("\"{bad}\"")), "{e}");
        }
    }

    #[test]
    fn a_device_not_built_in_is_refused_by_name() {
        assert!(DeviceChoice::Cpu.device().is_ok());
        #[cfg(not(feature = "cuda"))]
        assert!(DeviceChoice::Cuda(1).device().unwrap_err().to_string().contains("--features cuda"));
        #[cfg(not(feature = "wgpu"))]
        assert!(DeviceChoice::Wgpu.device().unwrap_err().to_string().contains("--features wgpu"));
    }
}

/// Why a device cannot be had.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DeviceError {
    /// Not a device name (cpu, cuda, cuda:N or wgpu).
    Unknown(String),
    /// A device this build was compiled without.
    NotBuilt {
        /// The device.
        device: String,
        /// The cargo feature that adds it.
        feature: &'static str,
    },
}

impl std::fmt::Display for DeviceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DeviceError::Unknown(t) => write!(f, "unknown device \"{t}\" (cpu, cuda, cuda:N or wgpu)"),
            DeviceError::NotBuilt { device, feature } => {
                write!(f, "device {device} needs the trainer built with `--features {feature}`")
            }
        }
    }
}

impl std::error::Error for DeviceError {}
