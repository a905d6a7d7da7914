//! Next-event estimation: one light chosen by power, one point on it, one
//! shadow ray; MIS-weighted against BSDF sampling, or at full weight for
//! methods that never hit that light by BSDF sampling.

use super::emission::{Prev, emitted_radiance, escaped_radiance};
use super::ray_kind::scatter_kind;
use super::scatter::{same_side, sample_bsdf};
use super::shading::ShadingPoint;
use super::stats::Stats;
use crate::bsdf::{Bsdf, Lobe, Transport};
use crate::geometry::offset_ray_origin;
use crate::sampling::Sampler;
use crate::sampling::warp::power_heuristic;
use crate::world::{Interaction, RenderScene};
use crate::{Rgb, sampling::dims};
use glam::{Vec2, Vec3};

/// Next-event estimation at `x` with the light choice and light point drawn from `sampler`
/// at its current dimension; MIS-weighted against BSDF sampling when `mis`.
pub fn direct_light(
    scene: &RenderScene,
    x: &ShadingPoint,
    mis: bool,
    sampler: &mut impl Sampler,
    stats: &mut Stats,
) -> Rgb {
    direct_light_from(scene, x, mis, sampler, stats).map_or(Rgb::ZERO, |d| d.value)
}

/// [`direct_light`], also saying where the light came from (for light passes).
pub fn direct_light_from(
    scene: &RenderScene,
    x: &ShadingPoint,
    mis: bool,
    sampler: &mut impl Sampler,
    stats: &mut Stats,
) -> Option<Direct> {
    let ul = sampler.next_1d();
    let u = sampler.next_2d();
    direct_light_sample(scene, x, (ul, u), mis, stats)
}

/// [`direct_light`] with its light-choice and light-point samples `(ul, u)` given: the one
/// next-event estimator of every method.
pub fn direct_light_with(
    scene: &RenderScene,
    x: &ShadingPoint,
    u: (f32, Vec2),
    mis: bool,
    stats: &mut Stats,
) -> Rgb {
    direct_light_sample(scene, x, u, mis, stats).map_or(Rgb::ZERO, |d| d.value)
}

/// A next-event estimate and where it came from (for light passes).
#[derive(Clone, Copy, Debug)]
pub struct Direct {
    pub value: Rgb,
    /// The direction to the light, local to the shading frame.
    pub wi: Vec3,
    /// The light is at infinity (the environment, the sun).
    pub infinite: bool,
    /// The BSDF toward the light, f(wo, wi).
    pub f: Rgb,
}

impl Direct {
    /// The estimate split by the lobes that reflect it at `x` (the one it came through):
    /// (diffuse part, the rest: glossy), each with the lobe, and whether the light is across
    /// the surface (transmission).
    pub fn split(&self, x: &ShadingPoint) -> [(Lobe, bool, Rgb); 2] {
        let crossed = x.wo.z * self.wi.z < 0.0;
        let share = if crossed {
            Rgb::ZERO
        } else {
            x.bsdf.diffuse_share(x.wo, self.f)
        };
        let d = self.value * share;
        [
            (Lobe::Diffuse, crossed, d),
            (Lobe::Glossy, crossed, self.value - d),
        ]
    }
}

/// [`direct_light_with`], also saying where the light came from; None when it gives nothing.
pub fn direct_light_sample(
    scene: &RenderScene,
    x: &ShadingPoint,
    u: (f32, Vec2),
    mis: bool,
    stats: &mut Stats,
) -> Option<Direct> {
    let (bsdf, wo) = (x.bsdf, x.wo);
    let s = toward_light(scene, x, u)?;
    if !s.lights(scene, x, bsdf) {
        return None;
    }
    let wi = s.wi;
    let f_wi = bsdf.eval(wo, wi);
    let f = f_wi * wi.z.abs();
    if !(f.max_element() > 0.0) || !s.unoccluded(scene, x, stats) {
        return None;
    }
    let w = if s.may_mis && mis {
        power_heuristic(s.pdf, bsdf.pdf(wo, wi))
    } else {
        1.0
    };
    Some(Direct {
        value: f * s.li * (w / s.pdf),
        wi,
        infinite: s.ls.infinite,
        f: f_wi,
    })
}

/// Next-event estimation at `x` (its BSDF the whole one) for the two parts of that BSDF
/// that a method estimates apart — its Lambertian part `diffuse` (MIS-weighted against
/// sampling it when `mis_diffuse`, else at full weight) and the rest `rest` (MIS-weighted
/// against sampling the rest) — with one light sample and one shadow ray for both:
/// irradiance caching's diffuse vertices, whose rest traces on.
pub fn direct_light_split(
    scene: &RenderScene,
    x: &ShadingPoint,
    (diffuse, mis_diffuse): (&Bsdf, bool),
    rest: &Bsdf,
    sampler: &mut impl Sampler,
    stats: &mut Stats,
) -> SplitDirect {
    let ul = sampler.next_1d();
    let u = sampler.next_2d();
    let wo = x.wo;
    let none = SplitDirect {
        total: Rgb::ZERO,
        diffuse: Rgb::ZERO,
        wi: Vec3::Z,
        infinite: false,
    };
    let Some(s) = toward_light(scene, x, (ul, u)) else {
        return none;
    };
    let wi = s.wi;
    let part = |b: &Bsdf| {
        if s.lights(scene, x, b) {
            b.eval(wo, wi)
        } else {
            Rgb::ZERO
        }
    };
    let (fd, fr) = (part(diffuse), part(rest));
    if !((fd + fr).max_element() > 0.0) || !s.unoccluded(scene, x, stats) {
        return none;
    }
    let weight = |b: &Bsdf, mis: bool| {
        if s.may_mis && mis {
            power_heuristic(s.pdf, b.pdf(wo, wi))
        } else {
            1.0
        }
    };
    let fd = fd * weight(diffuse, mis_diffuse);
    let f = fd + fr * weight(rest, true);
    SplitDirect {
        total: f * wi.z.abs() * s.li / s.pdf,
        diffuse: fd * wi.z.abs() * s.li / s.pdf,
        wi,
        infinite: s.ls.infinite,
    }
}

/// [`direct_light_split`]'s estimate: both parts' sum and the diffuse part's share of it
/// (light passes), with the direction to the light (local) and whether it is at infinity.
#[derive(Clone, Copy, Debug)]
pub struct SplitDirect {
    pub total: Rgb,
    pub diffuse: Rgb,
    pub wi: Vec3,
    pub infinite: bool,
}

/// A point on a light chosen for `x`, before its shadow ray.
struct TowardLight {
    li_index: u32,
    ls: crate::lights::LightSample,
    /// Direction to it in `x`'s shading frame.
    wi: Vec3,
    /// Probability density of choosing the light and the point (solid angle).
    pdf: f32,
    /// Radiance arriving from it (with the light's falloff).
    li: Rgb,
    /// The light may be MIS-weighted against BSDF sampling (not a delta light, and MIS on).
    may_mis: bool,
}

/// Choose a light with `ul` (by power and by where `x` is: [`crate::lights::LightSet::choose_at`]), a point on it with `u`, for `x`; None when it cannot
/// light `x` (no light, zero pdf or radiance, the far side of the surface, the light's
/// ray visibility is checked apart, [`TowardLight::lights`]).
fn toward_light(
    scene: &RenderScene,
    x: &ShadingPoint,
    (ul, u): (f32, Vec2),
) -> Option<TowardLight> {
    let si = x.si;
    let (li, pmf) = scene.lights.choose_at(si.p, si.ng, ul)?;
    let ls = scene.sample_light_li(li, si.p, u)?;
    if !(ls.pdf > 0.0) || !(ls.li.max_element() > 0.0) {
        return None;
    }
    let wi = x.frame.to_local(ls.wi);
    if !same_side(si.ng, ls.wi, wi.z) {
        return None;
    }
    let opts = &scene.lights.options[li as usize];
    Some(TowardLight {
        li_index: li,
        pdf: pmf * ls.pdf,
        li: ls.li * scene.lights.falloff(li, si.p),
        may_mis: !ls.delta && opts.mis,
        wi,
        ls,
    })
}

impl TowardLight {
    /// The light's ray visibility lets it light `x` through `bsdf` (the kind of scattering
    /// toward it, the bounces so far).
    fn lights(&self, scene: &RenderScene, x: &ShadingPoint, bsdf: &Bsdf) -> bool {
        !scene.lights.has_options
            || scene.lights.options[self.li_index as usize]
                .lights(scatter_kind(bsdf, x.wo, self.wi, false), x.bounces)
    }

    /// Trace the shadow ray from `x` (counted in `stats`): true when nothing blocks it.
    fn unoccluded(&self, scene: &RenderScene, x: &ShadingPoint, stats: &mut Stats) -> bool {
        let ls = &self.ls;
        let li = Some(self.li_index);
        let origin = x.si.spawn(ls.wi);
        stats.rays += 1;
        let blocked = if ls.infinite {
            scene.occluded_dir(origin, ls.wi, f32::INFINITY, li)
        } else {
            let target = if ls.n == Vec3::ZERO {
                ls.target
            } else {
                let side = if ls.n.dot(ls.wi) < 0.0 { ls.n } else { -ls.n };
                offset_ray_origin(ls.target, side)
            };
            scene.occluded_to(origin, target, li)
        };
        !blocked
    }
}

/// Direct light at full weight toward a viewer in world direction `wo_world` (light
/// sampling only: every light type, delta lights included, and emitters met later by the
/// path must not be counted again) — photon methods' visible points. Nothing when the
/// viewer fails the side test.
pub fn direct_light_unweighted(
    scene: &RenderScene,
    si: &Interaction,
    bsdf: &Bsdf,
    wo_world: Vec3,
    u: (f32, Vec2),
    stats: &mut Stats,
) -> Rgb {
    direct_light_unweighted_from(scene, si, bsdf, wo_world, u, stats).map_or(Rgb::ZERO, |d| d.value)
}

/// [`direct_light_unweighted`], also saying where the light came from (light passes).
pub fn direct_light_unweighted_from(
    scene: &RenderScene,
    si: &Interaction,
    bsdf: &Bsdf,
    wo_world: Vec3,
    u: (f32, Vec2),
    stats: &mut Stats,
) -> Option<Direct> {
    let x = ShadingPoint::new(si, bsdf, -wo_world);
    if !same_side(si.ng, wo_world, x.wo.z) {
        return None;
    }
    direct_light_sample(scene, &x, u, false, stats)
}

/// Direct light at a vertex where the path stops (irradiance caching's diffuse endpoints):
/// next-event estimation and one BSDF-sampled ray that counts only the emission it finds,
/// combined by MIS — light sampling alone is noisy for large dim emitters seen through small
/// openings (a sky through a window). Only in scenes with lights at infinity; elsewhere NEE
/// alone at full weight (model only what the scene needs). The sampler block at `dim` is a
/// camera-path bounce's ([`dims::BOUNCE`]).
pub fn direct_light_at_end(
    scene: &RenderScene,
    x: &ShadingPoint,
    (sampler, dim): (&mut impl Sampler, u32),
    stats: &mut Stats,
) -> Rgb {
    sampler.set_dimension(dim + dims::LIGHT_CHOICE);
    let with_bsdf = !scene.lights.infinite.is_empty();
    let l = direct_light(scene, x, with_bsdf, sampler, stats);
    if !with_bsdf {
        return l;
    }
    l + emission_by_bsdf_ray(scene, x, (sampler, dim), stats)
}

/// The second half of [`direct_light_at_end`]: one BSDF-sampled ray (the lobe dimensions
/// of the bounce block at `dim`) that counts only the emission it finds, MIS-weighted
/// against next-event estimation.
pub fn emission_by_bsdf_ray(
    scene: &RenderScene,
    x: &ShadingPoint,
    (sampler, dim): (&mut impl Sampler, u32),
    stats: &mut Stats,
) -> Rgb {
    let si = x.si;
    sampler.set_dimension(dim + dims::LOBE);
    let uc = sampler.next_1d();
    let u = sampler.next_2d();
    let Some(s) = sample_bsdf(x, uc, u, Transport::Radiance) else {
        return Rgb::ZERO;
    };
    let o = si.spawn(s.wi);
    stats.rays += 1;
    let prev = Some(Prev {
        p: si.p,
        n: si.ng,
        pdf: s.bs.pdf,
        delta: s.bs.delta,
    });
    s.weight
        * match scene.intersect(
            o,
            s.wi,
            f32::INFINITY,
            scatter_kind(x.bsdf, x.wo, s.bs.wi, s.bs.delta),
        ) {
            None => escaped_radiance(scene, o, s.wi, prev),
            Some(h) => emitted_radiance(scene, &h, s.wi, prev),
        }
}
