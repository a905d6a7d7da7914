//! A Principled-style layered lobe set approximating Cycles' Principled BSDF
//! (Blender 4.x): from the top,
//!
//! - **coat**: GGX reflection with the dielectric Fresnel of `coat_ior`,
//!   weight `coat`; everything below is scaled by 1 − coat · E_coat(μ);
//! - **metal** (weight `metallic`): a GGX conductor with F0 = base colour
//!   (Schlick — Cycles' F82-tint model with its default white tint is exactly
//!   Schlick) and Kulla–Conty multiple-scattering compensation;
//! - **glass** (weight (1 − metallic) · transmission): a rough dielectric of
//!   `ior`, transmission tinted by √base colour per crossing (so a closed
//!   object shows the base colour after entering and leaving, as Cycles does);
//! - **specular** (weight (1 − metallic)(1 − transmission)): GGX reflection with
//!   the exact Fresnel of the IOR whose F0 is F0(ior) · 2 · specular_ior_level
//!   (0.5 neutral, 0 none, 1 doubles F0); under a coat the IOR is taken
//!   relative to the coat (ior / coat_ior, mixed by the coat weight);
//! - **diffuse**: Lambert with the base colour, scaled by 1 − E_spec(μ) so the
//!   specular-over-diffuse layer conserves energy.
//!
//! E(μ) are the tabulated directional albedos ([`super::tables`]) evaluated at
//! the cosine μ of the *view* direction, as Cycles weights its closures: wo
//! in radiance mode, wi in importance mode (so importance mode is the exact
//! adjoint, f_imp(wo, wi) = f_rad(wi, wo)). The opaque lobes are two-sided,
//! the glass lobe is sided (wo.z < 0 = inside). Lobes are picked in `sample`
//! by their estimated albedo at wo; `pdf` is the mixture pdf and `eval` the
//! sum over non-delta lobes.

use super::conductor::Conductor;
use super::dielectric::Dielectric;
use super::fresnel::{self, ConductorFresnel};
use super::microfacet::Ggx;
use super::{Transport, tables};
use crate::Rgb;
use crate::sampling::warp;
use glam::{Vec2, Vec3};
use std::f32::consts::FRAC_1_PI;

/// Inputs of [`Principled::new`] (Cycles' socket names and defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipledParams {
    pub base_color: Rgb,
    pub metallic: f32,
    pub roughness: f32,
    pub ior: f32,
    pub specular_ior_level: f32,
    pub transmission: f32,
    pub coat: f32,
    pub coat_roughness: f32,
    pub coat_ior: f32,
    pub anisotropic: f32,
}

impl Default for PrincipledParams {
    fn default() -> Self {
        PrincipledParams {
            base_color: Rgb::splat(0.8),
            metallic: 0.0,
            roughness: 0.5,
            ior: 1.5,
            specular_ior_level: 0.5,
            transmission: 0.0,
            coat: 0.0,
            coat_roughness: 0.03,
            coat_ior: 1.5,
            anisotropic: 0.0,
        }
    }
}

/// A GGX reflection lobe with the exact dielectric Fresnel (viewer outside).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Layer {
    ggx: Ggx,
    eta: f32,
    /// Table coordinate √F0.
    s: f32,
}

impl Layer {
    fn new(ggx: Ggx, eta: f32) -> Layer {
        Layer {
            ggx,
            eta,
            s: tables::s_from_ior(eta),
        }
    }
    fn fresnel(&self, c: f32) -> f32 {
        if self.s <= 0.0 {
            0.0
        } else {
            fresnel::dielectric(c, self.eta)
        }
    }
    /// Directional albedo E(w) of the lobe seen from `w` (either side).
    fn albedo(&self, w: Vec3) -> f32 {
        let mu = w.z.abs();
        if self.s <= 0.0 {
            0.0
        } else if self.ggx.is_delta() {
            self.fresnel(mu)
        } else {
            tables::albedo(mu, self.ggx.table_roughness(), self.s)
        }
    }
    fn eval(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.ggx
            .reflection(wo, wi)
            .map_or(0.0, |(f, c, _)| f * self.fresnel(c))
    }
    fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.ggx.reflection(wo, wi).map_or(0.0, |(_, _, p)| p)
    }
    /// (eval(wo, wi), pdf(wo, wi), pdf(wi, wo)) bit for bit, sharing the half vector.
    fn eval_pdf(&self, wo: Vec3, wi: Vec3) -> (Rgb, f32, f32) {
        let (fwd, rev) = self.ggx.reflection_pair(wo, wi);
        let (f, p) = fwd.map_or((0.0, 0.0), |(f, c, p)| (f * self.fresnel(c), p));
        (Rgb::splat(f), p, rev)
    }
}

const COAT: usize = 0;
const METAL: usize = 1;
const GLASS: usize = 2;
const SPEC: usize = 3;
const DIFFUSE: usize = 4;
const N_LOBES: usize = 5;

/// The layer weights at a view direction and the two layer albedos they came from.
#[derive(Clone, Copy, Debug)]
struct Layering {
    w: [f32; N_LOBES],
    /// E_coat(view) (0 without a coat).
    e_coat: f32,
    /// E_spec(view).
    e_spec: f32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Principled {
    base: Rgb,
    metallic: f32,
    transmission: f32,
    coat: f32,
    metal: Conductor,
    glass: Dielectric,
    spec: Layer,
    coat_layer: Layer,
    /// Lobes taking part (bit i = lobe i): the full set, or a part of it
    /// ([`Principled::without_diffuse`], [`Principled::only_delta`], …).
    mask: u8,
}

/// Every lobe.
const ALL: u8 = (1 << N_LOBES) - 1;

/// The lobe lobe sample `uc` picks by the probabilities `p`, and the probability mass
/// before it (the rest of `uc` is reused inside the lobe).
fn pick_lobe(p: &[f32; N_LOBES], uc: f32) -> Option<(usize, f32)> {
    let mut lo = 0.0;
    for (i, &pi) in p.iter().enumerate() {
        if pi > 0.0 && (uc < lo + pi || i == N_LOBES - 1) {
            return Some((i, lo));
        }
        lo += pi;
    }
    // rounding left uc past the last positive lobe
    let lobe = (0..N_LOBES).rev().find(|&i| p[i] > 0.0)?;
    Some((lobe, 1.0 - p[lobe]))
}

#[inline]
fn flip_to(wo: Vec3, wi: Vec3) -> (Vec3, Vec3) {
    if wo.z < 0.0 {
        (Vec3::new(wo.x, wo.y, -wo.z), Vec3::new(wi.x, wi.y, -wi.z))
    } else {
        (wo, wi)
    }
}

impl Principled {
    pub fn new(p: &PrincipledParams) -> Principled {
        let ggx = Ggx::from_roughness(p.roughness, p.anisotropic);
        let metal = Conductor::new(ggx, ConductorFresnel::Schlick { f0: p.base_color }, true);
        let glass = Dielectric::new(
            p.ior,
            ggx,
            false,
            Rgb::new(
                p.base_color.x.sqrt(),
                p.base_color.y.sqrt(),
                p.base_color.z.sqrt(),
            ),
        );
        // the specular layer's IOR: relative to the coat, then the level adjustment
        let ior = p.ior * (1.0 - p.coat) + (p.ior / p.coat_ior) * p.coat;
        let f0 = (fresnel::f0_from_ior(ior) * 2.0 * p.specular_ior_level).min(1.0);
        let spec_eta = if f0 >= 1.0 {
            f32::INFINITY
        } else {
            fresnel::ior_from_f0(f0)
        };
        let mut spec = Layer::new(ggx, spec_eta);
        if f0 >= 1.0 {
            spec.s = 1.0;
        }
        let coat_layer = Layer::new(Ggx::from_roughness(p.coat_roughness, 0.0), p.coat_ior);
        Principled {
            base: p.base_color,
            metallic: p.metallic,
            transmission: p.transmission,
            coat: p.coat,
            metal,
            glass,
            spec,
            coat_layer,
            mask: ALL,
        }
    }

    /// The Lambertian lobe's reflectance seen from `view` (radiance mode: wo),
    /// after the layers above it: f_diffuse = this / π on `view`'s side.
    pub fn diffuse_albedo(&self, view: Vec3) -> Rgb {
        if !self.lobe_active()[DIFFUSE] {
            return Rgb::ZERO;
        }
        self.base * self.weights(view)[DIFFUSE]
    }

    /// The same BSDF restricted to the lobes `keep` selects (None if none is active).
    fn part(&self, keep: impl Fn(usize, bool) -> bool) -> Option<Principled> {
        let d = self.lobe_delta();
        let mut mask = 0u8;
        for (i, &di) in d.iter().enumerate() {
            if keep(i, di) {
                mask |= 1 << i;
            }
        }
        let p = Principled {
            mask: self.mask & mask,
            ..*self
        };
        (!p.is_black()).then_some(p)
    }

    /// Every lobe but the Lambertian one.
    pub fn without_diffuse(&self) -> Option<Principled> {
        self.part(|i, _| i != DIFFUSE)
    }

    /// The delta (smooth-surface) lobes only.
    pub fn only_delta(&self) -> Option<Principled> {
        self.part(|_, d| d)
    }

    /// The non-delta lobes only.
    pub fn only_smooth(&self) -> Option<Principled> {
        self.part(|_, d| !d)
    }

    /// Probability that `sample` at `wo` picks a delta lobe.
    pub fn delta_probability(&self, wo: Vec3) -> f32 {
        let Some(p) = self.probabilities(wo) else {
            return 0.0;
        };
        let d = self.lobe_delta();
        (0..N_LOBES).filter(|&i| d[i]).map(|i| p[i]).sum()
    }

    /// Smallest roughness among the active glossy (non-delta, non-Lambertian)
    /// lobes; 1 if there is none.
    pub fn glossy_roughness(&self) -> f32 {
        let a = self.lobe_active();
        let d = self.lobe_delta();
        let r = [
            self.coat_layer.ggx.table_roughness(),
            self.metal.ggx.table_roughness(),
            self.glass.ggx.table_roughness(),
            self.spec.ggx.table_roughness(),
        ];
        (0..DIFFUSE)
            .filter(|&i| a[i] && !d[i])
            .map(|i| r[i])
            .fold(1.0, f32::min)
    }

    /// The same lobe set with another metallic weight (node programs).
    pub fn with_metallic(&self, m: f32) -> Principled {
        Principled {
            metallic: m,
            ..*self
        }
    }

    /// The same lobe set with another base colour (textures).
    pub fn with_base_color(&self, c: Rgb) -> Principled {
        let mut p = *self;
        p.set_base_color(c);
        p
    }

    /// [`Self::with_base_color`] in place (node programs: no copy of the lobe set).
    pub fn set_base_color(&mut self, c: Rgb) {
        self.base = c;
        self.metal = self.metal.with_schlick_f0(c);
        self.glass.tint = Rgb::new(c.x.sqrt(), c.y.sqrt(), c.z.sqrt());
    }

    /// [`Self::with_metallic`] in place.
    pub fn set_metallic(&mut self, m: f32) {
        self.metallic = m;
    }

    /// Layer weights for the view direction `view` (0 for lobes outside the mask).
    fn weights(&self, view: Vec3) -> [f32; N_LOBES] {
        self.layering(view).w
    }

    /// The layer weights at `view` with the coat's and the specular layer's albedos there
    /// (the lobe probabilities read them again).
    fn layering(&self, view: Vec3) -> Layering {
        let e_coat = if self.coat > 0.0 {
            self.coat_layer.albedo(view)
        } else {
            0.0
        };
        let below = if self.coat > 0.0 {
            1.0 - self.coat * e_coat
        } else {
            1.0
        };
        let e_spec = self.spec.albedo(view);
        let dielectric = below * (1.0 - self.metallic);
        let spec = dielectric * (1.0 - self.transmission);
        let mut w = [
            self.coat,
            below * self.metallic,
            dielectric * self.transmission,
            spec,
            spec * (1.0 - e_spec),
        ];
        // a part of the lobe set keeps the layering of the whole
        for (i, wi) in w.iter_mut().enumerate() {
            if self.mask & (1 << i) == 0 {
                *wi = 0.0;
            }
        }
        Layering { w, e_coat, e_spec }
    }

    /// Lobe-selection probabilities at wo (their estimated albedos), normalised.
    fn probabilities(&self, wo: Vec3) -> Option<[f32; N_LOBES]> {
        self.probabilities_with(wo, &self.layering(wo))
    }

    /// [`Self::probabilities`] with the layering at wo given; only active lobes' albedos
    /// are estimated.
    fn probabilities_with(&self, wo: Vec3, l: &Layering) -> Option<[f32; N_LOBES]> {
        let active = self.lobe_active();
        let est = |i: usize| match i {
            COAT => l.e_coat,
            METAL => self.metal.albedo_estimate(wo),
            GLASS => self.glass.albedo_estimate(wo),
            SPEC => l.e_spec,
            _ => self.base.element_sum() / 3.0,
        };
        let mut p = [0.0f32; N_LOBES];
        let mut sum = 0.0;
        for i in 0..N_LOBES {
            p[i] = if active[i] {
                (l.w[i] * est(i)).max(0.0)
            } else {
                0.0
            };
            sum += p[i];
        }
        if sum <= 0.0 || !sum.is_finite() {
            return None;
        }
        for x in p.iter_mut() {
            *x /= sum;
        }
        Some(p)
    }

    fn lobe_active(&self) -> [bool; N_LOBES] {
        let diel = 1.0 - self.metallic;
        let opaque = diel * (1.0 - self.transmission);
        let on = |i: usize| self.mask & (1 << i) != 0;
        [
            on(COAT) && self.coat > 0.0 && self.coat_layer.s > 0.0,
            on(METAL) && self.metallic > 0.0,
            on(GLASS) && diel * self.transmission > 0.0 && !self.glass.is_black(),
            on(SPEC) && opaque > 0.0 && self.spec.s > 0.0,
            on(DIFFUSE) && opaque > 0.0 && self.base.max_element() > 0.0,
        ]
    }

    fn lobe_delta(&self) -> [bool; N_LOBES] {
        [
            self.coat_layer.ggx.is_delta(),
            self.metal.is_delta(),
            self.glass.is_delta(),
            self.spec.ggx.is_delta(),
            false,
        ]
    }

    pub fn has_smooth(&self) -> bool {
        let a = self.lobe_active();
        let d = self.lobe_delta();
        (0..N_LOBES).any(|i| a[i] && !d[i])
    }

    pub fn is_black(&self) -> bool {
        !self.lobe_active().iter().any(|&a| a)
    }

    /// Reflectance (+ tinted transmittance) at normal incidence.
    pub fn albedo(&self) -> Rgb {
        let w = self.weights(Vec3::Z);
        Rgb::splat(w[COAT] * self.coat_layer.albedo(Vec3::Z))
            + w[METAL] * self.metal.albedo()
            + w[GLASS] * self.glass.albedo()
            + Rgb::splat(w[SPEC] * self.spec.albedo(Vec3::Z))
            + w[DIFFUSE] * self.base
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3, mode: Transport) -> Rgb {
        let view = if mode == Transport::Radiance { wo } else { wi };
        self.eval_with(&self.weights(view), wo, wi, mode)
    }

    /// [`Self::eval`] with the layer weights at the view direction given.
    fn eval_with(&self, w: &[f32; N_LOBES], wo: Vec3, wi: Vec3, mode: Transport) -> Rgb {
        let d = self.lobe_delta();
        let mut f = Rgb::ZERO;
        if w[GLASS] > 0.0 && !d[GLASS] {
            f += w[GLASS] * self.glass.eval(wo, wi, mode);
        }
        if wo.z * wi.z > 0.0 {
            let (wo, wi) = flip_to(wo, wi);
            if w[COAT] > 0.0 && !d[COAT] {
                f += Rgb::splat(w[COAT] * self.coat_layer.eval(wo, wi));
            }
            if w[METAL] > 0.0 && !d[METAL] {
                f += w[METAL] * self.metal.eval(wo, wi);
            }
            if w[SPEC] > 0.0 && !d[SPEC] {
                f += Rgb::splat(w[SPEC] * self.spec.eval(wo, wi));
            }
            if w[DIFFUSE] > 0.0 {
                f += self.base * (w[DIFFUSE] * FRAC_1_PI);
            }
        }
        f
    }

    /// `(eval(wo, wi, mode), pdf(wo, wi), pdf(wi, wo))` in one pass, bit for bit the three
    /// calls' values: the layerings at wo and wi and each microfacet lobe's half vector,
    /// D and Λ are computed once (a bidirectional connection reads all three).
    pub fn eval_pdf(&self, wo: Vec3, wi: Vec3, mode: Transport) -> (Rgb, f32, f32) {
        let (lo, li) = (self.layering(wo), self.layering(wi));
        let w = if mode == Transport::Radiance {
            lo.w
        } else {
            li.w
        };
        let none = [0.0f32; N_LOBES];
        let po = self.probabilities_with(wo, &lo).unwrap_or(none);
        let pi = self.probabilities_with(wi, &li).unwrap_or(none);
        let d = self.lobe_delta();
        let (mut f, mut pf, mut pr) = (Rgb::ZERO, 0.0f32, 0.0f32);
        if !d[GLASS] {
            if w[GLASS] > 0.0 {
                f += w[GLASS] * self.glass.eval(wo, wi, mode);
            }
            if po[GLASS] > 0.0 {
                pf += po[GLASS] * self.glass.pdf(wo, wi);
            }
            if pi[GLASS] > 0.0 {
                pr += pi[GLASS] * self.glass.pdf(wi, wo);
            }
        }
        if wo.z * wi.z > 0.0 {
            // both sides flip alike (wo and wi are on the same side)
            let (wo, wi) = flip_to(wo, wi);
            // one lobe's (f, pdf, reverse pdf), added where its weight / probabilities are
            let mut add = |lobe: usize, (fl, pl, plr): (Rgb, f32, f32)| {
                if w[lobe] > 0.0 {
                    f += w[lobe] * fl;
                }
                if po[lobe] > 0.0 {
                    pf += po[lobe] * pl;
                }
                if pi[lobe] > 0.0 {
                    pr += pi[lobe] * plr;
                }
            };
            let used =
                |lobe: usize| !d[lobe] && (w[lobe] > 0.0 || po[lobe] > 0.0 || pi[lobe] > 0.0);
            if used(COAT) {
                add(COAT, self.coat_layer.eval_pdf(wo, wi));
            }
            if used(METAL) {
                add(METAL, self.metal.eval_pdf(wo, wi));
            }
            if used(SPEC) {
                add(SPEC, self.spec.eval_pdf(wo, wi));
            }
            if w[DIFFUSE] > 0.0 {
                f += self.base * (w[DIFFUSE] * FRAC_1_PI);
            }
            if po[DIFFUSE] > 0.0 {
                pf += po[DIFFUSE] * wi.z * FRAC_1_PI;
            }
            if pi[DIFFUSE] > 0.0 {
                pr += pi[DIFFUSE] * wo.z * FRAC_1_PI;
            }
        }
        (f, pf, pr)
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        let Some(p) = self.probabilities(wo) else {
            return 0.0;
        };
        self.pdf_with(&p, wo, wi)
    }

    fn pdf_with(&self, p: &[f32; N_LOBES], wo: Vec3, wi: Vec3) -> f32 {
        let d = self.lobe_delta();
        let mut pdf = 0.0;
        if p[GLASS] > 0.0 && !d[GLASS] {
            pdf += p[GLASS] * self.glass.pdf(wo, wi);
        }
        if wo.z * wi.z > 0.0 {
            let (wo, wi) = flip_to(wo, wi);
            if p[COAT] > 0.0 && !d[COAT] {
                pdf += p[COAT] * self.coat_layer.pdf(wo, wi);
            }
            if p[METAL] > 0.0 && !d[METAL] {
                pdf += p[METAL] * self.metal.pdf(wo, wi);
            }
            if p[SPEC] > 0.0 && !d[SPEC] {
                pdf += p[SPEC] * self.spec.pdf(wo, wi);
            }
            if p[DIFFUSE] > 0.0 {
                pdf += p[DIFFUSE] * wi.z * FRAC_1_PI;
            }
        }
        pdf
    }

    /// Returns (wi, f, pdf, delta, eta crossed).
    /// Whether lobe sample `uc` picks the diffuse lobe (as [`Principled::sample`] does).
    pub fn picks_diffuse(&self, wo: Vec3, uc: f32) -> bool {
        self.probabilities(wo)
            .and_then(|p| pick_lobe(&p, uc))
            .is_some_and(|(lobe, _)| lobe == DIFFUSE)
    }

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
        let l = self.layering(wo);
        let p = self.probabilities_with(wo, &l)?;
        let (lobe, lo) = pick_lobe(&p, uc)?;
        let uc2 = ((uc - lo) / p[lobe]).clamp(0.0, 1.0 - f32::EPSILON / 2.0);
        let sign = wo.z.signum();
        let wo_u = Vec3::new(wo.x, wo.y, wo.z.abs());
        let up = |w: Vec3| Vec3::new(w.x, w.y, w.z * sign);
        let delta_result = |wi: Vec3, f_lobe: Rgb, pdf_lobe: f32, eta: f32| {
            let view = if mode == Transport::Radiance { wo } else { wi };
            let w = self.weights(view)[lobe];
            Some((wi, f_lobe * w, pdf_lobe * p[lobe], true, eta))
        };
        let wi = match lobe {
            COAT | SPEC => {
                let layer = if lobe == COAT {
                    &self.coat_layer
                } else {
                    &self.spec
                };
                if layer.ggx.is_delta() {
                    let wi = Vec3::new(-wo.x, -wo.y, wo.z);
                    let f = layer.fresnel(wo_u.z) / wo_u.z;
                    return delta_result(wi, Rgb::splat(f), 1.0, 1.0);
                }
                up(layer.ggx.sample_reflection(wo_u, u)?.0)
            }
            METAL => {
                let (wi, f, pdf, delta) = self.metal.sample(wo, uc2, u)?;
                if delta {
                    return delta_result(wi, f, pdf, 1.0);
                }
                wi
            }
            GLASS => {
                let (wi, f, pdf, delta, eta) = self.glass.sample(wo, uc2, u, mode)?;
                if delta {
                    return delta_result(wi, f, pdf, eta);
                }
                wi
            }
            _ => up(warp::cosine_hemisphere(u)),
        };
        if wi.z == 0.0 {
            return None;
        }
        let pdf = self.pdf_with(&p, wo, wi);
        if pdf <= 0.0 || !pdf.is_finite() {
            return None;
        }
        let eta = if wi.z * wo.z < 0.0 {
            self.glass.etap(wo)
        } else {
            1.0
        };
        let w = if mode == Transport::Radiance {
            l.w
        } else {
            self.weights(wi)
        };
        Some((wi, self.eval_with(&w, wo, wi, mode), pdf, false, eta))
    }
}
