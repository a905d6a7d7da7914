//! `bdpt`: bidirectional path tracing (Veach 1997). Per camera sample, one
//! camera subpath and one light subpath; every (s, t) strategy — s = 0 (the
//! camera path hits an emitter), s = 1 (a light point is sampled), t = 1 (the
//! light path is connected to the lens and splatted), and the general
//! connections — weighted by MIS from the densities stored on the vertices.

use super::pixel::{PixelIntegrator, SampleJob, run_pixels};
use super::{Context, Integrator, Stats};
use crate::bsdf::Frame;
use crate::film::passes::PassSample;
use crate::film::{Film, PixelSample, Splat};
use crate::lpe::path::first_surface_colors;
use crate::method_params;
use crate::sampling::Sampler;
use crate::sampling::dims;
use crate::subpath::passes::connection_passes;
use crate::subpath::{Heuristic, Limits, Strategy, Vertex, camera_subpath, connect, light_subpath};
use crate::{Result, Rgb};
use glam::Vec3;
use std::cell::RefCell;

method_params! {
    /// Bidirectional path tracing.
    pub struct BdptParams {
        /// Maximum path length in segments (Mitsuba convention): -1 unbounded, 2 = direct light only.
        max_depth: i64 = -1, [Some(-1.0), Some(100000.0)];
        /// Subpath length (bounces) from which Russian roulette may end a subpath.
        rr_depth: i64 = 5, [Some(1.0), Some(100000.0)];
        /// Use the balance heuristic instead of the power heuristic.
        balance: bool = false, [None, None];
        /// Teaching/debug: render only strategies with this many light vertices (-1 = all).
        only_s: i64 = -1, [Some(-1.0), Some(1000.0)];
        /// Teaching/debug: render only strategies with this many camera vertices (-1 = all).
        only_t: i64 = -1, [Some(-1.0), Some(1000.0)];
        /// Teaching/debug: no MIS, each strategy at full weight (the image then counts each path once per strategy).
        unweighted: bool = false, [None, None];
    }
}

pub struct Bdpt {
    p: BdptParams,
}

thread_local! {
    static PATHS: RefCell<(Vec<Vertex>, Vec<Vertex>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

impl Bdpt {
    pub fn new(p: BdptParams) -> Self {
        Bdpt { p }
    }

    fn heuristic(&self) -> Heuristic {
        if self.p.balance {
            Heuristic::Balance
        } else {
            Heuristic::Power
        }
    }

    fn limits(&self) -> (usize, usize) {
        if self.p.max_depth < 0 {
            (usize::MAX, usize::MAX)
        } else {
            // a path of k segments has k + 1 vertices; t ≤ k + 1 and s ≤ k
            let k = self.p.max_depth as usize;
            (k + 1, k)
        }
    }
}

impl PixelIntegrator for Bdpt {
    fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample {
        let (ctx, px, sampler, stats, splats) =
            (job.ctx, job.px, job.sampler, job.stats, job.splats);
        let scene = ctx.scene;
        let (max_cam, max_light) = self.limits();
        let rr = self.p.rr_depth as usize;
        PATHS.with(|paths| {
            let (cam, light) = &mut *paths.borrow_mut();
            let lim = |max_vertices| Limits {
                max_vertices,
                rr_depth: rr,
            };
            camera_subpath(scene, px.as_vec2(), &mut *sampler, lim(max_cam), cam, stats);
            let light_dims = (&mut *sampler, dims::LIGHT_SUBPATH);
            light_subpath(scene, light_dims, lim(max_light), light, stats);
            let mut out = PixelSample::default();
            if let Some(v) = cam.get(1).filter(|v| v.is_on_surface()) {
                out.depth = Some((v.p - cam[0].p).length());
                out.normal = v.ns;
                out.albedo = v
                    .material
                    .map_or(Vec3::ZERO, |m| scene.bsdf_at(m, v.uv, v.hit).albedo());
            }
            let mut l = Rgb::ZERO;
            let passes = job.passes;
            if ctx.passes.is_some() {
                if let Some(v) = cam.get(1).filter(|v| v.is_on_surface()) {
                    if let Some(m) = v.material {
                        let wo = Frame::from_normal(v.ns).to_local(v.wo);
                        first_surface_colors(&scene.bsdf_at(m, v.uv, v.hit), wo, passes);
                    }
                }
            }
            let mut scratch = PassSample::new(ctx.passes.map_or(0, |p| p.len()));
            for t in 1..=cam.len() {
                for s in 0..=light.len() {
                    if s + t < 2 || (self.p.max_depth >= 0 && (s + t - 1) as i64 > self.p.max_depth)
                    {
                        continue;
                    }
                    if (self.p.only_s >= 0 && s as i64 != self.p.only_s)
                        || (self.p.only_t >= 0 && t as i64 != self.p.only_t)
                    {
                        continue;
                    }
                    let dim = if t == 1 {
                        dims::BDPT_T1 + dims::CONNECTION * s as u32
                    } else {
                        dims::BDPT_S1 + dims::CONNECTION * t as u32
                    };
                    let Some(c) = connect(
                        scene,
                        light,
                        cam,
                        Strategy { s, t },
                        (&mut *sampler, dim),
                        (!self.p.unweighted).then(|| self.heuristic()),
                        stats,
                    ) else {
                        continue;
                    };
                    if let Some(set) = ctx.passes {
                        let mut ps = std::mem::take(&mut scratch);
                        let sub = (&cam[..t], &light[..s]);
                        connection_passes(scene, set, sub, &c, &mut ps);
                        if c.film.is_some() {
                            passes.splat_values.extend_from_slice(&ps.values);
                        } else {
                            for (k, v) in ps.values.iter().enumerate() {
                                passes.values[k] += *v;
                            }
                        }
                        scratch = ps;
                    }
                    match c.film {
                        Some(film) => splats.push(Splat {
                            film,
                            value: c.value,
                        }),
                        None => l += c.value,
                    }
                }
            }
            out.radiance = l;
            out
        })
    }
}

impl Integrator for Bdpt {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        Ok(run_pixels(self, ctx, film))
    }
    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }
    fn writes_passes(&self) -> bool {
        true
    }
}
