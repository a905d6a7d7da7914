//! The one path tracer of `ic`, for camera paths and hemisphere rays: what
//! happens at a diffuse (Lambert) surface is the caller's choice; at other
//! surfaces it traces on like `pt` (next-event estimation + BSDF sampling,
//! MIS, Russian roulette).

use super::query::{Query, pixel_footprint};
use crate::bsdf::{Bsdf, Frame};
use crate::integrators::Stats;
use crate::integrators::pt::{PathState, direct_light, emitted_radiance, escaped_radiance};
use crate::render::scene::RenderScene;
use crate::sampling::Sampler;
use crate::sampling::warp::power_heuristic;
use crate::{Rgb, film::PixelSample};
use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

/// Sampler dimensions per bounce: light choice (1), light point (2), lobe
/// (1), direction (2), roulette (1) — as `pt`.
pub const DIMS_PER_BOUNCE: u32 = 7;

/// What the walk does on reaching a diffuse surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AtDiffuse {
    /// Direct light there, then stop and hand the point to a cache.
    Gather,
    /// Trace on (path tracing).
    Continue,
    /// Direct light at the first surface, whatever it is, then stop.
    DirectOnly,
}

/// Path length limits (`pt`'s convention: max_depth −1 unbounded).
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    pub max_depth: i64,
    pub rr_depth: i64,
}

/// A diffuse point whose irradiance the path still needs: it contributes
/// `weight · E(query)`.
#[derive(Clone, Copy, Debug)]
pub struct Endpoint {
    pub query: Query,
    pub weight: Rgb,
}

#[derive(Clone, Copy, Debug)]
pub struct Traced {
    pub l: Rgb,
    pub end: Option<Endpoint>,
    /// Distance to the first hit (∞ if the ray escaped).
    pub first_dist: f32,
}

/// Direct light at a surface where the walk stops: next-event estimation
/// and one BSDF-sampled ray that counts only the emission it hits, combined
/// by MIS (power heuristic) as in `pt` — light sampling alone is noisy for
/// large dim emitters seen through small openings (a sky through a window).
/// Only in scenes with lights at infinity; elsewhere NEE alone, full weight.
/// Dimensions: `dim` .. `dim + 6` (`pt`'s per-bounce layout).
#[allow(clippy::too_many_arguments)]
pub fn direct_mis(
    scene: &RenderScene,
    si: &crate::render::scene::Interaction,
    bsdf: &Bsdf,
    frame: &Frame,
    wo: Vec3,
    sampler: &mut Sampler,
    dim: u32,
    stats: &mut Stats,
) -> Rgb {
    let lights = &scene.lights;
    sampler.set_dimension(dim);
    // Without lights at infinity light sampling alone does well (the
    // project's rule: model only what the scene needs): no second ray.
    let with_bsdf = !lights.infinite.is_empty();
    let mut l = direct_light(scene, si, bsdf, frame, wo, with_bsdf, sampler, stats);
    if !with_bsdf {
        return l;
    }
    sampler.set_dimension(dim + 3);
    let uc = sampler.next_1d();
    let Some(bs) = bsdf.sample(wo, uc, sampler.next_2d()) else {
        return l;
    };
    let wi = frame.to_world(bs.wi);
    if wi.dot(si.ng) * bs.wi.z <= 0.0 || bs.pdf <= 0.0 {
        return l;
    }
    let beta = bs.f * (bs.wi.z.abs() / bs.pdf);
    let o = si.spawn(wi);
    stats.rays += 1;
    let mis = |light_pdf: f32| {
        if bs.delta {
            1.0
        } else {
            power_heuristic(bs.pdf, light_pdf)
        }
    };
    match scene.intersect(o, wi, f32::INFINITY) {
        None => {
            for &e in &lights.infinite {
                let light = &lights.lights[e as usize];
                let le = light.le(Vec3::ZERO, -wi);
                if le.max_element() > 0.0 {
                    let w = mis(lights.pmf(e) * light.pdf_li(o, wi, Vec3::ZERO, Vec3::ZERO, 0.0));
                    l += beta * le * w;
                }
            }
        }
        Some(h) => {
            if let Some(li) = h.light {
                let light = &lights.lights[li as usize];
                let le = light.le(h.ng, -wi);
                if le.max_element() > 0.0 {
                    let w = mis(lights.pmf(li) * light.pdf_li(si.p, wi, h.p, h.ng, h.t));
                    l += beta * le * w;
                }
            }
        }
    }
    l
}

/// Trace from (o, d). `count_first` counts emission at the first hit (and
/// from lights at infinity if the ray escapes): true for camera rays, false
/// for hemisphere rays (emission is direct light, added by the caller's
/// next-event estimation). `id` becomes the endpoint query's id.
#[allow(clippy::too_many_arguments)]
pub fn trace(
    scene: &RenderScene,
    o: Vec3,
    d: Vec3,
    count_first: bool,
    policy: AtDiffuse,
    lim: Limits,
    sampler: &mut Sampler,
    dim0: u32,
    id: u64,
    stats: &mut Stats,
    mut aov: Option<&mut PixelSample>,
) -> Traced {
    let lights = &scene.lights;
    let mut l = Rgb::ZERO;
    let mut path = PathState::new(o, d);
    let mut first_dist = f32::INFINITY;
    loop {
        stats.rays += 1;
        let counts = path.depth > 0 || count_first;
        let Some(si) = scene.intersect(path.o, path.d, f32::INFINITY) else {
            if counts {
                l += path.beta * escaped_radiance(scene, path.o, path.d, path.prev);
            }
            break;
        };
        if path.depth == 0 {
            first_dist = si.t;
            if let Some(a) = aov.as_deref_mut() {
                a.depth = Some(si.t);
                a.normal = si.ns;
                a.albedo = scene.bsdf(&si).map_or(Vec3::ZERO, |b| b.albedo());
            }
        }
        if counts {
            l += path.beta * emitted_radiance(scene, &si, path.d, path.prev);
        }
        let Some(bsdf) = scene.bsdf(&si) else { break };
        if lim.max_depth >= 0 && path.depth + 1 >= lim.max_depth {
            break;
        }
        if bsdf.is_black() {
            break;
        }
        sampler.set_dimension(dim0 + DIMS_PER_BOUNCE * path.depth.min(1 << 20) as u32);
        let frame = Frame::from_normal(si.ns);
        let wo = frame.to_local(-path.d);
        let diffuse = matches!(bsdf, Bsdf::Lambert { .. });
        let dim = dim0 + DIMS_PER_BOUNCE * path.depth.min(1 << 20) as u32;
        match policy {
            AtDiffuse::DirectOnly => {
                if bsdf.has_smooth() && !lights.is_empty() {
                    l += path.beta * direct_mis(scene, &si, &bsdf, &frame, wo, sampler, dim, stats);
                }
                break;
            }
            AtDiffuse::Gather if diffuse => {
                if !lights.is_empty() {
                    l += path.beta * direct_mis(scene, &si, &bsdf, &frame, wo, sampler, dim, stats);
                }
                let fp = pixel_footprint(&scene.camera, si.p);
                return Traced {
                    l,
                    end: Some(Endpoint {
                        query: Query::new(si, path.d, fp, id),
                        weight: path.beta * bsdf.albedo() * FRAC_1_PI,
                    }),
                    first_dist,
                };
            }
            _ => {}
        }
        if bsdf.has_smooth() && !lights.is_empty() {
            l += path.beta * direct_light(scene, &si, &bsdf, &frame, wo, true, sampler, stats);
        }
        sampler.set_dimension(dim0 + DIMS_PER_BOUNCE * path.depth.min(1 << 20) as u32 + 3);
        if !path.scatter(&si, &bsdf, &frame, wo, lim.rr_depth, sampler) {
            break;
        }
    }
    Traced {
        l,
        end: None,
        first_dist,
    }
}
