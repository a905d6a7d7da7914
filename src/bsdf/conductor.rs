//! Rough conductor: GGX microfacet reflection (Walter et al. 2007, height-
//! correlated Smith G2) with visible-normal sampling, Schlick or complex-IOR
//! Fresnel, and Kulla–Conty multiple-scattering energy compensation; a delta
//! mirror when the roughness is (nearly) zero. Shaded from both sides.

use super::fresnel::ConductorFresnel;
use super::microfacet::Ggx;
use super::tables;
use crate::Rgb;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    pub ggx: Ggx,
    pub fresnel: ConductorFresnel,
    /// The lobe's albedo / compensation-sampling tables (None for a mirror).
    lobe: Option<&'static tables::LobeTable>,
    /// Kulla–Conty: F_avg² E_avg / (1 − F_avg (1 − E_avg)) / (π (1 − E_avg)),
    /// zero when compensation is off or there is nothing to compensate.
    ms_scale: Rgb,
    /// Mean over channels of F_ms: the compensation lobe's albedo at wo is
    /// F_ms (1 − E(wo)).
    ms_albedo: f32,
    multiple_scattering: bool,
}

impl Conductor {
    pub fn new(ggx: Ggx, fresnel: ConductorFresnel, multiple_scattering: bool) -> Conductor {
        let mut ms_scale = Rgb::ZERO;
        let mut ms_albedo = 0.0;
        let lobe = (!ggx.is_delta()).then(|| tables::lobe_table(ggx.ax, ggx.ay));
        if let (true, Some(t)) = (multiple_scattering, lobe) {
            let e_avg = t.e_avg;
            if e_avg < 1.0 - 1e-5 {
                let f_avg = fresnel.average();
                let f_ms = f_avg * f_avg * e_avg / (Rgb::ONE - f_avg * (1.0 - e_avg));
                ms_scale = f_ms * (FRAC_1_PI / (1.0 - e_avg));
                ms_albedo = f_ms.element_sum() / 3.0;
            }
        }
        Conductor {
            ggx,
            fresnel,
            lobe,
            ms_scale,
            ms_albedo,
            multiple_scattering,
        }
    }

    /// The same lobe with another Schlick F0 (textured base colours): the
    /// roughness tables are reused, only the Fresnel-dependent terms change.
    pub fn with_schlick_f0(&self, f0: Rgb) -> Conductor {
        let fresnel = ConductorFresnel::Schlick { f0 };
        let mut c = *self;
        c.fresnel = fresnel;
        c.ms_scale = Rgb::ZERO;
        c.ms_albedo = 0.0;
        if let (true, Some(t)) = (self.multiple_scattering, self.lobe) {
            let e_avg = t.e_avg;
            if e_avg < 1.0 - 1e-5 {
                let f_avg = fresnel.average();
                let f_ms = f_avg * f_avg * e_avg / (Rgb::ONE - f_avg * (1.0 - e_avg));
                c.ms_scale = f_ms * (FRAC_1_PI / (1.0 - e_avg));
                c.ms_albedo = f_ms.element_sum() / 3.0;
            }
        }
        c
    }

    pub fn is_delta(&self) -> bool {
        self.ggx.is_delta()
    }

    pub fn albedo(&self) -> Rgb {
        self.fresnel.eval(1.0)
    }

    /// White single-scattering albedo seen from `w` (either side).
    #[inline]
    fn e(&self, w: Vec3) -> f32 {
        self.lobe.map_or(1.0, |t| t.albedo(w))
    }

    /// Lobe-selection weights (single scattering, multiple scattering) at wo.
    fn weights(&self, wo: Vec3) -> (f32, f32) {
        self.weights_e(wo, self.e(wo))
    }

    /// [`Self::weights`] with E(wo) given.
    #[inline]
    fn weights_e(&self, wo: Vec3, e: f32) -> (f32, f32) {
        let mu_o = wo.z.abs();
        let ss = self.fresnel.eval(mu_o).element_sum() / 3.0 * e;
        let ms = self.ms_albedo * (1.0 - e);
        (ss.max(1e-6), ms.max(0.0))
    }

    /// Estimated directional albedo at wo (for lobe selection in a mixture).
    pub fn albedo_estimate(&self, wo: Vec3) -> f32 {
        if self.is_delta() {
            return self.fresnel.eval(wo.z.abs()).element_sum() / 3.0;
        }
        let (a, b) = self.weights(wo);
        a + b
    }

    fn ms_term(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if self.ms_scale == Rgb::ZERO {
            return Rgb::ZERO;
        }
        self.ms_scale * ((1.0 - self.e(wo)) * (1.0 - self.e(wi)))
    }

    /// Flip both directions so wo is in the upper hemisphere.
    #[inline]
    fn upper(wo: Vec3, wi: Vec3) -> (Vec3, Vec3, f32) {
        if wo.z < 0.0 {
            (
                Vec3::new(wo.x, wo.y, -wo.z),
                Vec3::new(wi.x, wi.y, -wi.z),
                -1.0,
            )
        } else {
            (wo, wi, 1.0)
        }
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3) -> Rgb {
        if self.is_delta() {
            return Rgb::ZERO;
        }
        let (wo, wi, _) = Self::upper(wo, wi);
        let Some((f, c, _)) = self.ggx.reflection(wo, wi) else {
            return Rgb::ZERO;
        };
        self.fresnel.eval(c) * f + self.ms_term(wo, wi)
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_delta() {
            return 0.0;
        }
        let (wo, wi, _) = Self::upper(wo, wi);
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return 0.0;
        }
        let (ws, wm) = self.weights(wo);
        let p_ms = wm / (ws + wm);
        let p_ss = self.ggx.reflection(wo, wi).map_or(0.0, |(_, _, p)| p);
        let p_c = if p_ms > 0.0 {
            self.lobe.map_or(0.0, |t| t.pdf_ms(wi))
        } else {
            0.0
        };
        (1.0 - p_ms) * p_ss + p_ms * p_c
    }

    /// (eval(wo, wi), pdf(wo, wi), pdf(wi, wo)) in one pass, bit for bit the three calls'
    /// values (the half vector, D, Λ and the albedos E(wo), E(wi) computed once).
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Rgb, f32, f32) {
        if self.is_delta() {
            return (Rgb::ZERO, 0.0, 0.0);
        }
        // wo and wi on one side flip alike whichever of them leads
        let (wo, wi, _) = Self::upper(wo, wi);
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return (Rgb::ZERO, 0.0, 0.0);
        }
        let (fwd, p_ss_rev) = self.ggx.reflection_pair(wo, wi);
        let (e_o, e_i) = (self.e(wo), self.e(wi));
        let f = fwd.map_or(Rgb::ZERO, |(f, c, _)| {
            let ms = if self.ms_scale == Rgb::ZERO {
                Rgb::ZERO
            } else {
                self.ms_scale * ((1.0 - e_o) * (1.0 - e_i))
            };
            self.fresnel.eval(c) * f + ms
        });
        let pdf = |(ws, wm): (f32, f32), p_ss: f32, to: Vec3| {
            let p_ms = wm / (ws + wm);
            let p_c = if p_ms > 0.0 {
                self.lobe.map_or(0.0, |t| t.pdf_ms(to))
            } else {
                0.0
            };
            (1.0 - p_ms) * p_ss + p_ms * p_c
        };
        let p_ss = fwd.map_or(0.0, |(_, _, p)| p);
        (
            f,
            pdf(self.weights_e(wo, e_o), p_ss, wi),
            pdf(self.weights_e(wi, e_i), p_ss_rev, wo),
        )
    }

    /// Returns (wi, f, pdf, delta).
    pub fn sample(&self, wo: Vec3, uc: f32, u: Vec2) -> Option<(Vec3, Rgb, f32, bool)> {
        if wo.z == 0.0 {
            return None;
        }
        let sign = wo.z.signum();
        let wo_u = Vec3::new(wo.x, wo.y, wo.z.abs());
        if self.is_delta() {
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            let f = self.fresnel.eval(wo_u.z) / wo_u.z;
            return Some((wi, f, 1.0, true));
        }
        let (ws, wm) = self.weights(wo_u);
        let p_ms = wm / (ws + wm);
        let wi_u = if uc < p_ms {
            self.lobe?.sample_ms(u)
        } else {
            self.ggx.sample_reflection(wo_u, u)?.0
        };
        if wi_u.z <= 0.0 {
            return None;
        }
        let wi = Vec3::new(wi_u.x, wi_u.y, wi_u.z * sign);
        let pdf = self.pdf(wo, wi);
        if pdf <= 0.0 {
            return None;
        }
        Some((wi, self.eval(wo, wi), pdf, false))
    }
}
