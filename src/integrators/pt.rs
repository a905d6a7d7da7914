//! `pt`: unidirectional path tracing with next-event estimation and BSDF
//! sampling combined by multiple importance sampling (power heuristic), and
//! Russian roulette. Path-length convention as Mitsuba 3: `max_depth` −1 is
//! unbounded, 1 shows only directly visible emitters, 2 adds direct light.

use super::pixel::{PixelIntegrator, SampleJob, run_pixels};
use super::{Context, Integrator, Stats};
use crate::film::{Film, PixelSample};
use crate::method_params;
use crate::sampling::{Sampler, dims};
use crate::transport::{CameraRay, PathState, aov, camera_ray, direct_light, escaped_radiance};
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
        let (ctx, px, sampler, stats) = (job.ctx, job.px, job.sampler, job.stats);
        let scene = ctx.scene;
        let CameraRay { o, d, .. } = camera_ray(scene, px.as_vec2(), sampler);
        let mut path = PathState::new(o, d);
        let mut out = PixelSample::default();
        let mut l = Rgb::ZERO;
        let lights = &scene.lights;
        loop {
            stats.rays += 1;
            let Some(si) = path.intersect(scene) else {
                if path.depth == 0 {
                    aov::camera_miss(scene, &mut out);
                }
                l += path.beta * escaped_radiance(scene, path.o, path.d, path.prev);
                break;
            };
            if path.depth == 0 {
                aov::first_hit(scene, &si, &mut out);
            }
            l += path.beta * path.emitted(scene, &si);
            let Some(bsdf) = scene.bsdf_ref(&si) else {
                break;
            };
            let bsdf: &crate::bsdf::Bsdf = &bsdf;
            if self.p.max_depth >= 0 && path.depth + 1 >= self.p.max_depth {
                break;
            }
            if bsdf.is_black() {
                break;
            }
            let dim = dims::bounce(dims::CAMERA, path.depth);
            sampler.set_dimension(dim + dims::LIGHT_CHOICE);
            let x = path.shading_point(&si, bsdf);
            if bsdf.has_smooth() && !lights.is_empty() {
                l += path.beta * direct_light(scene, &x, true, sampler, stats);
            }
            sampler.set_dimension(dim + dims::LOBE);
            if !path.scatter(&x, self.p.rr_depth, sampler) {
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
