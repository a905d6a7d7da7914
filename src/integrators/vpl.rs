//! `vpl`: instant radiosity (Keller 1997). Each pass traces `light_paths` light paths and
//! makes a virtual point light of every vertex with a non-delta BSDF ([`set`]); the camera
//! path follows delta bounces to its first non-delta vertex (emission seen on the way
//! counts there), which takes direct light from the real lights by next-event estimation
//! and indirect light from every VPL with a shadow ray each ([`gather`]): its full BSDF ×
//! the VPL's BSDF × G. So direct + indirect count every path once: a light path's own
//! light vertex is no VPL.
//!
//! The geometry term is clamped to G ≤ 1 / (clamp · D)² (D: the scene's bounding-box
//! diagonal; a VPL acts as if no nearer than clamp · D), which removes the blotches near
//! corners and edges at the price of energy there — reported as `method_stats`
//! `clamped_fraction` and the AOV `vpl_clamped`; `compensate` re-gathers it by path
//! tracing from the receiver (Kollig & Keller 2004), so clamp + compensation is unbiased.
//! `lightcuts` replaces the sum over VPLs by a cut through a light tree
//! ([`crate::light_tree`]).
//!
//! Limits: light that reaches a non-delta receiver through a delta vertex next to it (a
//! diffuse wall seen in a mirror is fine — that is the camera's specular chain — but the
//! wall lit by the room reflected in a mirror beside it, E D S … L) comes from no VPL;
//! `pt` has it. Each pass is one sample per pixel with a fresh VPL set (spp = passes).

mod aovs;
pub mod gather;
pub mod set;

use super::pixel::{PassSamples, PixelIntegrator, SampleJob, run_pixel_pass};
use super::{Context, Integrator, Stats};
use crate::bsdf::{Bsdf, Lobe};
use crate::film::passes::PassSample;
use crate::film::{Film, PixelSample};
use crate::light_tree::LightTree;
use crate::lpe::path::first_surface_colors;
use crate::lpe::{PathPasses, Symbol};
use crate::method_params;
use crate::sampling::{Sampler, dims};
use crate::subpath::{Limits, RouletteScale, Vertex};
use crate::transport::passes::{camera_path_passes, direct_passes};
use crate::transport::{ShadingPoint, direct_light, direct_light_from};
use crate::{Result, Rgb};
use aovs::Aovs;
use gather::{Gather, Receiver};
use serde_json::json;
use std::time::Instant;

method_params! {
    /// Instant radiosity (virtual point lights).
    pub struct VplParams {
        /// Light paths per pass; every vertex of theirs with a non-delta BSDF becomes a virtual point light (each costs a shadow ray per pixel and pass). 0 = auto: as many as give about `vpls` VPLs per pass (measured on a probe of paths).
        light_paths: i64 = 0, [Some(0.0), Some(100000000.0)];
        /// With light_paths = 0: the VPLs per pass aimed at.
        vpls: i64 = 64, [Some(1.0), Some(100000000.0)];
        /// Geometry-term clamp as a distance relative to the scene's diagonal D: G ≤ 1 / (clamp · D)² (a VPL acts as if no nearer than clamp · D). 0 = off: unbiased, with bright blotches near corners.
        clamp: f64 = 0.1, [Some(0.0), Some(10.0)];
        /// Bias compensation (Kollig & Keller 2004): what the clamp removed is re-gathered by a BSDF ray from the receiver, so clamping + compensation is unbiased.
        compensate: bool = true, [None, None];
        /// Lightcuts (Walter et al. 2005): a cut through a light tree over the VPLs instead of the sum over all of them.
        lightcuts: bool = false, [None, None];
        /// Lightcuts: refine the cut while a node's error bound exceeds this fraction of the estimate.
        error_ratio: f64 = 0.02, [Some(0.0), Some(1.0)];
        /// Lightcuts: the largest cut (nodes evaluated, a shadow ray each) per shading point.
        max_cut: i64 = 1000, [Some(1.0), Some(100000000.0)];
        /// Maximum path length in segments (Mitsuba convention, as pt): -1 unbounded, 2 = direct light only, 3 = one VPL bounce.
        max_depth: i64 = -1, [Some(-1.0), Some(100000.0)];
        /// Light-path bounce from which Russian roulette may end a light path.
        rr_depth: i64 = 5, [Some(1.0), Some(100000.0)];
        /// Show only the VPL light (no emission, direct light or compensation): with clamp 0 the blotches near corners.
        show_vpls: bool = false, [None, None];
    }
}

pub struct Vpl {
    p: VplParams,
}

/// The VPL generation's name (progress events).
const PHASE: &str = "vpl: tracing light paths";
impl Vpl {
    pub fn new(p: VplParams) -> Self {
        Vpl { p }
    }

    /// Light paths per pass: the setting, or (0) as many as give about `vpls` VPLs, from
    /// the VPLs per path of a probe of [`PROBE`] paths (its own sampler stream; at most
    /// [`MAX_AUTO_PATHS`]).
    fn light_paths(&self, ctx: &Context, lim: Limits) -> Result<u64> {
        if self.p.light_paths > 0 {
            return Ok(self.p.light_paths as u64);
        }
        let mut st = Stats::default();
        let probe = set::generate(
            ctx.scene,
            (ctx.sampler, ctx.seed, u32::MAX),
            PROBE,
            lim,
            &mut st,
            &ctx.watch(PHASE),
        )?;
        let per_path = probe.len() as f64 / PROBE as f64;
        if per_path <= 0.0 {
            return Ok(PROBE);
        }
        Ok(((self.p.vpls as f64 / per_path).ceil() as u64).clamp(1, MAX_AUTO_PATHS))
    }

    fn biased(&self) -> bool {
        (self.p.clamp > 0.0 && !self.p.compensate) || self.p.lightcuts
    }
}

/// Light paths of the probe that sets `light_paths` = 0 (auto).
/// Add indirect light `total` at the receiver (reached by the path `base`) to its passes:
/// its diffuse part through the receiver's diffuse lobe, the light that crossed the surface
/// through transmission, the rest through reflection; light from a VPL or the clamp's
/// residual has an unknown path beyond the receiver: one diffuse vertex more.
fn indirect_passes(
    base: &PathPasses,
    total: Rgb,
    (diffuse, crossed): (Rgb, Rgb),
    out: &mut PassSample,
) {
    let d = Symbol::Reflect(Lobe::Diffuse);
    let parts = [
        (d, diffuse),
        (Symbol::Transmit(Lobe::Glossy), crossed),
        (
            Symbol::Reflect(Lobe::Glossy),
            (total - diffuse - crossed).max(Rgb::ZERO),
        ),
    ];
    for (s, v) in parts {
        let mut p = *base;
        p.scatter(s);
        p.add_through(d, Symbol::Light, v, out);
    }
}

const PROBE: u64 = 1024;
/// The most light paths per pass `light_paths` = 0 picks.
const MAX_AUTO_PATHS: u64 = 1 << 16;

/// One pass: its gather and the debug passes' accumulators.
struct Pass<'a> {
    p: &'a VplParams,
    gather: Gather<'a>,
    aovs: &'a Aovs,
}

impl PixelIntegrator for Pass<'_> {
    fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample {
        let (ctx, px, sampler, stats) = (job.ctx, job.px, job.sampler, job.stats);
        let scene = ctx.scene;
        let set = ctx.passes;
        let passes = job.passes;
        let eye = camera_path_passes(scene, px, (&mut *sampler, &mut *stats), set, passes);
        let mut out = eye.aov;
        let show = self.p.show_vpls;
        let mut l = if show { crate::Rgb::ZERO } else { eye.le };
        if let Some(vp) = &eye.vp {
            let depth = vp.bounces + 1;
            // light passes: the camera and the chain to the receiver
            let base = set.map(|set| PathPasses::after_chain(set, vp.chain));
            let x = ShadingPoint::new(&vp.si, &vp.bsdf, -vp.wo).after(vp.bounces);
            let r = Receiver {
                v: Vertex::surface(&vp.si, vp.wo, vp.beta),
                bsdf: &vp.bsdf,
                depth,
                lambert: base.map(|_| Bsdf::Lambert {
                    albedo: vp.bsdf.diffuse_albedo(x.wo),
                }),
            };
            if base.is_some() && vp.chain.is_empty() {
                first_surface_colors(&vp.bsdf, x.wo, passes);
            }
            let max = self.p.max_depth;
            if !show && (max < 0 || (depth as i64) < max) {
                sampler.set_dimension(dims::VISIBLE_NEE);
                match &base {
                    None => l += vp.beta * direct_light(scene, &x, false, sampler, stats),
                    Some(b) => {
                        if let Some(dl) = direct_light_from(scene, &x, false, sampler, stats) {
                            l += vp.beta * dl.value;
                            direct_passes(b, &x, &dl, vp.beta, passes);
                        }
                    }
                }
            }
            let g = self.gather.gather(&r, stats);
            l += g.value;
            self.aovs.add(px, g.value, g.clamped, g.evaluated);
            if let Some(b) = &base {
                indirect_passes(b, g.value, (g.diffuse, g.transmitted), passes);
            }
            if self.p.compensate && !show {
                let mut split = (Rgb::ZERO, false);
                let sp = base.is_some().then_some(&mut split);
                let c = self.gather.compensate(&r, &vp.si, (sampler, stats), 0, sp);
                l += c;
                if let Some(b) = &base {
                    let t = if split.1 { c } else { Rgb::ZERO };
                    indirect_passes(b, c, (c * split.0, t), passes);
                }
            }
        }
        out.radiance = l;
        out
    }
}

impl Integrator for Vpl {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        let scene = ctx.scene;
        let target = ctx.target_spp();
        let diagonal = 2.0 * scene.radius;
        let g_max = if self.p.clamp > 0.0 {
            (1.0 / (self.p.clamp * diagonal as f64).powi(2)) as f32
        } else {
            f32::INFINITY
        };
        // a VPL at light-path vertex i lights paths of i + 2 segments or more
        let lim = Limits {
            max_vertices: if self.p.max_depth < 0 {
                usize::MAX
            } else {
                (self.p.max_depth - 1).max(0) as usize
            },
            rr_depth: self.p.rr_depth as usize,
            rr_scale: RouletteScale::Absolute,
        };
        let paths = self.light_paths(ctx, lim)?;
        let mut aovs = Aovs::new(film);
        let mut stats = Stats::default();
        let (mut vpl_secs, mut tree_secs, mut tree_bytes) = (0.0f64, 0.0f64, 0usize);
        let mut pass = 0u32;
        let mut secs_per_pass = 0.0f64;
        while pass < target && !ctx.cancelled() {
            if !ctx.pass_fits(pass, secs_per_pass) {
                break;
            }
            let t0 = Instant::now();
            let kind = (ctx.sampler, ctx.seed, pass);
            // a set cut short by the deadline leaves half the time left to its gather
            let watch = ctx.watch(PHASE).share(0.5);
            let vpls = set::generate(scene, kind, paths, lim, &mut stats, &watch)?;
            vpl_secs += t0.elapsed().as_secs_f64();
            let t1 = Instant::now();
            let tree = self.p.lightcuts.then(|| {
                let lights: Vec<_> = vpls.iter().map(|v| v.tree_light()).collect();
                LightTree::build(&lights, ctx.seed ^ (pass as u64).wrapping_mul(0x9e37_79b9))
            });
            tree_secs += t1.elapsed().as_secs_f64();
            tree_bytes = tree_bytes.max(tree.as_ref().map_or(0, |t| t.bytes()));
            aovs.add_positions(&scene.camera, &vpls);
            let integ = Pass {
                p: &self.p,
                gather: Gather {
                    scene,
                    vpls: &vpls,
                    tree: tree.as_ref(),
                    g_max,
                    error_ratio: self.p.error_ratio as f32,
                    max_cut: self.p.max_cut as usize,
                    max_depth: self.p.max_depth,
                },
                aovs: &aovs,
            };
            let samples = PassSamples {
                first: pass,
                n: 1,
                pass,
                target,
            };
            let (st, complete) = run_pixel_pass(&integ, ctx, film, samples, None);
            stats.add(&st);
            if !complete {
                break;
            }
            pass += 1;
            secs_per_pass = t0.elapsed().as_secs_f64();
            film.push_error_point(ctx.elapsed(), pass);
            if ctx.target_reached(film) {
                break;
            }
        }
        stats.passes = pass;
        let m = &mut stats.method;
        m.insert("light_paths_per_pass".into(), json!(paths));
        m.insert(
            "g_max".into(),
            json!(if g_max.is_finite() {
                json!(g_max)
            } else {
                json!(null)
            }),
        );
        m.insert("vpl_seconds".into(), json!(vpl_secs));
        m.insert("tree_build_seconds".into(), json!(tree_secs));
        m.insert("tree_bytes".into(), json!(tree_bytes));
        aovs.write(film, pass, &mut stats.method);
        if self.p.lightcuts {
            let mean = stats.method["mean_evaluated"].clone();
            stats.method.insert("mean_cut_size".into(), mean);
        }
        Ok(stats)
    }

    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }

    fn writes_passes(&self) -> bool {
        true
    }

    fn shared_by_halves(&self) -> Option<&'static str> {
        self.biased().then_some(
            "both halves are clamped alike (clamp without compensate: see method_stats.clamped_fraction and the vpl_clamped AOV) and lightcuts' cut error is not all variance: the estimate misses that bias",
        )
    }
}
