//! Dielectric interface: smooth (delta reflection + refraction with exact
//! Fresnel) or rough (GGX reflection + transmission, Walter et al., "Microfacet
//! Models for Refraction through Rough Surfaces", 2007), and a thin-walled
//! variant (a sheet: reflection plus straight-through transmission with the
//! sheet's inter-reflections summed, no bending).
//!
//! Sides: `eta` is η_inside / η_outside, the shading normal points outside;
//! wo.z > 0 means the viewer is outside (entering), wo.z < 0 inside.
//! Transmission in radiance mode carries the 1/η² radiance scaling (η the
//! relative IOR crossed); importance mode does not (Veach 1997, §5.2).

use super::Transport;
use super::fresnel;
use super::microfacet::{Ggx, reflect, refract};
use crate::Rgb;
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dielectric {
    /// η_inside / η_outside.
    pub eta: f32,
    pub ggx: Ggx,
    pub thin_walled: bool,
    /// Multiplies transmission (each crossing).
    pub tint: Rgb,
}

/// A sheet's total reflectance from one interface's R (both faces, all
/// inter-reflections): R + T²R / (1 − R²) = 2R / (1 + R).
#[inline]
fn thin_r(r: f32) -> f32 {
    if r >= 1.0 { 1.0 } else { 2.0 * r / (1.0 + r) }
}

#[inline]
fn flip_z(w: Vec3) -> Vec3 {
    Vec3::new(w.x, w.y, -w.z)
}

impl Dielectric {
    pub fn new(eta: f32, ggx: Ggx, thin_walled: bool, tint: Rgb) -> Dielectric {
        Dielectric {
            eta,
            ggx,
            thin_walled,
            tint,
        }
    }

    pub fn is_delta(&self) -> bool {
        self.ggx.is_delta()
    }

    /// Relative IOR crossed when transmitting from the side of `wo`.
    #[inline]
    pub fn etap(&self, wo: Vec3) -> f32 {
        if self.thin_walled {
            1.0
        } else if wo.z > 0.0 {
            self.eta
        } else {
            1.0 / self.eta
        }
    }

    /// Reflectance + tinted transmittance at normal incidence.
    pub fn albedo(&self) -> Rgb {
        let r = fresnel::f0_from_ior(self.eta);
        let r = if self.thin_walled { thin_r(r) } else { r };
        Rgb::splat(r) + self.tint * (1.0 - r)
    }

    pub fn is_black(&self) -> bool {
        fresnel::f0_from_ior(self.eta) <= 0.0 && self.tint.max_element() <= 0.0
    }

    /// Estimated directional albedo at wo (importance mode), for lobe selection.
    pub fn albedo_estimate(&self, wo: Vec3) -> f32 {
        let r = if self.thin_walled {
            thin_r(fresnel::dielectric(wo.z.abs(), self.eta))
        } else {
            fresnel::dielectric(wo.z, self.eta)
        };
        r + (1.0 - r) * self.tint.element_sum() / 3.0
    }

    /// The microfacet normal (z > 0) joining wo and wi, and whether it is a
    /// reflection; None if degenerate or back-facing.
    #[inline]
    fn half_vector(&self, wo: Vec3, wi: Vec3) -> Option<(Vec3, bool)> {
        let (co, ci) = (wo.z, wi.z);
        if co == 0.0 || ci == 0.0 {
            return None;
        }
        let reflect = co * ci > 0.0;
        let etap = self.etap(wo);
        let h = if reflect { wi + wo } else { wi * etap + wo };
        let l2 = h.length_squared();
        if l2 <= 1e-20 {
            return None;
        }
        let mut h = h / l2.sqrt();
        if h.z < 0.0 {
            h = -h;
        }
        // both directions on the front side of the microfacet relative to their macro side
        if h.dot(wi) * ci <= 0.0 || h.dot(wo) * co <= 0.0 {
            return None;
        }
        Some((h, reflect))
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3, mode: Transport) -> Rgb {
        if self.is_delta() {
            return Rgb::ZERO;
        }
        if self.thin_walled {
            return self.eval_thin(wo, wi);
        }
        let Some((h, is_refl)) = self.half_vector(wo, wi) else {
            return Rgb::ZERO;
        };
        let f = fresnel::dielectric(wo.dot(h), self.eta);
        let d = self.ggx.d(h);
        let g = self.ggx.g2(wo, wi);
        if is_refl {
            Rgb::splat(d * g * f / (4.0 * (wo.z * wi.z).abs()))
        } else {
            let etap = self.etap(wo);
            let (hi, ho) = (wi.dot(h), wo.dot(h));
            let denom = hi + ho / etap;
            let mut ft =
                d * g * (1.0 - f) * (hi * ho).abs() / (denom * denom * (wi.z * wo.z).abs());
            if mode == Transport::Radiance {
                ft /= etap * etap;
            }
            self.tint * ft
        }
    }

    fn eval_thin(&self, wo: Vec3, wi: Vec3) -> Rgb {
        let (wo, is_refl, wr) = thin_fold(wo, wi);
        let Some((f, c, _)) = self.ggx.reflection(wo, wr) else {
            return Rgb::ZERO;
        };
        let r = thin_r(fresnel::dielectric(c, self.eta));
        if is_refl {
            Rgb::splat(f * r)
        } else {
            self.tint * (f * (1.0 - r))
        }
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.is_delta() {
            return 0.0;
        }
        if self.thin_walled {
            let (wo, is_refl, wr) = thin_fold(wo, wi);
            let Some((_, c, p)) = self.ggx.reflection(wo, wr) else {
                return 0.0;
            };
            let r = thin_r(fresnel::dielectric(c, self.eta));
            return p * if is_refl { r } else { 1.0 - r };
        }
        let Some((h, is_refl)) = self.half_vector(wo, wi) else {
            return 0.0;
        };
        let ho = wo.dot(h);
        let r = fresnel::dielectric(ho, self.eta);
        let pv = self.ggx.pdf_visible(wo, h);
        if is_refl {
            pv / (4.0 * ho.abs()) * r
        } else {
            let etap = self.etap(wo);
            let hi = wi.dot(h);
            let denom = hi + ho / etap;
            pv * hi.abs() / (denom * denom) * (1.0 - r)
        }
    }

    /// Returns (wi, f, pdf, delta, eta crossed).
    pub fn sample(
        &self,
        wo: Vec3,
        uc: f32,
        u: Vec2,
        mode: Transport,
    ) -> Option<(Vec3, Rgb, f32, bool, f32)> {
        if wo.z == 0.0 {
            return None;
        }
        let co = wo.z.abs();
        if self.is_delta() {
            if self.thin_walled {
                let r = thin_r(fresnel::dielectric(co, self.eta));
                return if uc < r {
                    Some((
                        Vec3::new(-wo.x, -wo.y, wo.z),
                        Rgb::splat(r / co),
                        r,
                        true,
                        1.0,
                    ))
                } else {
                    Some((-wo, self.tint * ((1.0 - r) / co), 1.0 - r, true, 1.0))
                };
            }
            let r = fresnel::dielectric(wo.z, self.eta);
            if uc < r {
                return Some((
                    Vec3::new(-wo.x, -wo.y, wo.z),
                    Rgb::splat(r / co),
                    r,
                    true,
                    1.0,
                ));
            }
            let etap = self.etap(wo);
            let n = Vec3::new(0.0, 0.0, wo.z.signum());
            let wi = refract(wo, n, etap)?;
            let t = 1.0 - r;
            let mut ft = t / wi.z.abs();
            if mode == Transport::Radiance {
                ft /= etap * etap;
            }
            return Some((wi, self.tint * ft, t, true, etap));
        }
        let wi = if self.thin_walled {
            // the sheet is symmetric: work on wo's side mirrored to +z
            let wo_t = Vec3::new(wo.x, wo.y, co);
            let h = self.ggx.sample_visible(wo_t, u);
            let c = wo_t.dot(h);
            let wr = reflect(wo_t, h);
            if wr.z <= 0.0 || c <= 0.0 {
                return None;
            }
            let r = thin_r(fresnel::dielectric(c, self.eta));
            let w = if uc < r { wr } else { flip_z(wr) };
            if wo.z < 0.0 { flip_z(w) } else { w }
        } else {
            // a visible normal as seen from wo's side (point-mirrored to +z)
            let h = self
                .ggx
                .sample_visible(if wo.z > 0.0 { wo } else { -wo }, u);
            let ho = wo.dot(h);
            let r = fresnel::dielectric(ho, self.eta);
            if uc < r {
                let wi = reflect(wo, h);
                if wi.z * wo.z <= 0.0 {
                    return None;
                }
                wi
            } else {
                let n = if ho > 0.0 { h } else { -h };
                let wi = refract(wo, n, self.etap(wo))?;
                if wi.z * wo.z >= 0.0 {
                    return None;
                }
                wi
            }
        };
        let pdf = self.pdf(wo, wi);
        if pdf <= 0.0 || !pdf.is_finite() {
            return None;
        }
        let eta = if wi.z * wo.z < 0.0 {
            self.etap(wo)
        } else {
            1.0
        };
        Some((wi, self.eval(wo, wi, mode), pdf, false, eta))
    }
}

/// A thin sheet seen from `wo`: both directions folded to wo's side (z > 0), whether `wi`
/// is a reflection, and `wi` mirrored into the reflection hemisphere.
#[inline]
fn thin_fold(wo: Vec3, wi: Vec3) -> (Vec3, bool, Vec3) {
    let (wo, wi) = if wo.z < 0.0 {
        (flip_z(wo), flip_z(wi))
    } else {
        (wo, wi)
    };
    if wi.z > 0.0 {
        (wo, true, wi)
    } else {
        (wo, false, flip_z(wi))
    }
}
