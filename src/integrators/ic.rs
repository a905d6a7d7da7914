//! `ic`: irradiance caching (Ward 1988; Tabellion & Lamorlette 2004;
//! Křivánek & Gautron), as the lecture teaches it.
//!
//! A camera path gathers emission, direct light by next-event estimation
//! and the specular / glossy lobes by tracing on like `pt`; at the first
//! diffuse (Lambert) surface it adds ρ/π · E(p), the *indirect* irradiance,
//! from GetIrradiance(p): interpolated from the cache, or — where no record
//! is valid — from a new record (SampleHemisphere, M×N rays whose radiance
//! comes from the secondary estimator).
//!
//! The cache is filled before the image is rendered, deterministically
//! ([`fill`]): the camera's first sample of every pixel, coarse to fine,
//! in batches looked up in parallel against a frozen cache, the missing
//! records computed in parallel and inserted in pixel order. The render
//! itself (all samples, progressive, `pt`'s tiled driver) only reads the
//! cache; a sample that still finds no record computes one for itself and
//! drops it. Same seed, any thread count: the same image.
//!
//! The cache machinery (records, weights, octree, hemisphere, fill, file,
//! debug passes) is the shared structure [`crate::cache`], which AO caching
//! uses too; `ic`'s own: [`walk`] (the path tracer with a diffuse-surface
//! policy), [`final_pass`], [`secondary`], [`gather`].

pub mod final_pass;
pub mod gather;
pub mod secondary;
pub mod walk;

use super::pixel::run_pixels;
use super::{Context, Event, Integrator, Stats};
use crate::cache::debug::DebugCounters;
use crate::cache::hemisphere::Grid;
use crate::cache::{Cache, Query, file, fill, new_caches, record};
use crate::film::Film;
use crate::method_params;
use crate::sampling::dims;
use crate::transport::{CameraRay, camera_ray};
use crate::world::RenderScene;
use crate::{Result, invalid};
use gather::{Counters, Gatherer};
use glam::Vec3;
use secondary::{Secondary, SecondaryKind};
use serde_json::json;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use walk::{AtDiffuse, Limits, Walk, WalkOut};

method_params! {
    /// Irradiance caching.
    pub struct IcParams {
        /// Hemisphere rays per record, stratified M×N with N ≈ πM (the lecture's range is 500-5000; 512 measured best at equal time on the Principled Cornell box and sunlit room, where 1024 spent the time in the fill).
        rays: i64 = 512, [Some(8.0), Some(65536.0)];
        /// Hemisphere rays of a record made for a point the fill found only after a glossy bounce (a path's second or later diffuse-lobe vertex: its light reaches the image through a glossy layer of a few percent, so its noise matters less); the fill makes such records only where those of directly seen points leave gaps. 0 = `rays`.
        glossy_rays: i64 = 128, [Some(0.0), Some(65536.0)];
        /// Adaptive ray count: most passes of the M×N grid a record shoots (up to max_passes × rays). After each pass it shoots another while the standard deviation of its E (from pairs of neighbouring cells) exceeds record_noise × (E + its direct irradiance); 1 = every record shoots `rays`.
        max_passes: i64 = 1, [Some(1.0), Some(64.0)];
        /// For max_passes > 1: the standard deviation of a record's E aimed at, relative to E plus the direct irradiance there.
        record_noise: f64 = 0.05, [Some(0.0), Some(1.0)];
        /// Radiance of a hemisphere ray (emission at its hit is never counted).
        secondary: SecondaryKind = SecondaryKind::Path, {
            /// Direct light at the ray's hit only (one diffuse bounce).
            "direct" => SecondaryKind::Direct,
            /// Path tracing from the hit (all bounces).
            "path" => SecondaryKind::Path,
            /// Direct light plus a query into a second irradiance cache (multi-bounce; cache_levels deep).
            "cache" => SecondaryKind::Cache,
            /// Direct light plus the irradiance of a photon map of indirect light at the ray's first diffuse hit.
            "photon" => SecondaryKind::Photon,
        };
        /// For secondary = photon: photon paths emitted for the map of indirect light.
        photons: i64 = 200000, [Some(1.0), Some(1000000000.0)];
        /// For secondary = photon: photons in each irradiance estimate (k nearest, Epanechnikov kernel).
        photon_nearest: i64 = 64, [Some(1.0), Some(100000.0)];
        /// For secondary = cache: how many caches lie behind the primary one (the deepest uses direct light only).
        cache_levels: i64 = 2, [Some(1.0), Some(8.0)];
        /// kappa of Tabellion-Lamorlette's weight w = 1 - kappa max(d / clamp(2R, R_min, R_max), normal term): larger = denser records, less interpolation error.
        kappa: f64 = 1.0, [Some(0.01), Some(100.0)];
        /// R_min in pixel footprints at the record (stored per record in world units).
        r_min: f64 = 1.5, [Some(0.001), Some(1000000.0)];
        /// R_max in pixel footprints at the record (stored per record in world units); 0 = automatic: 40 for images 256 pixels wide or more, scaled down with narrower ones (10 at 64 wide), so small renders keep the record density of full-size ones.
        r_max: f64 = 0.0, [Some(0.0), Some(1000000.0)];
        /// Validity radius R from the hemisphere rays' distances.
        radius: record::RadiusRule = record::RadiusRule::Harmonic, {
            /// Harmonic mean of the distances (Ward's split-sphere bound).
            "harmonic" => record::RadiusRule::Harmonic,
            /// Smallest distance.
            "minimum" => record::RadiusRule::Minimum,
        };
        /// Limit R by the translation gradient: R <= E / |grad_t E| (luminance).
        gradient_limit: bool = true, [None, None];
        /// Interpolate with the translation and rotation gradients (Ward and Heckbert).
        gradients: bool = true, [None, None];
        /// Shrink each record's gradients by their noise, estimated from its even against its odd azimuth sectors (factor max(0, 1 - noise/gradient squared)); noisy gradients (path secondary, few rays) extrapolate less. Not with secondary = direct.
        shrink_gradients: bool = true, [None, None];
        /// Neighbour clamping of the validity radii (R_i <= R_j + |p_i - p_j|).
        neighbour_clamping: bool = true, [None, None];
        /// Maximum path length (pt's convention, -1 unbounded) of camera paths through non-diffuse surfaces and of secondary paths.
        max_depth: i64 = -1, [Some(-1.0), Some(100000.0)];
        /// Glossy chains (rough metal, rough glass, Principled's specular layer) at least this rough (their smallest GGX roughness) read the cache at the diffuse surface they reach; smoother ones path trace there, as a sharp reflection would show the cache's interpolation.
        cache_roughness: f64 = 0.3, [Some(0.0), Some(1.0)];
        /// Path length from which Russian roulette (by throughput) may end paths: camera paths, whose glossy rests (Principled's specular layer) would otherwise bounce on at a few percent throughput, and secondary paths, which the record averages. 2 = after the first bounce of the rest (pt uses 5).
        rr_depth: i64 = 2, [Some(1.0), Some(100000.0)];
        /// The same for the secondary paths of the hemisphere rays (secondary = path): roulette there adds noise to every record, which its rays then average.
        secondary_rr_depth: i64 = 3, [Some(1.0), Some(100000.0)];
        /// Cache file: loaded (and only read) if it exists, else written after filling. Reuse across frames of a static scene; delete it when the scene changes.
        cache_file: String = String::new(), [None, None];
        /// Test only: hemisphere rays count emission at their first hit (E then includes direct light from emitters; the image counts that twice).
        count_emission: bool = false, [None, None];
    }
}

pub struct Ic {
    p: IcParams,
    secondary: Secondary,
    radius: record::RadiusRule,
}

impl Ic {
    pub fn new(p: IcParams) -> Result<Ic> {
        let secondary = Secondary::new(p.secondary, p.cache_levels as u32);
        if p.r_max > 0.0 && p.r_max < p.r_min {
            return Err(invalid!(
                "ic: setting 'r_max' = {} must be >= r_min = {}",
                p.r_max,
                p.r_min
            ));
        }
        let radius = p.radius;
        Ok(Ic {
            p,
            secondary,
            radius,
        })
    }

    pub fn params(&self) -> &IcParams {
        &self.p
    }

    fn limits(&self) -> Limits {
        Limits {
            max_depth: self.p.max_depth,
            rr_depth: self.p.rr_depth,
        }
    }

    /// The hemisphere sampler for `scene` (also used by tests).
    pub fn gatherer<'a>(
        &self,
        scene: &'a RenderScene<'a>,
        ctx_sampler: crate::sampling::sampler::SamplerKind,
        seed: u64,
    ) -> Gatherer<'a> {
        let never = std::sync::atomic::AtomicBool::new(false);
        let watch = crate::budget::Watch::cancel_only(&never);
        // no memory limit: never an error
        self.gatherer_watched(scene, ctx_sampler, seed, &watch)
            .expect("an unlimited watch never refuses")
    }

    /// [`Self::gatherer`] whose photon map (`secondary=photon`) is traced under `watch`
    /// (memory budget, deadline, cancel).
    pub fn gatherer_watched<'a>(
        &self,
        scene: &'a RenderScene<'a>,
        ctx_sampler: crate::sampling::sampler::SamplerKind,
        seed: u64,
        watch: &crate::budget::Watch,
    ) -> Result<Gatherer<'a>> {
        let photons = if self.secondary == Secondary::Photon {
            // indirect light only: the endpoint's direct light is next-event estimation's
            let opts = crate::photon_map::TraceOptions {
                sampler: ctx_sampler,
                seed,
                max_bounces: self.p.max_depth,
                stream: 0x1c,
                history: false,
            };
            let batch = crate::photon_map::trace::trace_photons_watched(
                scene,
                0,
                self.p.photons as u64,
                crate::photon_map::Keep::Indirect,
                &opts,
                watch,
            )?;
            let rays = batch.rays;
            Some((
                std::sync::Arc::new(crate::photon_map::PhotonMap::new(batch)),
                self.p.photon_nearest as usize,
                rays,
            ))
        } else {
            None
        };
        Ok(Gatherer {
            scene,
            grid: Grid::for_rays(self.p.rays as u32),
            glossy_grid: Grid::for_rays(if self.p.glossy_rays > 0 {
                self.p.glossy_rays.max(8) as u32
            } else {
                self.p.rays as u32
            }),
            secondary: self.secondary,
            limits: Limits {
                rr_depth: self.p.secondary_rr_depth,
                ..self.limits()
            },
            cache_roughness: self.p.cache_roughness as f32,
            count_emission: self.p.count_emission,
            r_min_px: self.p.r_min as f32,
            r_max_px: crate::cache::r_max_pixels(
                self.p.r_max as f32,
                self.p.r_min as f32,
                scene.camera.width,
            ),
            radius: self.radius,
            gradient_limit: self.p.gradient_limit,
            shrink_gradients: self.p.shrink_gradients,
            passes: crate::cache::adaptive::Rule {
                max_passes: self.p.max_passes as u32,
                noise: self.p.record_noise as f32,
            },
            sampler: ctx_sampler,
            seed,
            photons,
        })
    }

    /// Empty caches over the scene's bounds, one per level.
    pub fn empty_caches(&self, scene: &RenderScene) -> Vec<Cache> {
        new_caches(
            scene,
            self.secondary.cache_count(),
            self.p.kappa as f32,
            self.p.gradients,
            self.p.neighbour_clamping,
        )
    }
}

impl Integrator for Ic {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        let scene = ctx.scene;
        let g = self.gatherer_watched(
            scene,
            ctx.sampler,
            ctx.seed,
            &ctx.watch("ic: the photon map of secondary=photon (`photons`)"),
        )?;
        let mut levels = self.empty_caches(scene);
        let mut acc = Counters {
            fill: vec![Default::default(); levels.len()],
            ..Default::default()
        };
        if let Some((_, _, rays)) = &g.photons {
            acc.stats.rays += rays; // the photon map's rays are the render's too
        }
        let t_fill = std::time::Instant::now();
        let file = (!self.p.cache_file.is_empty()).then(|| Path::new(&self.p.cache_file));
        let loaded = match file {
            Some(f) if f.exists() => {
                file::load(f, &mut levels, scene.camera.origin)?;
                true
            }
            _ => false,
        };
        // a session's records from an earlier render of this scene (the camera may have
        // moved): the fill below adds records only where they do not cover
        let kept_key = format!(
            "ic {} {}x{}",
            self.p.to_json(),
            scene.camera.width,
            scene.camera.height
        );
        let kept_records = match ctx.kept.and_then(|k| k.get(&kept_key)) {
            Some(b) if !loaded => {
                file::from_bytes(&b, &mut levels, scene.camera.origin, "the session's cache")?;
                levels.iter().map(|c| c.len()).sum::<usize>()
            }
            _ => 0,
        };
        if !loaded {
            ctx.send(Event::Progress {
                fraction: 0.0,
                info: json!({"phase": "ic: filling the cache"}),
            });
            // the fill's walks look for query points: no roulette before a path's last
            // possible endpoint (with `rr_depth` 2 they lost a third of the sunlit room's
            // records, and its mean moved by up to −4 % from seed to seed)
            let lim = Limits {
                rr_depth: self.p.rr_depth.max(walk::MAX_ENDPOINTS as i64 + 1),
                ..self.limits()
            };
            let queries = fill::camera_queries(
                ctx.sampler,
                ctx.seed,
                (film.full_width, film.full_height),
                &|px, pid, sampler, st| {
                    let CameraRay { o, d, .. } = camera_ray(scene, px.as_vec2(), sampler);
                    let walk = Walk {
                        scene,
                        count_first: true,
                        policy: AtDiffuse::Gather,
                        lim,
                        cache_roughness: self.p.cache_roughness as f32,
                        cache: None,
                        hemisphere: false,
                    };
                    let t =
                        walk.trace((o, d), (sampler, dims::CAMERA), pid, st, WalkOut::default());
                    t.endpoints()
                        .enumerate()
                        .map(|(k, e)| Query {
                            reflected: k > 0,
                            ..e.query
                        })
                        .collect::<Vec<_>>()
                },
                &mut acc.stats,
            );
            // points seen directly first (coarse to fine), then those found after a glossy
            // bounce: these make records only where the direct ones leave gaps
            let mut queries = queries;
            queries.sort_by_key(|q| q.reflected);
            // at most one record per query and cache level
            let record = std::mem::size_of::<crate::cache::record::Record>() as u64;
            let bytes = queries.len() as u64 * levels.len() as u64 * 2 * record;
            let how = format!(
                "{} queries × {} levels × 2 × {record} B",
                queries.len(),
                levels.len()
            );
            let what = "ic: the irradiance cache";
            ctx.memory
                .check(what, bytes, &how, "lower the image size")?;
            let (top, below) = levels.split_first_mut().expect("one cache at least");
            let kappa = top.kappa;
            let watch = ctx.watch("ic: filling the cache");
            let fs = fill::fill(
                top,
                &queries,
                &|q| g.spacing(q, kappa),
                &mut |qs| g.compute(below, 0, qs, &mut acc),
                &|| {
                    watch.tick(0, 0);
                    watch.stop()
                },
            );
            acc.fill[0].add(&fs);
            if let Some(f) = file
                && !ctx.cancelled()
            {
                file::save(f, &levels, scene.camera.origin)?;
            }
            // every record is valid, also those of a cancelled fill
            if let Some(k) = ctx.kept {
                k.put(&kept_key, file::to_bytes(&levels, scene.camera.origin));
            }
        }
        let fill_secs = t_fill.elapsed().as_secs_f64();
        let dbg = DebugCounters::new(film.crop);
        let pass = final_pass::FinalPass {
            ic: self,
            g: &g,
            levels: &levels,
            dbg: &dbg,
            misses_below: AtomicU64::new(0),
            computed: AtomicU64::new(0),
            lookup_ns: AtomicU64::new(0),
            lookups: AtomicU64::new(0),
            later_lookups: AtomicU64::new(0),
            later_misses: AtomicU64::new(0),
            smooth_chain: AtomicU64::new(0),
        };
        let mut stats = run_pixels(&pass, ctx, film);
        stats.add(&acc.stats);
        dbg.write(film, &scene.camera, &levels[0].records, "ic");
        let lookups = pass.lookups.load(Ordering::Relaxed);
        let mean_r = |c: &Cache| {
            if c.is_empty() {
                0.0
            } else {
                c.records.iter().map(|r| r.r as f64).sum::<f64>() / c.len() as f64
            }
        };
        let fills: Vec<serde_json::Value> = acc
            .fill
            .iter()
            .map(|f| json!({"queries": f.queries, "computed": f.computed, "inserted": f.inserted, "skipped": f.skipped}))
            .collect();
        let m = json!({
            "secondary": crate::params::Choice::choice_name(&self.p.secondary),
            "records": levels.iter().map(|c| c.len()).collect::<Vec<_>>(),
            "mean_radius": levels.iter().map(mean_r).collect::<Vec<_>>(),
            "octree_nodes": levels.iter().map(|c| c.octree_nodes()).collect::<Vec<_>>(),
            "grid": [g.grid.m, g.grid.n],
            "rays_per_record": g.grid.len(),
            "record_rays": acc.record_rays,
            "fill": fills,
            "fill_seconds": fill_secs,
            "loaded": loaded,
            "kept_records": kept_records,
            "final_pass_computed": pass.computed.load(Ordering::Relaxed),
            "deeper_cache_misses": acc.misses_below + pass.misses_below.load(Ordering::Relaxed),
            "lookups": lookups,
            "lookups_after_glossy": pass.later_lookups.load(Ordering::Relaxed),
            "path_traced_after_glossy": pass.later_misses.load(Ordering::Relaxed),
            "path_traced_smooth_chain": pass.smooth_chain.load(Ordering::Relaxed),
            "cache_roughness": self.p.cache_roughness,
            "lookup_seconds": pass.lookup_ns.load(Ordering::Relaxed) as f64 * 1e-9,
            "lookup_ns_mean": if lookups > 0 { pass.lookup_ns.load(Ordering::Relaxed) as f64 / lookups as f64 } else { 0.0 },
        });
        if let serde_json::Value::Object(o) = m {
            stats.method = o;
        }
        Ok(stats)
    }

    fn shared_by_halves(&self) -> Option<&'static str> {
        Some(
            "the cache records are shared by both halves: their noise and interpolation error are not in the estimate",
        )
    }
    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }
    fn writes_passes(&self) -> bool {
        true
    }
}

/// A record at (p, n) for `scene` with these settings, without a render
/// (for tests and teaching: gradients against analytic values).
pub fn record_at(
    scene: &RenderScene,
    params: &IcParams,
    p: Vec3,
    n: Vec3,
    seed: u64,
) -> Result<record::Record> {
    record_and_rays_at(scene, params, p, n, seed).map(|(r, _)| r)
}

/// [`record_at`], and the hemisphere rays the record shot (adaptive ray counts).
pub fn record_and_rays_at(
    scene: &RenderScene,
    params: &IcParams,
    p: Vec3,
    n: Vec3,
    seed: u64,
) -> Result<(record::Record, u64)> {
    let ic = Ic::new(params.clone())?;
    let g = ic.gatherer(scene, crate::sampling::sampler::SamplerKind::Sobol, seed);
    // a hit at p facing n (the scene's surface there is not needed)
    let si = crate::world::Interaction {
        p,
        t: 1.0,
        ng: n,
        ns: n,
        uv: glam::Vec2::ZERO,
        material: None,
        light: None,
        err: crate::geometry::HIT_ERROR * (p.abs().max_element() + 1.0),
        holdout: false,
        hit: crate::world::HitRef::NONE,
    };
    let q = Query::new(si, -n, scene.camera.pixel_footprint(p.length()), seed);
    let mut below = ic.empty_caches(scene);
    let mut acc = Counters::default();
    let rec = g.compute(&mut below[1..], 0, &[q], &mut acc).remove(0);
    Ok((rec, acc.record_rays))
}
