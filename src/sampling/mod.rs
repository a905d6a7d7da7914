//! Deterministic samples and the warps that shape them.
//!
//! Every sample value is a pure function of (pixel, sample index, dimension,
//! seed): see [`sampler::PixelSampler`]; methods draw through the
//! [`Sampler`] interface, at the dimensions [`dims`] allocates. Nothing depends on threads or timing.

pub mod dims;
pub mod distribution;
pub mod hash;
pub mod pss;
pub mod sampler;
pub mod sobol;
pub mod warp;

pub use distribution::{Distribution1D, Distribution2D};
pub use sampler::{PixelSampler, Sampler};
