//! The sample of a direction toward a light from a shading point, with the
//! constructors the light types share.

use crate::Rgb;
use glam::Vec3;

/// A sampled direction toward a light, seen from a shading point.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Incident radiance along `wi` (for a point light: I / d²).
    pub li: Rgb,
    /// Unit direction from the shading point toward the light.
    pub wi: Vec3,
    /// Point on the light (for shadow rays), unless `infinite`.
    pub target: Vec3,
    /// Light surface normal at `target` (zero for point lights / environment).
    pub n: Vec3,
    /// Solid-angle pdf (1 for delta lights).
    pub pdf: f32,
    pub delta: bool,
    pub infinite: bool,
}

impl LightSample {
    /// From a delta light at `pos` (point, spot).
    pub(super) fn from_point(li: Rgb, wi: Vec3, pos: Vec3) -> LightSample {
        LightSample {
            li,
            wi,
            target: pos,
            n: Vec3::ZERO,
            pdf: 1.0,
            delta: true,
            infinite: false,
        }
    }

    /// From the point `target` (normal `n`) of a light surface.
    pub(super) fn from_surface(li: Rgb, wi: Vec3, target: Vec3, n: Vec3, pdf: f32) -> LightSample {
        LightSample {
            li,
            wi,
            target,
            n,
            pdf,
            delta: false,
            infinite: false,
        }
    }

    /// From a light at infinity (environment, sun).
    pub(super) fn from_infinity(li: Rgb, wi: Vec3, pdf: f32, delta: bool) -> LightSample {
        LightSample {
            li,
            wi,
            target: Vec3::ZERO,
            n: Vec3::ZERO,
            pdf,
            delta,
            infinite: true,
        }
    }
}
