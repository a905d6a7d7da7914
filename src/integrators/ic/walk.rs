//! The one path tracer of `ic`, for camera paths and hemisphere rays. At a
//! surface with a Lambertian lobe (any material: Lambert, Principled's
//! diffuse layer) the caller's policy decides what its *diffuse part* does —
//! with [`AtDiffuse::Gather`] it takes direct light there and becomes an
//! [`Endpoint`] (ρ_d(ωo)/π · E from a cache), while the rest of the BSDF
//! (specular layer, metal, glass, coat) traces on like `pt` (next-event
//! estimation + BSDF sampling, MIS, Russian roulette). So a path can end in
//! several endpoints: one per diffuse-lobe vertex it passes, up to
//! [`MAX_ENDPOINTS`].
//!
//! A diffuse-lobe vertex reached through a glossy chain smoother than
//! `Walk::cache_roughness` (the smallest roughness of the glossy bounces on
//! the way; delta bounces keep the pixel's footprint and do not count) does
//! not read the cache: the path traces on with the whole BSDF from there, as
//! `pt`. A sharp reflection would show the cache's interpolation; a rough one
//! blurs it.

use crate::bsdf::Bsdf;
use crate::bsdf::Lobe;
use crate::cache::{Cache, Query};
use crate::film::passes::PassSample;
use crate::lpe::path::first_surface_colors;
use crate::lpe::{PassSet, Symbol};
use crate::sampling::hash::mix64;
use crate::sampling::{Sampler, dims};
use crate::transport::passes::{CameraPasses, PassMask, add_masked, direct_light_passes};
use crate::transport::{
    PathState, Stats, aov, direct_light_at_end, direct_light_split, emission_by_bsdf_ray,
    escaped_radiance,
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

/// Most endpoints of one path; later diffuse-lobe vertices path trace.
pub const MAX_ENDPOINTS: usize = 4;

/// A diffuse point whose irradiance the path still needs: it contributes
/// `weight · E(query)`.
#[derive(Clone, Copy, Debug)]
pub struct Endpoint {
    pub query: Query,
    pub weight: Rgb,
    /// The light passes its irradiance belongs to (nothing without passes): the path to it,
    /// its diffuse lobe and (the cache holds indirect light) one diffuse vertex more.
    pub passes: PassMask,
}

#[derive(Clone, Copy, Debug)]
pub struct Traced {
    pub l: Rgb,
    /// The endpoints in path order (the first at most one per vertex).
    pub ends: [Option<Endpoint>; MAX_ENDPOINTS],
    /// Distance to the first hit (∞ if the ray escaped).
    pub first_dist: f32,
    /// Diffuse-lobe vertices path traced because the chain to them was too smooth.
    pub smooth_chain: u32,
    /// Later endpoints read from `Walk::cache` on the way, and those it missed (path traced).
    pub later_hits: u32,
    pub later_misses: u32,
}

impl Traced {
    pub fn endpoints(&self) -> impl Iterator<Item = &Endpoint> {
        self.ends.iter().flatten()
    }
}

/// What a camera walk fills besides its radiance: the first hit's AOVs, and the light
/// passes (the render's and the sample's) when they are asked.
#[derive(Default)]
pub struct WalkOut<'o, 's> {
    pub aov: Option<&'o mut PixelSample>,
    pub passes: Option<(&'s PassSet, &'o mut PassSample)>,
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
    /// Glossy chains at least this rough read the cache at the diffuse surface they reach.
    pub cache_roughness: f32,
    /// A filled cache to read a path's later endpoints from on the way (the render pass):
    /// a hit adds its value, a miss path traces on from there (a record for a point seen
    /// only through a glossy bounce is not worth its rays). None: every endpoint is returned.
    pub cache: Option<&'a Cache>,
    /// The walk starts with a record's hemisphere ray (a diffuse ray one bounce from the
    /// record's point, which Light Path's depths take as seen by the camera), not a camera ray.
    pub hemisphere: bool,
}

impl Walk<'_> {
    /// Trace from `ray` = (o, d), the bounces' dimensions from `dim0`; `id` becomes the
    /// endpoint query's id; `wo` receives the first hit's AOVs and the light passes.
    pub fn trace(
        &self,
        ray: (Vec3, Vec3),
        (sampler, dim0): (&mut impl Sampler, u32),
        id: u64,
        stats: &mut Stats,
        wo: WalkOut,
    ) -> Traced {
        trace(self, ray, sampler, dim0, id, stats, wo)
    }
}

fn trace(
    w: &Walk,
    (o, d): (Vec3, Vec3),
    sampler: &mut impl Sampler,
    dim0: u32,
    id: u64,
    stats: &mut Stats,
    WalkOut { mut aov, passes }: WalkOut,
) -> Traced {
    let Walk {
        scene,
        count_first,
        policy,
        lim,
        cache_roughness,
        cache,
        hemisphere,
    } = *w;
    let lights = &scene.lights;
    let mut out = Traced {
        l: Rgb::ZERO,
        ends: [None; MAX_ENDPOINTS],
        first_dist: f32::INFINITY,
        smooth_chain: 0,
        later_hits: 0,
        later_misses: 0,
    };
    let mut n_ends = 0usize;
    // the cache is read until the path traces a diffuse lobe itself
    let mut caching = policy == AtDiffuse::Gather;
    let mut chain_roughness = 1.0f32;
    let mut path = PathState::new(o, d);
    if hemisphere {
        path.kind = crate::scene::RayKind::Diffuse;
        path.bounces = path.bounces.after(path.kind, false);
    }
    let (mut lp, pout) = match passes {
        Some((set, out)) => (Some(CameraPasses::new(set)), Some(out)),
        None => (None, None),
    };
    // light that arrives from a cache: one diffuse vertex here, one (at least) beyond
    let cached = [
        Symbol::Reflect(Lobe::Diffuse),
        Symbol::Reflect(Lobe::Diffuse),
    ];
    let no_passes: PassMask = [(0, Rgb::ZERO); 2];
    let mut pout = pout;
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
                let e = path.beta * escaped_radiance(scene, path.o, path.d, path.prev);
                out.l += e;
                if let (Some(lp), Some(po)) = (&lp, pout.as_deref_mut()) {
                    lp.add(Symbol::Background, e, po);
                }
            }
            break;
        };
        if path.depth == 0 {
            out.first_dist = si.t;
            if let Some(a) = aov.as_deref_mut() {
                aov::first_hit(scene, &si, a);
            }
        }
        if counts {
            let e = path.beta * path.emitted(scene, &si);
            out.l += e;
            if let (Some(lp), Some(po)) = (&lp, pout.as_deref_mut()) {
                lp.add(Symbol::Light, e, po);
            }
        }
        let Some(mut bsdf) = scene.bsdf(&si) else {
            break;
        };
        if path.depth == 0
            && let Some(po) = pout.as_deref_mut()
        {
            first_surface_colors(&bsdf, path.shading_point(&si, &bsdf).wo, po);
        }
        if lim.max_depth >= 0 && path.depth + 1 >= lim.max_depth {
            break;
        }
        if bsdf.is_black() {
            break;
        }
        let dim = dims::bounce(dim0, path.depth);
        sampler.set_dimension(dim + dims::LIGHT_CHOICE);
        // the rest of a BSDF whose diffuse part read the cache had its direct light with it
        let mut rest_lit = false;
        if policy == AtDiffuse::DirectOnly {
            let x = path.shading_point(&si, &bsdf);
            if bsdf.has_smooth() && !lights.is_empty() {
                out.l += path.beta * direct_light_at_end(scene, &x, (&mut *sampler, dim), stats);
            }
            break;
        }
        if caching && bsdf.has_diffuse() {
            if chain_roughness < cache_roughness || n_ends == MAX_ENDPOINTS {
                // path trace from here on, the whole BSDF
                caching = false;
                out.smooth_chain += (chain_roughness < cache_roughness) as u32;
            } else {
                let rho = bsdf.diffuse_albedo(path.shading_point(&si, &bsdf).wo);
                let fp = scene.camera.pixel_footprint(si.p.length());
                let qid = if n_ends == 0 {
                    id
                } else {
                    mix64(id ^ n_ends as u64)
                };
                let end = Endpoint {
                    query: Query::new(si, path.d, fp, qid),
                    weight: path.beta * rho * FRAC_1_PI,
                    passes: match &lp {
                        Some(lp) => lp.mask_through(&cached, Symbol::Light),
                        None => no_passes,
                    },
                };
                // a later endpoint is read here, or path traced on a miss
                let read = match cache {
                    Some(c) if n_ends > 0 => match c.interpolate(end.query.si.p, end.query.n) {
                        Some(v) => {
                            out.later_hits += 1;
                            let v = end.weight * v.e;
                            if let Some(po) = pout.as_deref_mut() {
                                add_masked(&end.passes, v, po);
                            }
                            Some(v)
                        }
                        None => {
                            out.later_misses += 1;
                            None
                        }
                    },
                    _ => Some(Rgb::ZERO),
                };
                if let Some(v) = read {
                    // the diffuse part: direct light, then the cache
                    out.l += v;
                    let lambert = Bsdf::Lambert { albedo: rho };
                    let xd = path.shading_point(&si, &lambert);
                    if cache.is_none() || n_ends == 0 {
                        out.ends[n_ends] = Some(end);
                    }
                    n_ends += 1;
                    let diffuse_end = |lp: &Option<CameraPasses>, v: Rgb, po: Option<&mut _>| {
                        if let (Some(lp), Some(po)) = (lp, po) {
                            lp.add_through(cached[0], Symbol::Light, v, po);
                        }
                    };
                    let Some(rest) = bsdf.without_diffuse() else {
                        if !lights.is_empty() {
                            let v = path.beta
                                * direct_light_at_end(scene, &xd, (&mut *sampler, dim), stats);
                            out.l += v;
                            diffuse_end(&lp, v, pout.as_deref_mut());
                        }
                        break;
                    };
                    if !lights.is_empty() {
                        // one light sample and shadow ray for both parts; the diffuse
                        // part's BSDF ray (lights at infinity) as `direct_light_at_end`
                        let infinite = !lights.infinite.is_empty();
                        let x = path.shading_point(&si, &bsdf);
                        sampler.set_dimension(dim + dims::LIGHT_CHOICE);
                        let dl = direct_light_split(
                            scene,
                            &x,
                            (&lambert, infinite),
                            &rest,
                            sampler,
                            stats,
                        );
                        out.l += path.beta * dl.total;
                        if let (Some(lp), Some(po)) = (&lp, pout.as_deref_mut()) {
                            lp.add_split(&dl, &x, path.beta, po);
                        }
                        if infinite {
                            let v = path.beta
                                * emission_by_bsdf_ray(scene, &xd, (&mut *sampler, dim), stats);
                            out.l += v;
                            diffuse_end(&lp, v, pout.as_deref_mut());
                        }
                    }
                    // the rest traces on, its direct light counted
                    bsdf = rest;
                    rest_lit = true;
                } else {
                    caching = false;
                }
            }
        }
        let x = path.shading_point(&si, &bsdf);
        if bsdf.has_smooth() && !lights.is_empty() && !rest_lit {
            let lpo = lp.as_ref().zip(pout.as_deref_mut());
            let st = (&mut *sampler, &mut *stats);
            out.l += path.beta * direct_light_passes(scene, &x, true, st, lpo, path.beta);
        }
        sampler.set_dimension(dim + dims::LOBE);
        if !path.scatter(&x, lim.rr_depth, sampler) {
            break;
        }
        if let Some(lp) = &mut lp {
            lp.scattered(&path, &x);
        }
        if let Some(crate::transport::Prev { delta: false, .. }) = path.prev {
            chain_roughness = chain_roughness.min(bsdf.glossy_roughness());
        }
    }
    out
}
