//! The hand-written fixed-shape kernels: 3x3 stride-2 convolution + ReLU over HWC
//! activations, and fully connected layers. Each has a portable version (always
//! compiled, always tested) and AVX2+FMA / AVX-512 versions chosen once at run time;
//! the SIMD versions are the same loops compiled with those target features, so LLVM
//! vectorises them with fused multiply-adds. The convolution also has a bf16 version
//! (AVX-512 BF16), which is never chosen unless asked for.

mod conv;
mod conv_bf16;
mod dense;

pub use conv::{conv_out_side, conv3x3_s2_relu};
pub use conv_bf16::{
    bf16_available, bf16_bits, bf16_value, conv3x3_s2_relu_bf16, pack_activations, pack_weights, pairs,
};
pub use dense::{DENSE_BATCH, dense, dense_batch};

/// Which instruction set the kernels use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// Plain Rust, no target features: the reference and the fallback.
    Portable,
    /// AVX2 with FMA.
    Avx2,
    /// AVX-512F with FMA.
    Avx512,
    /// AVX-512 with the convolutions in bf16 (AVX-512 BF16; f32 sums, the dense layers
    /// in f32). Reduced precision, so [`Isa::detect`] never picks it: it is asked for
    /// by name. Without the instruction the model runs the portable bf16 convolution,
    /// which gives the same sums slowly.
    Avx512Bf16,
}

impl Isa {
    /// The best set this processor supports.
    pub fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("fma") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                return Isa::Avx2;
            }
        }
        Isa::Portable
    }

    /// Whether this processor can run the set.
    pub fn available(self) -> bool {
        match self {
            Isa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => std::arch::is_x86_feature_detected!("avx512f") && std::arch::is_x86_feature_detected!("fma"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512Bf16 => Isa::Avx512.available() && bf16_available(),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

impl Isa {
    /// Every set, in the order of preference of [`Isa::detect`] reversed.
    pub const ALL: [Isa; 4] = [Isa::Portable, Isa::Avx2, Isa::Avx512, Isa::Avx512Bf16];

    /// The set's name in configurations, recordings and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
            Isa::Avx512Bf16 => "avx512-bf16",
        }
    }

    /// The set `name` names.
    pub fn named(name: &str) -> Option<Isa> {
        Isa::ALL.into_iter().find(|i| i.name() == name)
    }

    /// Every set's name, for messages that list the choices ("portable, avx2, ...").
    pub fn names() -> String {
        Isa::ALL.map(Isa::name).join(", ")
    }

    /// The f32 set the dense layers (and, but for bf16, the convolutions) run on.
    pub(crate) fn f32_part(self) -> Isa {
        match self {
            Isa::Avx512Bf16 => Isa::Avx512,
            other => other,
        }
    }
}

/// `a * b + c`, fused where the caller was compiled with FMA (`FMA = true`), plain
/// otherwise (without the feature `mul_add` is a slow library call).
#[inline(always)]
pub(crate) fn madd<const FMA: bool>(a: f32, b: f32, c: f32) -> f32 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}
