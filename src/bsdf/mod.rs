//! BSDFs: a closed set, each with eval / sample / pdf in the local shading frame
//! (+Z = shading normal). `eval` returns f (without the cosine).
//!
//! - [`Bsdf::Lambert`]: ideal diffuse, two-sided.
//! - [`Bsdf::Conductor`]: GGX metal with energy compensation, or a mirror.
//! - [`Bsdf::Dielectric`]: smooth / rough glass, or a thin-walled sheet.
//! - [`Bsdf::Principled`]: the Cycles-style layered lobe set.
//! - [`Bsdf::Mix`]: a weighted sum of the others (Mix / Add Shader).
//!
//! Transmission: `wi` may be on the other side of the surface; the relative
//! IOR crossed is `BsdfSample::eta`. [`Transport`] selects radiance (camera
//! paths; the default of `eval` / `sample`) or importance (light paths) —
//! `eval_mode(wo, wi, Importance) == eval_mode(wi, wo, Radiance)`; `pdf` does
//! not depend on the mode.

pub mod conductor;
pub mod dielectric;
pub mod frame;
pub mod fresnel;
pub mod microfacet;
pub mod mix;
pub mod principled;
pub mod tables;

pub use conductor::Conductor;
pub use dielectric::Dielectric;
pub use frame::Frame;
pub use fresnel::ConductorFresnel;
pub use microfacet::Ggx;
pub use mix::Mix;
pub use principled::{Principled, PrincipledParams};

use crate::Rgb;
use crate::sampling::warp;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// What a path carries: radiance (traced from the camera) or importance
/// (traced from the lights). Only transmission and view-weighted layering differ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Transport {
    #[default]
    Radiance,
    Importance,
}

/// The kind of lobe a direction was sampled from: what light-path expressions call D, G
/// and S, and what ray visibility calls diffuse and glossy rays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lobe {
    Diffuse,
    Glossy,
    /// A delta lobe (mirror, smooth glass).
    Singular,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Bsdf {
    /// Ideal diffuse reflection, shaded from whichever side the viewer is on.
    Lambert { albedo: Rgb },
    /// GGX conductor (two-sided).
    Conductor(Conductor),
    /// Dielectric interface (sided: the shading normal points outside).
    Dielectric(Dielectric),
    /// Layered Principled-style lobe set.
    Principled(Principled),
    /// A weighted sum of leaf BSDFs (Mix Shader, Add Shader); shared, so a static mix is
    /// borrowed from its material and a per-hit one costs one allocation.
    Mix(std::sync::Arc<Mix>),
}

/// A sampled direction. `wi` may be on either side (transmission): the
/// integrator checks it against the geometric normal.
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    pub wi: Vec3,
    /// f(wo, wi) (for delta lobes: the weight times the delta).
    pub f: Rgb,
    /// Solid-angle pdf (for delta lobes: the discrete probability).
    pub pdf: f32,
    pub delta: bool,
    /// Relative index of refraction crossed (1 for reflection); Russian
    /// roulette uses throughput · eta².
    pub eta: f32,
}

impl Bsdf {
    /// Reflectance at normal incidence, for the albedo AOV (for glass:
    /// reflectance plus tinted transmittance).
    pub fn albedo(&self) -> Rgb {
        match self {
            Bsdf::Lambert { albedo } => *albedo,
            Bsdf::Conductor(c) => c.albedo(),
            Bsdf::Dielectric(d) => d.albedo(),
            Bsdf::Principled(p) => p.albedo(),
            Bsdf::Mix(m) => m
                .parts()
                .iter()
                .fold(Rgb::ZERO, |a, (w, b)| a + *w * b.albedo()),
        }
    }

    /// True if the BSDF has any non-delta component (NEE is useful).
    pub fn has_smooth(&self) -> bool {
        match self {
            Bsdf::Lambert { .. } => true,
            Bsdf::Conductor(c) => !c.is_delta(),
            Bsdf::Dielectric(d) => !d.is_delta(),
            Bsdf::Principled(p) => p.has_smooth(),
            Bsdf::Mix(m) => m.parts().iter().any(|(_, b)| b.has_smooth()),
        }
    }

    /// The Lambertian lobe's reflectance seen from `view` (local frame; wo in
    /// radiance mode): the diffuse part of the BSDF is this / π for wi on
    /// `view`'s side, and [`Bsdf::without_diffuse`] is the rest, so that
    /// `eval = diffuse_albedo(wo) / π + without_diffuse().eval` (radiance).
    /// This is what irradiance caching and photon density estimates read.
    pub fn diffuse_albedo(&self, view: Vec3) -> Rgb {
        match self {
            Bsdf::Lambert { albedo } => *albedo,
            Bsdf::Conductor(_) | Bsdf::Dielectric(_) => Rgb::ZERO,
            Bsdf::Principled(p) => p.diffuse_albedo(view),
            Bsdf::Mix(m) => m.diffuse_albedo(view),
        }
    }

    /// The share of a reflection value `f` = f(wo, wi) (radiance mode, wi on wo's side) that
    /// the Lambertian lobe gives (ρ_d(wo)/π), per channel in [0, 1] (0 where `f` is 0).
    pub fn diffuse_share(&self, wo: Vec3, f: Rgb) -> Rgb {
        let fd = self.diffuse_albedo(wo) * std::f32::consts::FRAC_1_PI;
        Rgb::from_array([0, 1, 2].map(|c| {
            if f[c] > 0.0 {
                (fd[c] / f[c]).clamp(0.0, 1.0)
            } else {
                0.0
            }
        }))
    }

    /// True if the BSDF has a Lambertian lobe.
    pub fn has_diffuse(&self) -> bool {
        match self {
            Bsdf::Lambert { albedo } => albedo.max_element() > 0.0,
            Bsdf::Conductor(_) | Bsdf::Dielectric(_) => false,
            Bsdf::Principled(p) => p.diffuse_albedo(Vec3::Z).max_element() > 0.0,
            Bsdf::Mix(m) => m.parts().iter().any(|(_, b)| b.has_diffuse()),
        }
    }

    /// Every lobe but the Lambertian one (None: nothing is left).
    pub fn without_diffuse(&self) -> Option<Bsdf> {
        match self {
            Bsdf::Lambert { .. } => None,
            Bsdf::Conductor(_) | Bsdf::Dielectric(_) => Some(self.clone()),
            Bsdf::Principled(p) => p.without_diffuse().map(Bsdf::Principled),
            Bsdf::Mix(m) => m.map(Bsdf::without_diffuse),
        }
    }

    /// The delta lobes only (mirrors, smooth glass; None: there are none).
    pub fn only_delta(&self) -> Option<Bsdf> {
        match self {
            Bsdf::Lambert { .. } => None,
            Bsdf::Conductor(c) => c.is_delta().then(|| self.clone()),
            Bsdf::Dielectric(d) => d.is_delta().then(|| self.clone()),
            Bsdf::Principled(p) => p.only_delta().map(Bsdf::Principled),
            Bsdf::Mix(m) => m.map(Bsdf::only_delta),
        }
    }

    /// The non-delta lobes only (None: there are none).
    pub fn only_smooth(&self) -> Option<Bsdf> {
        match self {
            Bsdf::Lambert { .. } => Some(self.clone()),
            Bsdf::Conductor(c) => (!c.is_delta()).then(|| self.clone()),
            Bsdf::Dielectric(d) => (!d.is_delta()).then(|| self.clone()),
            Bsdf::Principled(p) => p.only_smooth().map(Bsdf::Principled),
            Bsdf::Mix(m) => m.map(Bsdf::only_smooth),
        }
    }

    /// Probability that `sample` at `wo` returns a delta lobe (so that
    /// `only_delta` sampled with probability q and `only_smooth` with 1 − q,
    /// each weight divided by its probability, is the full BSDF).
    pub fn delta_probability(&self, wo: Vec3) -> f32 {
        match self {
            Bsdf::Lambert { .. } => 0.0,
            Bsdf::Conductor(c) => c.is_delta() as u8 as f32,
            Bsdf::Dielectric(d) => d.is_delta() as u8 as f32,
            Bsdf::Principled(p) => p.delta_probability(wo),
            Bsdf::Mix(m) => m.delta_probability(wo),
        }
    }

    /// Smallest GGX roughness among the glossy (non-delta, non-Lambertian)
    /// lobes; 1 if there are none. A path through it blurs what it sees at
    /// least this much.
    pub fn glossy_roughness(&self) -> f32 {
        match self {
            Bsdf::Lambert { .. } => 1.0,
            Bsdf::Conductor(c) if !c.is_delta() => c.ggx.table_roughness(),
            Bsdf::Dielectric(d) if !d.is_delta() => d.ggx.table_roughness(),
            Bsdf::Conductor(_) | Bsdf::Dielectric(_) => 1.0,
            Bsdf::Principled(p) => p.glossy_roughness(),
            Bsdf::Mix(m) => m
                .parts()
                .iter()
                .map(|(_, b)| b.glossy_roughness())
                .fold(1.0, f32::min),
        }
    }

    /// The BSDF with its base colour replaced (image textures); types without
    /// a base colour are returned unchanged.
    pub fn with_base_color(&self, c: Rgb) -> Bsdf {
        match self {
            Bsdf::Lambert { .. } => Bsdf::Lambert {
                albedo: c.clamp(Rgb::ZERO, Rgb::ONE),
            },
            Bsdf::Conductor(k) => match k.fresnel {
                ConductorFresnel::Schlick { .. } => {
                    Bsdf::Conductor(k.with_schlick_f0(c.clamp(Rgb::ZERO, Rgb::ONE)))
                }
                _ => self.clone(),
            },
            Bsdf::Principled(p) => {
                Bsdf::Principled(p.with_base_color(c.clamp(Rgb::ZERO, Rgb::ONE)))
            }
            Bsdf::Dielectric(_) => self.clone(),
            Bsdf::Mix(m) => m
                .map(|b| Some(b.with_base_color(c)))
                .unwrap_or_else(|| self.clone()),
        }
    }

    /// True if some leaf is a dielectric interface (glass).
    pub fn has_dielectric(&self) -> bool {
        match self {
            Bsdf::Dielectric(_) => true,
            Bsdf::Mix(m) => m.parts().iter().any(|(_, b)| b.has_dielectric()),
            _ => false,
        }
    }

    /// True if the BSDF never scatters (a path may stop here).
    pub fn is_black(&self) -> bool {
        match self {
            Bsdf::Lambert { albedo } => albedo.max_element() <= 0.0,
            // Fresnel reaches 1 at grazing angles whatever F0 is
            Bsdf::Conductor(_) => false,
            Bsdf::Dielectric(d) => d.is_black(),
            Bsdf::Principled(p) => p.is_black(),
            Bsdf::Mix(m) => m.parts().iter().all(|(_, b)| b.is_black()),
        }
    }

    /// f(wo, wi) for radiance transport.
    #[inline]
    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        self.eval_mode(wo, wi, Transport::Radiance)
    }

    pub fn eval_mode(&self, wo: Vec3, wi: Vec3, mode: Transport) -> Rgb {
        match self {
            Bsdf::Lambert { albedo } => {
                if wo.z * wi.z > 0.0 {
                    *albedo * FRAC_1_PI
                } else {
                    Rgb::ZERO
                }
            }
            Bsdf::Conductor(c) => c.eval(wo, wi),
            Bsdf::Dielectric(d) => d.eval(wo, wi, mode),
            Bsdf::Principled(p) => p.eval(wo, wi, mode),
            Bsdf::Mix(m) => m.eval(wo, wi, mode),
        }
    }

    /// Solid-angle density of `sample` (non-delta part).
    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        match self {
            Bsdf::Lambert { .. } => {
                if wo.z * wi.z > 0.0 {
                    wi.z.abs() * FRAC_1_PI
                } else {
                    0.0
                }
            }
            Bsdf::Conductor(c) => c.pdf(wo, wi),
            Bsdf::Dielectric(d) => d.pdf(wo, wi),
            Bsdf::Principled(p) => p.pdf(wo, wi),
            Bsdf::Mix(m) => m.pdf(wo, wi),
        }
    }

    /// `(eval_mode(wo, wi, mode), pdf(wo, wi), pdf(wi, wo))` — the value and both
    /// directions' densities, as a bidirectional connection reads them — bit for bit the
    /// three calls' values, in one pass where the BSDF shares work between them
    /// (Principled, conductors: layer albedos, half vector, D and Λ once).
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3, mode: Transport) -> (Rgb, f32, f32) {
        match self {
            Bsdf::Lambert { albedo } => {
                if wo.z * wi.z > 0.0 {
                    (
                        *albedo * FRAC_1_PI,
                        wi.z.abs() * FRAC_1_PI,
                        wo.z.abs() * FRAC_1_PI,
                    )
                } else {
                    (Rgb::ZERO, 0.0, 0.0)
                }
            }
            Bsdf::Conductor(c) => c.eval_pdf(wo, wi),
            Bsdf::Principled(p) => p.eval_pdf(wo, wi, mode),
            Bsdf::Dielectric(_) | Bsdf::Mix(_) => (
                self.eval_mode(wo, wi, mode),
                self.pdf(wo, wi),
                self.pdf(wi, wo),
            ),
        }
    }

    /// The kind of lobe lobe sample `uc` picked for a sample from wo (`delta`: the sample's
    /// own flag).
    pub fn sampled_lobe(&self, wo: Vec3, uc: f32, delta: bool) -> Lobe {
        if delta {
            return Lobe::Singular;
        }
        match self {
            Bsdf::Lambert { .. } => Lobe::Diffuse,
            Bsdf::Conductor(_) | Bsdf::Dielectric(_) => Lobe::Glossy,
            Bsdf::Principled(p) if p.picks_diffuse(wo, uc) => Lobe::Diffuse,
            Bsdf::Principled(_) => Lobe::Glossy,
            Bsdf::Mix(m) => m.sampled_lobe(wo, uc, delta),
        }
    }

    /// Sample wi given wo (radiance transport); `uc` picks a lobe, `u` the direction in it.
    #[inline]
    pub fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<BsdfSample> {
        self.sample_mode(wo, uc, u, Transport::Radiance)
    }

    pub fn sample_mode(&self, wo: Vec3, uc: f32, u: Vec2, mode: Transport) -> Option<BsdfSample> {
        let (wi, f, pdf, delta, eta) = match self {
            Bsdf::Lambert { albedo } => {
                if wo.z == 0.0 {
                    return None;
                }
                let mut wi = warp::cosine_hemisphere(u);
                if wo.z < 0.0 {
                    wi.z = -wi.z;
                }
                let pdf = wi.z.abs() * FRAC_1_PI;
                (wi, *albedo * FRAC_1_PI, pdf, false, 1.0)
            }
            Bsdf::Conductor(c) => {
                let (wi, f, pdf, delta) = c.sample(wo, uc, u)?;
                (wi, f, pdf, delta, 1.0)
            }
            Bsdf::Dielectric(d) => d.sample(wo, uc, u, mode)?,
            Bsdf::Principled(p) => p.sample(wo, uc, u, mode)?,
            Bsdf::Mix(m) => {
                let s = m.sample(wo, uc, u, mode)?;
                (s.wi, s.f, s.pdf, s.delta, s.eta)
            }
        };
        if !(pdf > 0.0) || !pdf.is_finite() || !f.is_finite() {
            return None;
        }
        Some(BsdfSample {
            wi,
            f,
            pdf,
            delta,
            eta,
        })
    }
}
