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

use crate::bsdf::Transport;
use crate::film::{Film, PixelSample};
use crate::integrators::pixel::{PixelIntegrator, SampleJob, run_pixels};
use crate::integrators::{Context, Event, Integrator, Stats};
use crate::method_params;
use crate::photon_map::estimate::{PhotonMap, SurfacePoint};
use crate::photon_map::irradiance::IrradianceCache;
use crate::photon_map::kdtree::KnnScratch;
use crate::photon_map::kernel::Kernel;
use crate::photon_map::trace::{Keep, TraceOptions, trace_photons_watched};
use crate::sampling::{Sampler, dims};
use crate::transport::{ShadingPoint, direct_light_unweighted, sample_bsdf};
use crate::transport::{camera_path, trace_eye};
use crate::{Result, Rgb};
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
        /// Final gathering reads irradiance precomputed at every 4th photon on Lambertian surfaces (Christensen 1999; faster, slightly blurrier); off = a full k-nearest estimate per gather ray.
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
        let t = std::time::Instant::now();
        let l = map.radiance_knn(
            x,
            self.p.nearest as usize,
            self.max_r(),
            self.kernel,
            scratch,
        );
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
        let eye = camera_path(scene, px, sampler, stats);
        let mut out = eye.aov;
        let mut l = eye.le;
        let mut scratch = KnnScratch::default();
        if let Some(vp) = &eye.vp {
            let x = SurfacePoint::visible(vp);
            if self.p.show_global_map {
                if let Some(g) = &self.global {
                    l += vp.beta * self.estimate(g, &x, &mut scratch);
                }
            } else {
                sampler.set_dimension(dims::VISIBLE_NEE);
                let ul = sampler.next_1d();
                let u = (ul, sampler.next_2d());
                l += vp.beta * direct_light_unweighted(scene, &vp.si, &vp.bsdf, vp.wo, u, stats);
                if let Some(c) = &self.caustic {
                    l += vp.beta * self.estimate(c, &x, &mut scratch);
                }
                if let Some(g) = &self.global {
                    l += vp.beta * self.final_gather(ctx, vp, g, sampler, stats, &mut scratch);
                }
            }
        }
        out.radiance = l;
        out
    }
}

impl Pass<'_> {
    /// Indirect light at the visible point: the mean over gather rays of
    /// f·cos/pdf times the global map's estimate where each ray lands.
    fn final_gather(
        &self,
        ctx: &Context,
        vp: &crate::transport::VisiblePoint,
        global: &PhotonMap,
        sampler: &mut impl Sampler,
        stats: &mut Stats,
        scratch: &mut KnnScratch,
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
                vp.si.spawn(wi),
                wi,
                sampler,
                dim + 4,
                false,
                stats,
            );
            if let Some(y) = &hit.vp {
                let x = SurfacePoint::visible(y);
                let l = match &self.irradiance {
                    // the diffuse lobe from the precomputed irradiance, the rest of the
                    // BSDF (a Principled specular layer) from the full estimate
                    Some(ic) if y.bsdf.has_diffuse() => {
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
                                        &SurfacePoint { bsdf: &r, ..x },
                                        scratch,
                                    ),
                                    _ => Rgb::ZERO,
                                };
                                rho * (e * std::f32::consts::FRAC_1_PI) + rest
                            }
                            // no precomputed point nearby faces this way (the nearest lie
                            // on the other side of a thin wall): the full estimate
                            None => self.estimate(global, &x, scratch),
                        }
                    }
                    _ => self.estimate(global, &x, scratch),
                };
                sum += w * y.beta * l;
            }
        }
        if n > 0 { sum / n as f32 } else { Rgb::ZERO }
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
            history: false,
        };
        let mut stats = Stats::default();
        let specular = scene.materials.iter().any(|m| !m.bsdf.has_smooth());
        let need_global = self.p.show_global_map || self.p.gather_rays > 0;
        let need_caustic = !self.p.show_global_map && specular && self.p.caustic_photons > 0;
        let (mut trace_secs, mut build_secs) = (0.0f64, 0.0f64);
        let mut build = |count: i64, keep, stream, phase| -> Result<PhotonMap> {
            let t = std::time::Instant::now();
            // a map cut short by the deadline leaves 3/4 of the time left to the rest: its
            // kd-tree build (not watched, about as long as the trace), the irradiance
            // precompute and the image
            let watch = ctx.watch(phase).share(0.25);
            let b = trace_photons_watched(scene, 0, count as u64, keep, &opts(stream), &watch)?;
            trace_secs += t.elapsed().as_secs_f64();
            stats.rays += b.rays;
            stats.bad_samples += b.bad;
            let t = std::time::Instant::now();
            let m = PhotonMap::new(b);
            build_secs += t.elapsed().as_secs_f64();
            Ok(m)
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
}
