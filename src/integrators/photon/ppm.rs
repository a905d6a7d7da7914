//! `ppm`: progressive photon mapping (Hachisuka, Ogaki & Jensen 2008):
//! one eye pass of fixed hit points, then photon passes refining each hit
//! point's radius and flux. See [`super::progressive`].

use super::progressive::Progressive;
use crate::film::Film;
use crate::integrators::{Context, Integrator, Stats};
use crate::{Result, method_params};

method_params! {
    /// Progressive photon mapping.
    pub struct PpmParams {
        /// Photon paths emitted per pass.
        photons_per_pass: i64 = 100000, [Some(1.0), Some(1.0e9)];
        /// Fraction of new photons kept per pass (radius reduction; Hachisuka's α).
        alpha: f64 = 0.6666666666666666, [Some(0.0), Some(1.0)];
        /// Initial radius as a fraction of the scene's bounding-sphere radius (scene-relative); 0 = radius_pixels pixel footprints at each hit point.
        initial_radius: f64 = 0.0, [Some(0.0), Some(10.0)];
        /// Initial radius in pixel footprints (when initial_radius = 0).
        radius_pixels: f64 = 2.0, [Some(0.001), Some(10000.0)];
        /// Fixed hit points per pixel (traced once, jittered in the pixel).
        eye_samples: i64 = 4, [Some(1.0), Some(1024.0)];
        /// Maximum scattering events of a photon path (-1 = unbounded).
        max_depth: i64 = -1, [Some(-1.0), Some(100000.0)];
    }
}

pub struct Ppm {
    p: PpmParams,
    prog: Progressive,
}

impl Ppm {
    pub fn new(p: PpmParams) -> Result<Self> {
        let prog = Progressive {
            photons_per_pass: p.photons_per_pass as u64,
            alpha: p.alpha,
            initial_radius: p.initial_radius,
            radius_pixels: p.radius_pixels,
            max_depth: p.max_depth,
            fixed: Some(p.eye_samples as u32),
            metropolis_chains: None,
        };
        prog.check("ppm")?;
        Ok(Ppm { p, prog })
    }
}

impl Integrator for Ppm {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        self.prog.run("ppm", ctx, film)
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
