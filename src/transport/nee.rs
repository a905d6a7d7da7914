//! Next-event estimation: one light chosen by power, one point on it, one
//! shadow ray; MIS-weighted against BSDF sampling, or at full weight for
//! methods that never hit that light by BSDF sampling.

use super::emission::{emitted_radiance, escaped_radiance};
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
        let f = self.f;
        let fd = if crossed {
            Rgb::ZERO
        } else {
            x.bsdf.diffuse_albedo(x.wo) * std::f32::consts::FRAC_1_PI
        };
        let share = Rgb::from_array([0, 1, 2].map(|c| {
            if f[c] > 0.0 {
                (fd[c] / f[c]).clamp(0.0, 1.0)
            } else {
                0.0
            }
        }));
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
    (ul, u): (f32, Vec2),
    mis: bool,
    stats: &mut Stats,
) -> Option<Direct> {
    let (si, bsdf, wo) = (x.si, x.bsdf, x.wo);
    let (li, pmf) = scene.lights.choose(ul)?;
    let light = &scene.lights.lights[li as usize];
    let ls = light.sample_li(si.p, u)?;
    if !(ls.pdf > 0.0) || !(ls.li.max_element() > 0.0) {
        return None;
    }
    let wi = x.frame.to_local(ls.wi);
    if !same_side(si.ng, ls.wi, wi.z) {
        return None;
    }
    let opts = &scene.lights.options[li as usize];
    if scene.lights.has_options && !opts.lights(scatter_kind(bsdf, wo, wi, false), x.bounces) {
        return None;
    }
    let f_wi = bsdf.eval(wo, wi);
    let f = f_wi * wi.z.abs();
    if !(f.max_element() > 0.0) {
        return None;
    }
    let origin = si.spawn(ls.wi);
    stats.rays += 1;
    let blocked = if ls.infinite {
        scene.occluded_dir(origin, ls.wi, f32::INFINITY, Some(li))
    } else {
        let target = if ls.n == Vec3::ZERO {
            ls.target
        } else {
            let side = if ls.n.dot(ls.wi) < 0.0 { ls.n } else { -ls.n };
            offset_ray_origin(ls.target, side)
        };
        scene.occluded_to(origin, target, Some(li))
    };
    if blocked {
        return None;
    }
    let light_pdf = pmf * ls.pdf;
    let li_value = ls.li * scene.lights.falloff(li, si.p);
    let w = if ls.delta || !mis || !opts.mis {
        1.0
    } else {
        power_heuristic(light_pdf, bsdf.pdf(wo, wi))
    };
    Some(Direct {
        value: f * li_value * (w / light_pdf),
        wi,
        infinite: ls.infinite,
        f: f_wi,
    })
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
    let x = ShadingPoint::new(si, bsdf, -wo_world);
    if !same_side(si.ng, wo_world, x.wo.z) {
        return Rgb::ZERO;
    }
    direct_light_with(scene, &x, u, false, stats)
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
    let si = x.si;
    sampler.set_dimension(dim + dims::LIGHT_CHOICE);
    let with_bsdf = !scene.lights.infinite.is_empty();
    let mut l = direct_light(scene, x, with_bsdf, sampler, stats);
    if !with_bsdf {
        return l;
    }
    sampler.set_dimension(dim + dims::LOBE);
    let uc = sampler.next_1d();
    let u = sampler.next_2d();
    let Some(s) = sample_bsdf(x, uc, u, Transport::Radiance) else {
        return l;
    };
    let o = si.spawn(s.wi);
    stats.rays += 1;
    let prev = Some((si.p, s.bs.pdf, s.bs.delta));
    l += s.weight
        * match scene.intersect(
            o,
            s.wi,
            f32::INFINITY,
            scatter_kind(x.bsdf, x.wo, s.bs.wi, s.bs.delta),
        ) {
            None => escaped_radiance(scene, o, s.wi, prev),
            Some(h) => emitted_radiance(scene, &h, s.wi, prev),
        };
    l
}
