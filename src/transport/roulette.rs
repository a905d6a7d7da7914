//! Russian roulette: the two survival rules the methods use.

use crate::Rgb;

/// Survival probability from the path throughput (times η² over refractions,
/// so a path inside glass is not killed for its radiance scaling), at most
/// 0.95: camera paths and subpaths (pbrt's rule).
#[inline]
pub fn survival_by_throughput(beta: Rgb, eta_scale: f32) -> f32 {
    (beta.max_element() * eta_scale).min(0.95)
}

/// Survival probability from one bounce's sampled scattering albedo, at most 1:
/// photons, which then keep (about) their power.
#[inline]
pub fn survival_by_albedo(weight: Rgb) -> f32 {
    weight.max_element().min(1.0)
}
