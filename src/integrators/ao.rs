//! `ao`: ambient occlusion A(p) = 1/π ∫ V(p, ω) cos θ dω, estimated with
//! cosine-weighted directions (so A is the mean visibility), on the side of
//! the surface that faces the camera. Camera rays that escape give 0.
//!
//! With `cache = true`, AO caching (the lecture's last irradiance-caching
//! slides): A is cached in records with the irradiance cache's machinery
//! (M×N stratified hemisphere with gradients, validity radius from the
//! occluder distances, Tabellion–Lamorlette weight, behind test, octree,
//! deterministic fill) and interpolated at every camera sample.

use super::pixel::{PixelIntegrator, SampleJob, run_pixels};
use super::{Context, Integrator, Stats};
use crate::Result;
use crate::bsdf::Frame;
use crate::film::{Film, PixelSample};
use crate::method_params;
use crate::sampling::{Sampler, warp};
use crate::scene::RayKind;
use crate::transport::{CameraRay, aov, camera_ray};
use glam::Vec3;

method_params! {
    /// Ambient occlusion.
    pub struct AoParams {
        /// Occluders farther than this (metres) are ignored; 0 = unbounded. With cache, a finite distance interpolates without translation gradients (their occluder-edge model does not hold at the distance limit).
        max_distance: f64 = 0.0, [Some(0.0), None];
        /// Occlusion rays per camera sample (without cache).
        samples: i64 = 1, [Some(1.0), Some(4096.0)];
        /// AO caching: interpolate A from cached records (irradiance-caching machinery).
        cache: bool = false, [None, None];
        /// With cache: hemisphere rays per record (M×N stratified).
        cache_rays: i64 = 256, [Some(8.0), Some(65536.0)];
        /// With cache: kappa of the Tabellion-Lamorlette weight (larger = denser records).
        kappa: f64 = 1.0, [Some(0.01), Some(100.0)];
        /// With cache: R_min in pixel footprints.
        r_min: f64 = 1.5, [Some(0.001), Some(1000000.0)];
        /// With cache: R_max in pixel footprints; 0 = automatic: 40 for images 256 pixels wide or more, scaled down with narrower ones (10 at 64 wide), so small renders keep the record density of full-size ones.
        r_max: f64 = 0.0, [Some(0.0), Some(1000000.0)];
        /// With cache: interpolate with translation and rotation gradients.
        gradients: bool = true, [None, None];
        /// With cache: shrink each record's gradients by their noise (even against odd azimuth sectors of its rays).
        shrink_gradients: bool = true, [None, None];
    }
}

pub struct AmbientOcclusion {
    p: AoParams,
}

impl AmbientOcclusion {
    pub fn new(p: AoParams) -> Self {
        AmbientOcclusion { p }
    }
}

impl PixelIntegrator for AmbientOcclusion {
    fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample {
        let (ctx, px, sampler, stats) = (job.ctx, job.px, job.sampler, job.stats);
        let scene = ctx.scene;
        let CameraRay { o, d, .. } = camera_ray(scene, px.as_vec2(), sampler);
        stats.rays += 1;
        let mut out = PixelSample::default();
        let Some(si) = scene.intersect(o, d, f32::INFINITY, RayKind::Camera) else {
            return out;
        };
        aov::first_hit(scene, &si, &mut out);
        // the hemisphere on the viewer's side
        let (ng, ns) = if si.ng.dot(d) > 0.0 {
            (-si.ng, -si.ns)
        } else {
            (si.ng, si.ns)
        };
        let frame = Frame::from_normal(ns);
        let tmax = if self.p.max_distance > 0.0 {
            self.p.max_distance as f32
        } else {
            f32::INFINITY
        };
        let n = self.p.samples as u32;
        let mut visible = 0u32;
        let mut count = 0u32;
        for _ in 0..n {
            let w = frame.to_world(warp::cosine_hemisphere(sampler.next_2d()));
            count += 1;
            if w.dot(ng) <= 0.0 {
                continue; // below the geometric surface: occluded by it
            }
            stats.rays += 1;
            if !scene.occluded_dir(si.spawn(w), w, tmax, None) {
                visible += 1;
            }
        }
        out.radiance = Vec3::splat(visible as f32 / count.max(1) as f32);
        out
    }
}

impl Integrator for AmbientOcclusion {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        if self.p.cache {
            if self.p.r_max > 0.0 && self.p.r_max < self.p.r_min {
                return Err(crate::invalid!(
                    "ao: setting 'r_max' = {} must be >= r_min = {}",
                    self.p.r_max,
                    self.p.r_min
                ));
            }
            return Ok(cached::render(&self.p, ctx, film));
        }
        Ok(run_pixels(self, ctx, film))
    }
    fn shared_by_halves(&self) -> Option<&'static str> {
        self.p.cache.then_some(
            "the AO cache records are shared by both halves: their error is not in the estimate",
        )
    }
    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }
}

/// AO caching.
mod cached {
    use super::AoParams;
    use crate::bsdf::Frame;
    use crate::cache::Cache;
    use crate::cache::debug::DebugCounters;
    use crate::cache::fill::fill;
    use crate::cache::hemisphere::{Grid, RaySample, estimate};
    use crate::cache::query::Query;
    use crate::cache::record::Record;
    use crate::cache::{file, fill::camera_queries, new_caches};
    use crate::film::{Film, PixelSample};
    use crate::integrators::pixel::{PixelIntegrator, SampleJob, run_pixels};
    use crate::integrators::{Context, Stats};
    use crate::sampling::Sampler;
    use crate::sampling::hash::mix64;
    use crate::sampling::sampler::SamplerKind;
    use crate::scene::RayKind;
    use crate::transport::{CameraRay, aov, camera_ray};
    use crate::world::RenderScene;
    use glam::Vec3;
    use rayon::prelude::*;
    use serde_json::json;
    use std::f32::consts::PI;

    struct Maker<'a> {
        scene: &'a RenderScene<'a>,
        grid: Grid,
        tmax: f32,
        r_min: f32,
        r_max: f32,
        shrink_gradients: bool,
        kind: SamplerKind,
        seed: u64,
    }

    impl Maker<'_> {
        /// A record of A at q: visibility 1/0 per ray, distance to the occluder.
        fn record(&self, q: &Query, stats: &mut Stats) -> Record {
            let frame = Frame::from_normal(q.n);
            let key = mix64(q.id ^ 0xa0);
            let s: Vec<RaySample> = (0..self.grid.len())
                .map(|i| {
                    let stream = (self.kind, key, self.seed);
                    let Some(w) = self.grid.ray(&frame, q.ng, i, stream).1 else {
                        // below the geometric surface: occluded by it, at no distance we know
                        return RaySample {
                            l: Vec3::ZERO,
                            dist: f32::INFINITY,
                        };
                    };
                    stats.rays += 1;
                    match self
                        .scene
                        .intersect(q.si.spawn(w), w, self.tmax, RayKind::Diffuse)
                    {
                        Some(h) => RaySample {
                            l: Vec3::ZERO,
                            dist: h.t,
                        },
                        // past max_distance the occlusion cannot change: the sphere of that
                        // radius bounds the record's validity as a surface there would
                        None => RaySample {
                            l: Vec3::ONE,
                            dist: self.tmax,
                        },
                    }
                })
                .collect();
            let mut est = estimate(self.grid, &frame, &s, self.shrink_gradients);
            // A = E / π (E of a unit-radiance sky)
            est.e /= PI;
            if self.tmax.is_finite() {
                // Ward-Heckbert's translation gradient takes every edge between an occluded
                // and an open cell for an occluder's silhouette, fixed in space. Within
                // max_distance most open cells are occluders farther than that, whose
                // boundary moves with p: the gradient then overestimates A near contacts
                // (+4.8 % on sunlit-room at 1 m, +2.3 % on the Cornell box at 0.3 m; without
                // it -1.0 % and -1.3 %).
                est.grad_t = [Vec3::ZERO; 3];
            }
            for g in est.grad_t.iter_mut().chain(est.grad_r.iter_mut()) {
                *g /= PI;
            }
            let r_px = (self.r_min, self.r_max);
            Record::for_query(q, &est, r_px, crate::cache::RadiusRule::Harmonic, true)
        }
    }

    struct Pass<'a> {
        maker: &'a Maker<'a>,
        cache: &'a Cache,
        dbg: &'a DebugCounters,
    }

    impl PixelIntegrator for Pass<'_> {
        fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample {
            let (ctx, px, sampler, stats) = (job.ctx, job.px, job.sampler, job.stats);
            let scene = ctx.scene;
            let CameraRay { film: fpos, o, d } = camera_ray(scene, px.as_vec2(), sampler);
            stats.rays += 1;
            let mut out = PixelSample::default();
            let Some(si) = scene.intersect(o, d, f32::INFINITY, RayKind::Camera) else {
                self.dbg.add(px, 0, false);
                return out;
            };
            aov::first_hit(scene, &si, &mut out);
            let pid = px.y as u64 * scene.camera.width as u64 + px.x as u64;
            let q = Query::new(si, d, scene.camera.pixel_footprint(si.p.length()), pid);
            out.radiance = match self.cache.interpolate(si.p, q.n) {
                Some(v) => {
                    self.dbg.add(px, v.used, false);
                    v.e
                }
                None => {
                    let mut q2 = q;
                    q2.id = mix64(
                        pid ^ mix64((fpos.x.to_bits() as u64) << 32 | fpos.y.to_bits() as u64),
                    );
                    self.dbg.add(px, 0, true);
                    self.maker.record(&q2, stats).e
                }
            };
            out
        }
    }

    pub fn render(p: &AoParams, ctx: &Context, film: &mut Film) -> Stats {
        let scene = ctx.scene;
        let maker = Maker {
            scene,
            grid: Grid::for_rays(p.cache_rays as u32),
            tmax: if p.max_distance > 0.0 {
                p.max_distance as f32
            } else {
                f32::INFINITY
            },
            r_min: p.r_min as f32,
            r_max: crate::cache::r_max_pixels(p.r_max as f32, p.r_min as f32, film.full_width),
            kind: ctx.sampler,
            seed: ctx.seed,
            shrink_gradients: p.shrink_gradients,
        };
        let mut cache = new_caches(scene, 1, p.kappa as f32, p.gradients, true).remove(0);
        // a render session's records of this scene (only the camera may have moved)
        let kept_key = format!(
            "ao {} {}x{}",
            p.to_json(),
            film.full_width,
            film.full_height
        );
        let origin = scene.camera.origin;
        let kept_records = match ctx.kept.and_then(|k| k.get(&kept_key)) {
            Some(b) => {
                let one = std::slice::from_mut(&mut cache);
                let _ = file::from_bytes(&b, one, origin, "the session's AO cache");
                cache.len()
            }
            None => 0,
        };
        let mut stats = Stats::default();
        let t0 = std::time::Instant::now();
        let queries = camera_queries(
            ctx.sampler,
            ctx.seed,
            (film.full_width, film.full_height),
            &|px, pid, sampler, st| {
                let CameraRay { o, d, .. } = camera_ray(scene, px.as_vec2(), sampler);
                st.rays += 1;
                let si = scene.intersect(o, d, f32::INFINITY, RayKind::Camera)?;
                Some(Query::new(
                    si,
                    d,
                    scene.camera.pixel_footprint(si.p.length()),
                    pid,
                ))
            },
            &mut stats,
        );
        let spacing = maker.r_max / p.kappa as f32;
        let mut record_stats = Stats::default();
        let fs = fill(
            &mut cache,
            &queries,
            &|q| spacing * q.footprint,
            &mut |qs| {
                let v: Vec<(Record, Stats)> = qs
                    .par_iter()
                    .map(|q| {
                        let mut st = Stats::default();
                        (maker.record(q, &mut st), st)
                    })
                    .collect();
                v.into_iter()
                    .map(|(r, st)| {
                        record_stats.add(&st);
                        r
                    })
                    .collect()
            },
            &|| ctx.cancelled(),
        );
        if let Some(k) = ctx.kept {
            k.put(
                &kept_key,
                file::to_bytes(std::slice::from_ref(&cache), origin),
            );
        }
        let fill_secs = t0.elapsed().as_secs_f64();
        let dbg = DebugCounters::new(film.crop);
        let pass = Pass {
            maker: &maker,
            cache: &cache,
            dbg: &dbg,
        };
        let mut out = run_pixels(&pass, ctx, film);
        out.add(&stats);
        out.add(&record_stats);
        dbg.write(film, &scene.camera, &cache.records, "ao");
        let m = json!({
            "records": cache.len(),
            "rays_per_record": maker.grid.len(),
            "record_rays": record_stats.rays,
            "fill": {"queries": fs.queries, "computed": fs.computed, "inserted": fs.inserted, "skipped": fs.skipped},
            "fill_seconds": fill_secs,
            "kept_records": kept_records,
        });
        if let serde_json::Value::Object(o) = m {
            out.method = o;
        }
        out
    }
}
