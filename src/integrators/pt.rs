//! `pt`: unidirectional path tracing with next-event estimation and BSDF
//! sampling combined by multiple importance sampling (power heuristic), and
//! Russian roulette. Path-length convention as Mitsuba 3: `max_depth` −1 is
//! unbounded, 1 shows only directly visible emitters, 2 adds direct light.

pub mod catcher;

use super::pixel::{PixelIntegrator, SampleJob, run_pixels};
use super::{Context, Integrator, Stats};
use crate::film::{Film, PixelSample};
use crate::lpe::Symbol;
use crate::lpe::path::first_surface_colors;
use crate::method_params;
use crate::sampling::{Sampler, dims};
use crate::transport::passes::{CameraPasses, direct_light_passes};
use crate::transport::{CameraRay, PathState, aov, camera_ray, escaped_radiance};
use crate::{Result, Rgb};
use glam::Vec3;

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

impl PathTracer {
    pub fn new(p: PtParams) -> Self {
        PathTracer { p }
    }
}

impl PixelIntegrator for PathTracer {
    fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample {
        self.trace(job, None).0
    }
}

/// What a camera path's first vertex was (for the shadow catcher).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FirstHit {
    Escaped,
    Catcher,
    Other,
}

impl PathTracer {
    /// One camera sample in `view` (default: the render scene); also what it hit first.
    fn trace(
        &self,
        job: SampleJob<'_, impl Sampler>,
        view: Option<&crate::world::RenderScene>,
    ) -> (PixelSample, FirstHit) {
        let (ctx, px, sampler, stats) = (job.ctx, job.px, job.sampler, job.stats);
        let scene = view.unwrap_or(ctx.scene);
        let mut first = FirstHit::Escaped;
        let CameraRay { o, d, .. } = camera_ray(scene, px.as_vec2(), sampler);
        let mut path = PathState::new(o, d);
        let mut out = PixelSample::default();
        let mut l = Rgb::ZERO;
        let lights = &scene.lights;
        // light passes: the path's place in every pass's expression (not in the
        // shadow catcher's second view)
        let mut lp = ctx.passes.filter(|_| view.is_none()).map(CameraPasses::new);
        let passes = job.passes;
        loop {
            stats.rays += 1;
            let Some(si) = path.intersect(scene) else {
                if path.depth == 0 {
                    aov::camera_miss(scene, &mut out);
                }
                let e = path.beta * escaped_radiance(scene, path.o, path.d, path.prev);
                l += e;
                if let Some(lp) = &lp {
                    lp.add(Symbol::Background, e, passes);
                }
                break;
            };
            if path.depth == 0 {
                aov::first_hit(scene, &si, &mut out);
                first = if si.material.is_some() && scene.is_catcher(si.hit.instance) {
                    FirstHit::Catcher
                } else {
                    FirstHit::Other
                };
            }
            let e = path.beta * path.emitted(scene, &si);
            l += e;
            if let Some(lp) = &lp {
                lp.add(Symbol::Light, e, passes);
            }
            let Some(bsdf) = scene.bsdf_ref_on_path(&si, path.bounces) else {
                break;
            };
            let bsdf: &crate::bsdf::Bsdf = &bsdf;
            let x = path.shading_point(&si, bsdf);
            if lp.is_some() && path.depth == 0 {
                first_surface_colors(bsdf, x.wo, passes);
            }
            if self.p.max_depth >= 0 && path.depth + 1 >= self.p.max_depth {
                break;
            }
            if bsdf.is_black() {
                break;
            }
            let dim = dims::bounce(dims::CAMERA, path.depth);
            sampler.set_dimension(dim + dims::LIGHT_CHOICE);
            if bsdf.has_smooth() && !lights.is_empty() {
                let lpo = lp.as_ref().map(|lp| (lp, &mut *passes));
                let st = (&mut *sampler, &mut *stats);
                l += path.beta * direct_light_passes(scene, &x, true, st, lpo, path.beta);
            }
            sampler.set_dimension(dim + dims::LOBE);
            if !path.scatter(&x, self.p.rr_depth, sampler) {
                break;
            }
            if let Some(lp) = &mut lp {
                lp.scattered(&path, &x);
            }
        }
        if self.p.clamp > 0.0 {
            l = l.min(Vec3::splat(self.p.clamp as f32));
        }
        out.radiance = l;
        (out, first)
    }
}

impl Integrator for PathTracer {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        if ctx.scene.has_catchers() {
            return catcher::render(self, ctx, film);
        }
        Ok(run_pixels(self, ctx, film))
    }
    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }
    fn writes_passes(&self) -> bool {
        true
    }
}
