//! `pt`: unidirectional path tracing with next-event estimation and BSDF
//! sampling combined by multiple importance sampling (power heuristic), and
//! Russian roulette. Path-length convention as Mitsuba 3: `max_depth` −1 is
//! unbounded, 1 shows only directly visible emitters, 2 adds direct light.

use super::pixel::{PixelIntegrator, run_pixels};
use super::{Context, Integrator, Stats};
use crate::bsdf::Frame;
use crate::film::{Film, PixelSample};
use crate::geometry::offset_ray_origin;
use crate::method_params;
use crate::render::scene::{Interaction, RenderScene};
use crate::sampling::Sampler;
use crate::sampling::warp::power_heuristic;
use crate::{Result, Rgb};
use glam::{UVec2, Vec3};

method_params! {
    /// Path tracing.
    pub struct PtParams {
        /// Maximum path length in segments (Mitsuba convention): -1 unbounded, 1 = emitters seen directly, 2 = direct light only.
        max_depth: i64 = -1, [Some(-1.0), Some(100000.0)];
        /// Path length from which Russian roulette may end paths (survival probability = min(max throughput, 0.95)).
        rr_depth: i64 = 5, [Some(1.0), Some(100000.0)];
        /// Clamp each sample's radiance to this value (0 = off; biased when on).
        clamp: f64 = 0.0, [Some(0.0), None];
    }
}

pub struct PathTracer {
    p: PtParams,
}

/// Sampler dimensions: 0-1 film, 2-3 lens, then per bounce a fixed block.
const CAMERA_DIMS: u32 = 4;
/// Per bounce: light choice (1), light point (2), BSDF lobe (1), BSDF direction (2), roulette (1).
const DIMS_PER_BOUNCE: u32 = 7;

impl PathTracer {
    pub fn new(p: PtParams) -> Self {
        PathTracer { p }
    }
}

/// Next-event estimation at `si`: one light chosen by power, MIS-weighted
/// against BSDF sampling when `mis` (full weight otherwise: for callers that
/// do not sample the BSDF onward, e.g. irradiance caching's diffuse endpoints).
#[allow(clippy::too_many_arguments)]
pub(crate) fn direct_light(
    scene: &RenderScene,
    si: &Interaction,
    bsdf: &crate::bsdf::Bsdf,
    frame: &Frame,
    wo: Vec3,
    mis: bool,
    sampler: &mut Sampler,
    stats: &mut Stats,
) -> Rgb {
    let ul = sampler.next_1d();
    let u = sampler.next_2d();
    direct_light_with(scene, si, bsdf, frame, wo, ul, u, mis, stats)
}

/// [`direct_light`] with its light-choice (`ul`) and light-point (`u`) samples given: the one
/// next-event estimator of every integrator (`wo` local to `frame`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn direct_light_with(
    scene: &RenderScene,
    si: &Interaction,
    bsdf: &crate::bsdf::Bsdf,
    frame: &Frame,
    wo: Vec3,
    ul: f32,
    u: glam::Vec2,
    mis: bool,
    stats: &mut Stats,
) -> Rgb {
    let Some((li, pmf)) = scene.lights.choose(ul) else {
        return Rgb::ZERO;
    };
    let light = &scene.lights.lights[li as usize];
    let Some(ls) = light.sample_li(si.p, u) else {
        return Rgb::ZERO;
    };
    if !(ls.pdf > 0.0) || !(ls.li.max_element() > 0.0) {
        return Rgb::ZERO;
    }
    let wi = frame.to_local(ls.wi);
    // shading and geometric normals must agree on the side of wi (no light leaks)
    if ls.wi.dot(si.ng) * wi.z <= 0.0 {
        return Rgb::ZERO;
    }
    let f = bsdf.eval(wo, wi) * wi.z.abs();
    if !(f.max_element() > 0.0) {
        return Rgb::ZERO;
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
        return Rgb::ZERO;
    }
    let light_pdf = pmf * ls.pdf;
    let w = if ls.delta || !mis {
        1.0
    } else {
        power_heuristic(light_pdf, bsdf.pdf(wo, wi))
    };
    f * ls.li * (w / light_pdf)
}

/// The previous scattering vertex of a path, for MIS on emitters it hits: (position, BSDF
/// pdf of the direction taken, whether that was a delta lobe); None for camera rays.
pub(crate) type PrevVertex = Option<(Vec3, f32, bool)>;

/// Radiance from lights at infinity (environment, sun discs) along a ray (o, d) that escaped,
/// MIS-weighted against next-event estimation at `prev` (power heuristic).
pub(crate) fn escaped_radiance(scene: &RenderScene, o: Vec3, d: Vec3, prev: PrevVertex) -> Rgb {
    let lights = &scene.lights;
    let mut l = Rgb::ZERO;
    for &e in &lights.infinite {
        let light = &lights.lights[e as usize];
        let le = light.le(Vec3::ZERO, -d);
        if le.max_element() <= 0.0 {
            continue;
        }
        let w = match prev {
            None | Some((_, _, true)) => 1.0,
            Some((_, pdf, false)) => power_heuristic(
                pdf,
                lights.pmf(e) * light.pdf_li(o, d, Vec3::ZERO, Vec3::ZERO, 0.0),
            ),
        };
        l += le * w;
    }
    l
}

/// Radiance emitted by the light at hit `si` toward the ray's origin (direction `d`),
/// MIS-weighted against next-event estimation at `prev`; zero if `si` is no emitter.
pub(crate) fn emitted_radiance(
    scene: &RenderScene,
    si: &Interaction,
    d: Vec3,
    prev: PrevVertex,
) -> Rgb {
    let Some(li) = si.light else {
        return Rgb::ZERO;
    };
    let lights = &scene.lights;
    let light = &lights.lights[li as usize];
    let le = light.le(si.ng, -d);
    if le.max_element() <= 0.0 {
        return Rgb::ZERO;
    }
    let w = match prev {
        None | Some((_, _, true)) => 1.0,
        Some((pp, pdf, false)) => {
            power_heuristic(pdf, lights.pmf(li) * light.pdf_li(pp, d, si.p, si.ng, si.t))
        }
    };
    le * w
}

/// A path between bounces: the ray, its throughput, the previous vertex (MIS on emitter
/// hits) and its length — shared by `pt` and irradiance caching's walk.
pub(crate) struct PathState {
    pub o: Vec3,
    pub d: Vec3,
    pub beta: Rgb,
    /// Product of η² over refractions (Russian roulette uses throughput · η²).
    pub eta_scale: f32,
    pub prev: PrevVertex,
    pub depth: i64,
}

impl PathState {
    pub fn new(o: Vec3, d: Vec3) -> Self {
        PathState {
            o,
            d,
            beta: Rgb::ONE,
            eta_scale: 1.0,
            prev: None,
            depth: 0,
        }
    }

    /// Continue from `si` by sampling `bsdf` (the sampler at this bounce's lobe dimension),
    /// then Russian roulette from `rr_depth` on; false when the path ends here.
    pub fn scatter(
        &mut self,
        si: &Interaction,
        bsdf: &crate::bsdf::Bsdf,
        frame: &Frame,
        wo: Vec3,
        rr_depth: i64,
        sampler: &mut Sampler,
    ) -> bool {
        let uc = sampler.next_1d();
        let Some(bs) = bsdf.sample(wo, uc, sampler.next_2d()) else {
            return false;
        };
        let wi = frame.to_world(bs.wi);
        // shading and geometric normals must agree on the side of wi
        if wi.dot(si.ng) * bs.wi.z <= 0.0 || bs.pdf <= 0.0 {
            return false;
        }
        self.beta *= bs.f * (bs.wi.z.abs() / bs.pdf);
        self.eta_scale *= bs.eta * bs.eta;
        self.prev = Some((si.p, bs.pdf, bs.delta));
        self.o = si.spawn(wi);
        self.d = wi;
        self.depth += 1;
        if self.depth >= rr_depth {
            let q = (self.beta.max_element() * self.eta_scale).min(0.95);
            if sampler.next_1d() >= q {
                return false;
            }
            self.beta /= q;
        }
        self.beta.max_element() > 0.0 && self.beta.is_finite()
    }
}

impl PixelIntegrator for PathTracer {
    fn sample(
        &self,
        ctx: &Context,
        px: UVec2,
        sampler: &mut Sampler,
        stats: &mut Stats,
        _splats: &mut Vec<crate::film::Splat>,
    ) -> PixelSample {
        let scene = ctx.scene;
        let film = px.as_vec2() + sampler.next_2d();
        let lens = sampler.next_2d();
        let (o, d) = scene.camera.generate_ray(film, lens);
        let mut path = PathState::new(o, d);
        let mut out = PixelSample::default();
        let mut l = Rgb::ZERO;
        let lights = &scene.lights;
        loop {
            stats.rays += 1;
            let Some(si) = scene.intersect(path.o, path.d, f32::INFINITY) else {
                l += path.beta * escaped_radiance(scene, path.o, path.d, path.prev);
                break;
            };
            if path.depth == 0 {
                out.depth = Some(si.t);
                out.normal = si.ns;
                out.albedo = scene.bsdf(&si).map_or(Vec3::ZERO, |b| b.albedo());
            }
            l += path.beta * emitted_radiance(scene, &si, path.d, path.prev);
            let Some(bsdf) = scene.bsdf(&si) else { break };
            let bsdf = &bsdf;
            if self.p.max_depth >= 0 && path.depth + 1 >= self.p.max_depth {
                break;
            }
            if bsdf.is_black() {
                break;
            }
            sampler.set_dimension(CAMERA_DIMS + DIMS_PER_BOUNCE * path.depth.min(1 << 20) as u32);
            let frame = Frame::from_normal(si.ns);
            let wo = frame.to_local(-path.d);
            if bsdf.has_smooth() && !lights.is_empty() {
                l += path.beta * direct_light(scene, &si, bsdf, &frame, wo, true, sampler, stats);
            }
            sampler
                .set_dimension(CAMERA_DIMS + DIMS_PER_BOUNCE * path.depth.min(1 << 20) as u32 + 3);
            if !path.scatter(&si, bsdf, &frame, wo, self.p.rr_depth, sampler) {
                break;
            }
        }
        if self.p.clamp > 0.0 {
            l = l.min(Vec3::splat(self.p.clamp as f32));
        }
        out.radiance = l;
        out
    }
}

impl Integrator for PathTracer {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        Ok(run_pixels(self, ctx, film))
    }
    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }
}
