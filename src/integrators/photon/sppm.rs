//! `sppm`: stochastic progressive photon mapping (Hachisuka & Jensen 2009):
//! new hit points every pass (anti-aliasing, glossy surfaces, depth of
//! field) with statistics per pixel. See [`super::progressive`]; `photon_sampler =
//! metropolis` proposes the photon paths by Markov chains ([`super::metropolis`]).

use super::progressive::Progressive;
use crate::film::Film;
use crate::integrators::{Context, Integrator, Stats};
use crate::{Result, method_params};

/// How photon paths are proposed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhotonSampler {
    Uniform,
    Metropolis,
}

method_params! {
    /// Stochastic progressive photon mapping.
    pub struct SppmParams {
        /// Photon paths emitted per pass.
        photons_per_pass: i64 = 100000, [Some(1.0), Some(1.0e9)];
        /// Fraction of new photons kept per pass (radius reduction; Hachisuka's α).
        alpha: f64 = 0.6666666666666666, [Some(0.0), Some(1.0)];
        /// Initial radius as a fraction of the scene's bounding-sphere radius (scene-relative); 0 = radius_pixels pixel footprints at each hit point.
        initial_radius: f64 = 0.0, [Some(0.0), Some(10.0)];
        /// Initial radius in pixel footprints (when initial_radius = 0).
        radius_pixels: f64 = 2.0, [Some(0.001), Some(10000.0)];
        /// Maximum scattering events of a photon path (-1 = unbounded).
        max_depth: i64 = -1, [Some(-1.0), Some(100000.0)];
        /// How photon paths are proposed.
        photon_sampler: PhotonSampler = PhotonSampler::Uniform, {
            /// Independent photon paths from the lights (chosen by power).
            "uniform" => PhotonSampler::Uniform,
            /// Metropolis photon tracing (Hachisuka & Jensen 2011): Markov chains in primary sample space prefer photon paths that reach the pass's visible points; replica exchange with uniform paths, normalised by their visible fraction, mutation size adapted toward acceptance 0.234.
            "metropolis" => PhotonSampler::Metropolis,
        };
        /// Metropolis photon tracing: Markov chains (the photons of a pass are split over them by index; the image does not depend on the thread count).
        chains: i64 = 64, [Some(1.0), Some(65536.0)];
    }
}

pub struct Sppm {
    p: SppmParams,
    prog: Progressive,
}

impl Sppm {
    pub fn new(p: SppmParams) -> Result<Self> {
        let prog = Progressive {
            photons_per_pass: p.photons_per_pass as u64,
            alpha: p.alpha,
            initial_radius: p.initial_radius,
            radius_pixels: p.radius_pixels,
            max_depth: p.max_depth,
            fixed: None,
            metropolis_chains: match p.photon_sampler {
                PhotonSampler::Uniform => None,
                PhotonSampler::Metropolis => Some(p.chains as u32),
            },
        };
        prog.check("sppm")?;
        Ok(Sppm { p, prog })
    }
}

impl Integrator for Sppm {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        self.prog.run("sppm", ctx, film)
    }
    fn shared_by_halves(&self) -> Option<&'static str> {
        Some(
            "only the camera-path part (emission and direct light at the visible point) is split into halves; \
             the accumulated photon estimate is shared by both and not in the estimate",
        )
    }
    fn writes_passes(&self) -> bool {
        true
    }
    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }
}
