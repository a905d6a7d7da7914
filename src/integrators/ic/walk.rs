//! The one path tracer of `ic`, for camera paths and hemisphere rays: what
//! happens at a diffuse (Lambert) surface is the caller's choice; at other
//! surfaces it traces on like `pt` (next-event estimation + BSDF sampling,
//! MIS, Russian roulette).

use crate::bsdf::Bsdf;
use crate::cache::Query;
use crate::sampling::{Sampler, dims};
use crate::transport::{
    PathState, Stats, aov, direct_light, direct_light_at_end, escaped_radiance,
};
use crate::world::RenderScene;
use crate::{Rgb, film::PixelSample};
use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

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

/// How a walk runs: the scene, whether emission at the first hit counts (true for camera
/// rays; false for hemisphere rays, whose emission is direct light that the caller's
/// next-event estimation adds), what happens at diffuse surfaces, and the length limits.
#[derive(Clone, Copy)]
pub struct Walk<'a> {
    pub scene: &'a RenderScene<'a>,
    pub count_first: bool,
    pub policy: AtDiffuse,
    pub lim: Limits,
}

impl Walk<'_> {
    /// Trace from `ray` = (o, d), the bounces' dimensions from `dim0`; `id` becomes the
    /// endpoint query's id; `aov` receives the first hit's AOVs.
    pub fn trace(
        &self,
        ray: (Vec3, Vec3),
        (sampler, dim0): (&mut impl Sampler, u32),
        id: u64,
        stats: &mut Stats,
        aov: Option<&mut PixelSample>,
    ) -> Traced {
        trace(self, ray, sampler, dim0, id, stats, aov)
    }
}

fn trace(
    w: &Walk,
    (o, d): (Vec3, Vec3),
    sampler: &mut impl Sampler,
    dim0: u32,
    id: u64,
    stats: &mut Stats,
    mut aov: Option<&mut PixelSample>,
) -> Traced {
    let Walk {
        scene,
        count_first,
        policy,
        lim,
    } = *w;
    let lights = &scene.lights;
    let mut l = Rgb::ZERO;
    let mut path = PathState::new(o, d);
    let mut first_dist = f32::INFINITY;
    loop {
        stats.rays += 1;
        let counts = path.depth > 0 || count_first;
        let Some(si) = path.intersect(scene) else {
            if path.depth == 0
                && let Some(a) = aov.as_deref_mut()
            {
                aov::camera_miss(scene, a);
            }
            if counts {
                l += path.beta * escaped_radiance(scene, path.o, path.d, path.prev);
            }
            break;
        };
        if path.depth == 0 {
            first_dist = si.t;
            if let Some(a) = aov.as_deref_mut() {
                aov::first_hit(scene, &si, a);
            }
        }
        if counts {
            l += path.beta * path.emitted(scene, &si);
        }
        let Some(bsdf) = scene.bsdf(&si) else { break };
        if lim.max_depth >= 0 && path.depth + 1 >= lim.max_depth {
            break;
        }
        if bsdf.is_black() {
            break;
        }
        let dim = dims::bounce(dim0, path.depth);
        sampler.set_dimension(dim + dims::LIGHT_CHOICE);
        let x = path.shading_point(&si, &bsdf);
        let diffuse = matches!(bsdf, Bsdf::Lambert { .. });
        match policy {
            AtDiffuse::DirectOnly => {
                if bsdf.has_smooth() && !lights.is_empty() {
                    l += path.beta * direct_light_at_end(scene, &x, (&mut *sampler, dim), stats);
                }
                break;
            }
            AtDiffuse::Gather if diffuse => {
                if !lights.is_empty() {
                    l += path.beta * direct_light_at_end(scene, &x, (&mut *sampler, dim), stats);
                }
                let fp = scene.camera.pixel_footprint(si.p.length());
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
            l += path.beta * direct_light(scene, &x, true, sampler, stats);
        }
        sampler.set_dimension(dim + dims::LOBE);
        if !path.scatter(&x, lim.rr_depth, sampler) {
            break;
        }
    }
    Traced {
        l,
        end: None,
        first_dist,
    }
}
