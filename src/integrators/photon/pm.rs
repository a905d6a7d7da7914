//! `pm`: photon mapping in two passes, as the lecture draws them.
//!
//! Pass 1 traces photons into a **global map** (every non-specular hit,
//! direct hits included) and, when the scene has specular surfaces, a
//! **caustic map** (L S+ D only), each from its own emitted paths and
//! normalised by its own count. Pass 2 renders per pixel (the tiled,
//! progressive pixel driver): the camera ray follows specular bounces to the
//! first non-specular point x, and
//!
//! - emission seen along that chain (and at x) is added;
//! - direct light at x comes from next-event estimation (L D);
//! - caustics at x come from the caustic map (L S+ D);
//! - the rest (L … D S* D) comes from **final gathering**: `gather_rays`
//!   BSDF-sampled rays from x follow specular bounces to their first
//!   non-specular point y and read the global map there — which therefore
//!   holds y's direct photons too (on Lambertian y, by default, as
//!   irradiance precomputed at every 4th photon: [`super::irradiance`]).
//!   Gather rays never count emission (that is
//!   NEE's when they hit a light directly, the caustic map's when they hit it
//!   through a specular chain).
//!
//! Each light path is counted once. `show_global_map` replaces all three
//! by the global map read at x itself (the blotchy teaching image).

use super::passes::photon_passes;
use crate::bsdf::Lobe;
use crate::bsdf::Transport;
use crate::film::passes::PassSample;
use crate::film::{Film, PixelSample};
use crate::integrators::pixel::{PixelIntegrator, SampleJob, run_pixels};
use crate::integrators::{Context, Event, Integrator, Stats};
use crate::lpe::path::first_surface_colors;
use crate::lpe::{PathPasses, Symbol};
use crate::method_params;
use crate::photon_map::estimate::{PhotonMap, SurfacePoint};
use crate::photon_map::irradiance::IrradianceCache;
use crate::photon_map::kdtree::KnnScratch;
use crate::photon_map::kernel::Kernel;
use crate::photon_map::trace::Photon;
use crate::photon_map::trace::{Keep, TraceOptions, trace_photons_watched};
use crate::sampling::{Sampler, dims};
use crate::transport::passes::{camera_path_passes, direct_passes};
use crate::transport::trace_eye;
use crate::transport::{ShadingPoint, direct_light_unweighted_from, sample_bsdf};
use crate::{Error, Result, Rgb};
use serde_json::json;
use std::sync::atomic::{AtomicU64, Ordering};

method_params! {
    /// Photon mapping with final gathering.
    pub struct PmParams {
        /// Emitted photon paths for the global map (read where final-gather rays land).
        photons: i64 = 200000, [Some(1.0), Some(1.0e9)];
        /// Emitted photon paths for the caustic map (paths L S+ D). Built only when the scene has specular (delta) surfaces; 0 = no caustic map.
        caustic_photons: i64 = 200000, [Some(0.0), Some(1.0e9)];
        /// Photons per radiance estimate (k nearest).
        nearest: i64 = 64, [Some(1.0), Some(100000.0)];
        /// Largest search radius in metres (0 = unbounded).
        max_radius: f64 = 0.0, [Some(0.0), None];
        /// Density-estimation kernel (the old integer 0, 1, 2 is accepted too).
        kernel: Kernel = Kernel::Epanechnikov, {
            /// Uniform: 1/(pi r^2).
            "box" => Kernel::Box,
            /// Jensen's cone filter (k = 1): 3/(pi r^2) (1 - d/r).
            "cone" => Kernel::Cone,
            /// Epanechnikov: 2/(pi r^2) (1 - d^2/r^2).
            "epanechnikov" => Kernel::Epanechnikov,
        };
        /// Final-gather rays per camera sample (indirect light); 0 = none.
        gather_rays: i64 = 16, [Some(0.0), Some(4096.0)];
        /// Show the global map at the camera's first non-specular hit instead of NEE + caustic map + final gathering (teaching).
        show_global_map: bool = false, [None, None];
        /// Final gathering reads irradiance precomputed at every 4th photon on Lambertian surfaces (Christensen 1999; faster, slightly blurrier); off = a full k-nearest estimate per gather ray (always, while light passes are written: they read each photon's path).
        precompute_irradiance: bool = true, [None, None];
        /// Maximum scattering events of a photon path (-1 = unbounded).
        max_depth: i64 = -1, [Some(-1.0), Some(100000.0)];
    }
}

pub struct PhotonMapper {
    p: PmParams,
    kernel: Kernel,
}

impl PhotonMapper {
    pub fn new(p: PmParams) -> Result<Self> {
        let kernel = p.kernel;
        Ok(PhotonMapper { p, kernel })
    }
}

/// Photon streams of the two maps (independent photon sets).
const GLOBAL_STREAM: u64 = 1;
const CAUSTIC_STREAM: u64 = 2;
/// The photon phases' names (progress events, budget errors).
const GLOBAL_PHASE: &str = "pm: the global photon map (`photons`)";
const CAUSTIC_PHASE: &str = "pm: the caustic map (`caustic_photons`)";

/// The render pass: the built maps and the settings.
struct Pass<'a> {
    p: &'a PmParams,
    /// k-nearest lookups made and the thread-seconds they took (benchmarks).
    lookups: AtomicU64,
    lookup_nanos: AtomicU64,
    kernel: Kernel,
    global: Option<PhotonMap>,
    caustic: Option<PhotonMap>,
    irradiance: Option<IrradianceCache>,
}

impl Pass<'_> {
    fn max_r(&self) -> f32 {
        if self.p.max_radius > 0.0 {
            self.p.max_radius as f32
        } else {
            f32::INFINITY
        }
    }
    fn estimate(&self, map: &PhotonMap, x: &SurfacePoint, scratch: &mut KnnScratch) -> Rgb {
        self.estimate_each(map, x, scratch, |_, _| {})
    }
    /// [`Self::estimate`], showing `visit` each photon's share of it.
    fn estimate_each(
        &self,
        map: &PhotonMap,
        x: &SurfacePoint,
        scratch: &mut KnnScratch,
        visit: impl FnMut(&Photon, Rgb),
    ) -> Rgb {
        let t = std::time::Instant::now();
        let knn = (self.p.nearest as usize, self.max_r(), self.kernel);
        let l = map.radiance_knn_each(x, knn, scratch, visit);
        self.lookups.fetch_add(1, Ordering::Relaxed);
        self.lookup_nanos
            .fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
        l
    }
}

impl PixelIntegrator for Pass<'_> {
    fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample {
        let (ctx, px, sampler, stats) = (job.ctx, job.px, job.sampler, job.stats);
        let scene = ctx.scene;
        let set = ctx.passes;
        let passes = job.passes;
        let eye = camera_path_passes(scene, px, (&mut *sampler, &mut *stats), set, passes);
        let mut out = eye.aov;
        let mut l = eye.le;
        let mut scratch = KnnScratch::default();
        if let Some(vp) = &eye.vp {
            let x = SurfacePoint::visible(vp);
            // light passes: the camera and the chain to the visible point, and what each
            // photon read there adds to them
            let mut lp = set.map(|set| (PathPasses::after_chain(set, vp.chain), &mut *passes));
            let read = |lp: &mut Option<(PathPasses, &mut PassSample)>, ph: &Photon, v| {
                if let Some((base, out)) = lp {
                    photon_passes(*base, vp, ph, vp.beta * v, out);
                }
            };
            if self.p.show_global_map {
                if let Some(g) = &self.global {
                    let e = self.estimate_each(g, &x, &mut scratch, |ph, v| read(&mut lp, ph, v));
                    l += vp.beta * e;
                }
            } else {
                sampler.set_dimension(dims::VISIBLE_NEE);
                let ul = sampler.next_1d();
                let u = (ul, sampler.next_2d());
                let (si, bsdf) = (&vp.si, &vp.bsdf);
                if let Some(dl) = direct_light_unweighted_from(scene, si, bsdf, vp.wo, u, stats) {
                    l += vp.beta * dl.value;
                    if let Some((base, out)) = &mut lp {
                        let xs = ShadingPoint::new(si, bsdf, -vp.wo);
                        direct_passes(base, &xs, &dl, vp.beta, out);
                    }
                }
                if let Some((_, out)) = &mut lp
                    && vp.chain.is_empty()
                {
                    first_surface_colors(bsdf, ShadingPoint::new(si, bsdf, -vp.wo).wo, out);
                }
                if let Some(c) = &self.caustic {
                    let e = self.estimate_each(c, &x, &mut scratch, |ph, v| read(&mut lp, ph, v));
                    l += vp.beta * e;
                }
                if let Some(g) = &self.global {
                    let gather = (sampler, stats, &mut scratch);
                    l += vp.beta * self.final_gather(ctx, vp, g, gather, lp);
                }
            }
        }
        out.radiance = l;
        out
    }
}

impl Pass<'_> {
    /// Indirect light at the visible point: the mean over gather rays of
    /// f·cos/pdf times the global map's estimate where each ray lands. With light passes
    /// (`lp`: the path to `vp` and the sample's passes) every photon read is classified.
    fn final_gather(
        &self,
        ctx: &Context,
        vp: &crate::transport::VisiblePoint,
        global: &PhotonMap,
        (sampler, stats, scratch): (&mut impl Sampler, &mut Stats, &mut KnnScratch),
        mut lp: Option<(PathPasses, &mut PassSample)>,
    ) -> Rgb {
        let n = self.p.gather_rays as u32;
        let x = ShadingPoint::new(&vp.si, &vp.bsdf, -vp.wo);
        let mut sum = Rgb::ZERO;
        for g in 0..n {
            let dim = dims::GATHER + g * dims::GATHER_RAY;
            sampler.set_dimension(dim);
            let uc = sampler.next_1d();
            let u = sampler.next_2d();
            let Some(s) = sample_bsdf(&x, uc, u, Transport::Radiance) else {
                continue;
            };
            let (w, wi) = (s.weight, s.wi);
            let hit = trace_eye(
                ctx.scene,
                (vp.si.spawn(wi), wi, s.depth_after(&x)),
                sampler,
                dim + 4,
                false,
                stats,
            );
            if let Some(y) = &hit.vp {
                let yp = SurfacePoint::visible(y);
                let l = match (&self.irradiance, &mut lp) {
                    (None, Some((base, out))) => {
                        // the visible point split by its lobes' shares of f toward the
                        // gather ray (as photons split it), then y's chain and the photon
                        let scale = vp.beta * w * y.beta / n as f32;
                        let branches = gather_branches(*base, &x, wi, y);
                        self.estimate_each(global, &yp, scratch, |ph, v| {
                            for (p, share) in &branches {
                                photon_passes(*p, y, ph, scale * *share * v, out);
                            }
                        })
                    }
                    // the diffuse lobe from the precomputed irradiance, the rest of the
                    // BSDF (a Principled specular layer) from the full estimate
                    (Some(ic), _) if y.bsdf.has_diffuse() => {
                        let n = if y.si.ng.dot(y.wo) >= 0.0 {
                            y.si.ng
                        } else {
                            -y.si.ng
                        };
                        let t = std::time::Instant::now();
                        let e = ic.lookup(y.si.p, n, scratch);
                        self.lookups.fetch_add(1, Ordering::Relaxed);
                        self.lookup_nanos
                            .fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
                        match e {
                            Some(e) => {
                                let wo = ShadingPoint::new(&y.si, &y.bsdf, -y.wo).wo;
                                let rho = y.bsdf.diffuse_albedo(wo);
                                let rest = match y.bsdf.without_diffuse() {
                                    Some(r) if r.has_smooth() => self.estimate(
                                        global,
                                        &SurfacePoint { bsdf: &r, ..yp },
                                        scratch,
                                    ),
                                    _ => Rgb::ZERO,
                                };
                                rho * (e * std::f32::consts::FRAC_1_PI) + rest
                            }
                            // no precomputed point nearby faces this way (the nearest lie
                            // on the other side of a thin wall): the full estimate
                            None => self.estimate(global, &yp, scratch),
                        }
                    }
                    _ => self.estimate(global, &yp, scratch),
                };
                sum += w * y.beta * l;
            }
        }
        if n > 0 { sum / n as f32 } else { Rgb::ZERO }
    }
}

/// The passes a gather ray from `x` toward `wi` (world) carries to the point `y` it lands on:
/// `x` split between its diffuse lobe and the rest by their shares of f (crossing: one
/// transmission branch), each continued through y's specular chain; (passes, share).
fn gather_branches<'s>(
    base: PathPasses<'s>,
    x: &ShadingPoint,
    wi: glam::Vec3,
    y: &crate::transport::VisiblePoint,
) -> [(PathPasses<'s>, Rgb); 2] {
    let wl = x.frame.to_local(wi);
    let branch = |s: Symbol, share: Rgb| {
        let mut p = base;
        p.scatter(s);
        (p.through_chain(y.chain), share)
    };
    if x.wo.z * wl.z < 0.0 {
        let t = Symbol::Transmit(Lobe::Glossy);
        [branch(t, Rgb::ONE), branch(t, Rgb::ZERO)]
    } else {
        let share = x.bsdf.diffuse_share(x.wo, x.bsdf.eval(x.wo, wl));
        [
            branch(Symbol::Reflect(Lobe::Diffuse), share),
            branch(Symbol::Reflect(Lobe::Glossy), Rgb::ONE - share),
        ]
    }
}

impl Integrator for PhotonMapper {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        let scene = ctx.scene;
        let t0 = std::time::Instant::now();
        let opts = |stream| TraceOptions {
            sampler: ctx.sampler,
            seed: ctx.seed,
            max_bounces: self.p.max_depth,
            stream,
            history: ctx.passes.is_some(),
        };
        let mut stats = Stats::default();
        let specular = scene.materials.iter().any(|m| !m.bsdf.has_smooth());
        let need_global = self.p.show_global_map || self.p.gather_rays > 0;
        let need_caustic = !self.p.show_global_map && specular && self.p.caustic_photons > 0;
        let (mut trace_secs, mut build_secs) = (0.0f64, 0.0f64);
        let mut build = |count: i64, keep, stream, phase| -> Result<PhotonMap> {
            let t = std::time::Instant::now();
            // a map cut short by the deadline leaves 3/4 of the time left to the rest: its
            // kd-tree build (about as long as the trace), the irradiance precompute and the
            // image
            let watch = ctx.watch(phase).share(0.25);
            let b = trace_photons_watched(scene, 0, count as u64, keep, &opts(stream), &watch)?;
            trace_secs += t.elapsed().as_secs_f64();
            stats.rays += b.rays;
            stats.bad_samples += b.bad;
            let t = std::time::Instant::now();
            let n = b.photons.len();
            let whole = ctx.watch(phase);
            let m = PhotonMap::new_checked(b, &|| whole.stop() && !whole.cancelled());
            build_secs += t.elapsed().as_secs_f64();
            // past the whole budget (a cancel lets it finish: the pixels stop at once)
            m.ok_or_else(|| {
                Error::Invalid(format!(
                    "{phase}: the time budget (`time`) ran out while building its kd-tree \
                     ({n} photons): raise the time budget or lower the photon count"
                ))
            })
        };
        let global = need_global
            .then(|| build(self.p.photons, Keep::All, GLOBAL_STREAM, GLOBAL_PHASE))
            .transpose()?;
        let caustic = need_caustic
            .then(|| {
                let phase = CAUSTIC_PHASE;
                build(self.p.caustic_photons, Keep::Caustic, CAUSTIC_STREAM, phase)
            })
            .transpose()?;
        let irradiance = match &global {
            Some(g)
                if self.p.precompute_irradiance
                    && ctx.passes.is_none()
                    && !self.p.show_global_map
                    && self.p.gather_rays > 0 =>
            {
                let max_r = if self.p.max_radius > 0.0 {
                    self.p.max_radius as f32
                } else {
                    f32::INFINITY
                };
                let what = "pm: precomputing irradiance";
                let k = self.p.nearest as usize;
                let watch = ctx.watch(what).share(0.5);
                IrradianceCache::build_watched(g, (4, k, max_r, self.kernel), &watch)
            }
            _ => None,
        };
        let photon_secs = t0.elapsed().as_secs_f64();
        let describe = |m: &Option<PhotonMap>, why: &str| match m {
            Some(m) => json!({"emitted": m.emitted(), "stored": m.len(), "bytes": m.bytes()}),
            None => json!(format!("not built: {why}")),
        };
        stats.method.insert(
            "global_map".into(),
            describe(&global, "show_global_map is off and gather_rays = 0"),
        );
        stats.method.insert(
            "caustic_map".into(),
            describe(
                &caustic,
                if self.p.show_global_map {
                    "show_global_map is on"
                } else if !specular {
                    "the scene has no specular surfaces (no L S+ D paths)"
                } else {
                    "caustic_photons = 0"
                },
            ),
        );
        stats
            .method
            .insert("photon_seconds".into(), json!(photon_secs));
        stats
            .method
            .insert("trace_seconds".into(), json!(trace_secs));
        stats
            .method
            .insert("build_seconds".into(), json!(build_secs));
        stats.method.insert(
            "kernel".into(),
            json!(crate::params::Choice::choice_name(&self.kernel)),
        );
        stats.method.insert(
            "irradiance_points".into(),
            json!(irradiance.as_ref().map_or(0, |i| i.len())),
        );
        if ctx.passes.is_some() && self.p.precompute_irradiance {
            stats.method.insert(
                "precompute_irradiance".into(),
                json!("off: light passes read each photon's path"),
            );
        }
        ctx.send(Event::Progress {
            fraction: 0.0,
            info: json!({"phase": "photons done", "seconds": photon_secs}),
        });
        let pass = Pass {
            p: &self.p,
            lookups: AtomicU64::new(0),
            lookup_nanos: AtomicU64::new(0),
            kernel: self.kernel,
            global,
            caustic,
            irradiance,
        };
        let st = run_pixels(&pass, ctx, film);
        stats.add(&st);
        stats.method.insert(
            "knn_lookups".into(),
            json!(pass.lookups.load(Ordering::Relaxed)),
        );
        stats.method.insert(
            "knn_thread_seconds".into(),
            json!(pass.lookup_nanos.load(Ordering::Relaxed) as f64 * 1e-9),
        );
        stats.passes = st.passes;
        Ok(stats)
    }

    fn shared_by_halves(&self) -> Option<&'static str> {
        Some(
            "the photon map is shared by both halves: its noise (and the kernel's blur) is not in the estimate",
        )
    }
    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }
    fn writes_passes(&self) -> bool {
        true
    }
}
