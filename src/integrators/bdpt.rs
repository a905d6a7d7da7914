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
use crate::subpath::connect::Connection;
use crate::subpath::passes::connection_passes;
use crate::subpath::{
    Heuristic, Limits, Memo, RouletteScale, Strategies, Strategy, Vertex, camera_subpath,
    connect_over, light_subpath,
};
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
        /// Russian roulette on a light subpath reads its throughput relative to the emitted one (it then ends as a camera subpath does); false: the absolute throughput, which keeps a light subpath going about 20 bounces past rr_depth.
        light_roulette: bool = true, [None, None];
        /// General connections (s >= 2 light and t >= 2 camera vertices) only on paths of at most this many segments (-1 = all); MIS weights are taken over the strategies used, so the image stays unbiased.
        connection_length: i64 = 4, [Some(-1.0), Some(100000.0)];
        /// Probability that a sample traces a light subpath (its strategies are divided by it and weighted by MIS as taken that often; 1 = every sample).
        light_paths: f64 = 0.5, [Some(0.01), Some(1.0)];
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

    /// The strategies used: the subset and light-path rate of the settings (also with
    /// `only_s`/`only_t`, so the weighted pyramid adds up to the full render); every one,
    /// once per sample, when `unweighted` shows each strategy's own image.
    fn strategies(&self) -> Strategies {
        if self.p.unweighted {
            return Strategies::ALL;
        }
        Strategies {
            max_connection_length: if self.p.connection_length < 0 {
                usize::MAX
            } else {
                self.p.connection_length as usize
            },
            light_paths: self.p.light_paths as f32,
            light_choice_by_place: true,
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

/// Where a sample's strategies go: its pixel's radiance, splats and light passes.
struct Sink<'a, 'b> {
    ctx: &'a Context<'a>,
    cam: &'b [Vertex],
    light: &'b [Vertex],
    passes: &'b mut PassSample,
    splats: &'b mut Vec<Splat>,
    scratch: PassSample,
    l: Rgb,
}

impl Sink<'_, '_> {
    fn add(&mut self, st: Strategy, c: &Connection) {
        if let Some(set) = self.ctx.passes {
            let mut ps = std::mem::take(&mut self.scratch);
            // s = 1 may come without a light subpath: its sampled light point is the one vertex
            let one = c.sampled.filter(|_| st.s == 1 && st.t >= 2).map(|v| [v]);
            let ls: &[Vertex] = match &one {
                Some(v) => &v[..],
                None => &self.light[..st.s],
            };
            let sub = (&self.cam[..st.t], ls);
            connection_passes(self.ctx.scene, set, sub, c, &mut ps);
            if c.film.is_some() {
                self.passes.splat_values.extend_from_slice(&ps.values);
            } else {
                for (k, v) in ps.values.iter().enumerate() {
                    self.passes.values[k] += *v;
                }
            }
            self.scratch = ps;
        }
        match c.film {
            Some(film) => self.splats.push(Splat {
                film,
                value: c.value,
            }),
            None => self.l += c.value,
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
            let lim = |max_vertices, rr_scale| Limits {
                max_vertices,
                rr_depth: rr,
                rr_scale,
            };
            let light_scale = if self.p.light_roulette {
                RouletteScale::RelativeToStart
            } else {
                RouletteScale::Absolute
            };
            let cam_lim = lim(max_cam, RouletteScale::Absolute);
            camera_subpath(scene, px.as_vec2(), &mut *sampler, cam_lim, cam, stats);
            let set = self.strategies();
            // a light subpath with probability light_paths (the coin: BDPT_S1's unused t = 0 block)
            let traced = set.light_paths >= 1.0 || {
                sampler.set_dimension(dims::BDPT_S1);
                sampler.next_1d() < set.light_paths
            };
            if traced {
                let light_dims = (&mut *sampler, dims::LIGHT_SUBPATH);
                light_subpath(scene, light_dims, lim(max_light, light_scale), light, stats);
            } else {
                light.clear();
            }
            let light_scale_by = 1.0 / set.light_paths;
            let mut out = PixelSample::default();
            if let Some(v) = cam.get(1).filter(|v| v.is_on_surface()) {
                out.depth = Some((v.p - cam[0].p).length());
                out.normal = v.ns;
                out.albedo = v
                    .material
                    .map_or(Vec3::ZERO, |m| scene.bsdf_at(m, v.uv, v.hit).albedo());
            }
            let passes = job.passes;
            if ctx.passes.is_some() {
                if let Some(v) = cam.get(1).filter(|v| v.is_on_surface()) {
                    if let Some(m) = v.material {
                        let wo = Frame::from_normal(v.ns).to_local(v.wo);
                        first_surface_colors(&scene.bsdf_at(m, v.uv, v.hit), wo, passes);
                    }
                }
            }
            let mis = (!self.p.unweighted).then(|| (self.heuristic(), set));
            let mut sink = Sink {
                ctx,
                cam,
                light,
                passes,
                splats,
                scratch: PassSample::new(ctx.passes.map_or(0, |p| p.len())),
                l: Rgb::ZERO,
            };
            let memo = &mut Memo::default();
            for t in 1..=cam.len() {
                // s = 1 samples its own light point: it needs no light subpath
                for s in 0..=light.len().max(1) {
                    if (s > light.len() && t == 1)
                        || s + t < 2
                        || (self.p.max_depth >= 0 && (s + t - 1) as i64 > self.p.max_depth)
                    {
                        continue;
                    }
                    if (self.p.only_s >= 0 && s as i64 != self.p.only_s)
                        || (self.p.only_t >= 0 && t as i64 != self.p.only_t)
                        || !set.has(s, t, s < 2 || light[1].connectible(scene))
                    {
                        continue;
                    }
                    let st = Strategy { s, t };
                    let dim = if t == 1 {
                        dims::BDPT_T1 + dims::CONNECTION * s as u32
                    } else {
                        dims::BDPT_S1 + dims::CONNECTION * t as u32
                    };
                    let Some(mut c) = connect_over(
                        scene,
                        light,
                        cam,
                        st,
                        (&mut *sampler, dim),
                        mis,
                        memo,
                        stats,
                    ) else {
                        continue;
                    };
                    if set.light_paths < 1.0 && (s >= 2 || t == 1) {
                        c.value *= light_scale_by;
                    }
                    sink.add(st, &c);
                }
            }
            out.radiance = sink.l;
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
