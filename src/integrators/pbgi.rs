//! `pbgi`: point-based global illumination (Bunnell 2005; Christensen 2008,
//! Pixar tech memo #08-01; Ritschel et al. 2009), as the lecture teaches it.
//!
//! Before the image: surfels over every diffuse surface at a density tied
//! to the camera, lit by next-event estimation; an octree of clusters with
//! spherical-harmonic projected area and power; `bounces` by gathering at
//! the surfels ([`crate::point_cloud`]). The image: a camera path traces
//! like `pt` ([`walk`]); at a surface with a diffuse lobe the diffuse part
//! takes direct light by NEE and ρ/π · E from a micro-rasterised gather of
//! the cloud, the rest of the BSDF traces on. `mode = ao`: the same
//! rasteriser with coverage only, A = 1 − occlusion (Bunnell's purpose).
//!
//! Biased (the cloud's discretisation, the SH clusters, the raster) and
//! consistent only as spacing, `max_solid_angle` → 0 and `raster_res` → ∞.
//! The cloud is built once and shared by both halves of the error estimate.

pub mod teach;
pub mod walk;

use super::pixel::run_pixels;
use super::{Context, Event, Integrator, Stats};
use crate::Result;
use crate::film::Film;
use crate::method_params;
use crate::point_cloud::bounce::{self, Bounces};
use crate::point_cloud::debug::LevelCounters;
use crate::point_cloud::light::light_surfels;
use crate::point_cloud::{Density, GatherOptions, Gathers, Layout, PointCloud};
use serde_json::json;
use std::sync::atomic::{AtomicU64, Ordering};

/// What the image shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PbgiMode {
    Radiance,
    Ao,
}

method_params! {
    /// Point-based global illumination.
    pub struct PbgiParams {
        /// What the image shows.
        mode: PbgiMode = PbgiMode::Radiance, {
            /// Global illumination: emission, direct light by NEE, indirect diffuse light from the point cloud, glossy/specular traced.
            "radiance" => PbgiMode::Radiance,
            /// Point-based ambient occlusion A = 1 - occlusion from the same rasteriser (comparable with ao).
            "ao" => PbgiMode::Ao,
        };
        /// Surfel spacing in pixel footprints at each triangle's nearest distance from the camera (about one surfel per spacing^2 pixels of projected area); capped at the scene radius / 24 so unseen surfaces keep points.
        point_spacing: f64 = 2.0, [Some(0.05), Some(1000.0)];
        /// Most surfel sample points (each gives two surfels, one per side); the spacing grows everywhere to stay below it.
        max_points: i64 = 1000000, [Some(1.0), Some(100000000.0)];
        /// Light samples per surfel for its direct light (next-event estimation, all lights and the environment).
        light_samples: i64 = 16, [Some(1.0), Some(65536.0)];
        /// A node of the octree subtending less than this solid angle (steradians) is drawn as one cluster from its spherical harmonics; larger ones are opened.
        max_solid_angle: f64 = 0.03, [Some(0.0), Some(6.3)];
        /// Pixels across the hemicube's top face (the side faces are res x res/2); rounded up to even.
        raster_res: i64 = 12, [Some(2.0), Some(256.0)];
        /// Indirect bounces: 0 = automatic (iterate the cloud until one more bounce changes its power by less than `tolerance`), 1 = one indirect bounce (the cloud holds direct light only, as the memo), n = n bounces.
        bounces: i64 = 0, [Some(0.0), Some(1000.0)];
        /// With bounces = 0: stop iterating when the cloud's power grows by less than this fraction.
        tolerance: f64 = 0.001, [Some(0.0), Some(1.0)];
        /// Maximum path length (pt's convention, -1 unbounded) of camera paths through non-diffuse surfaces.
        max_depth: i64 = -1, [Some(-1.0), Some(100000.0)];
        /// Path length from which Russian roulette may end paths.
        rr_depth: i64 = 5, [Some(1.0), Some(100000.0)];
        /// Teaching: with raster_y, the full-frame pixel (x, y from the top) whose first hit's raster goes into the report (method_stats.raster; penumbra.teaching.pbgi_raster); -1 = none.
        raster_x: i64 = -1, [Some(-1.0), Some(1000000.0)];
        /// Teaching: the pixel's y (from the top); -1 = none.
        raster_y: i64 = -1, [Some(-1.0), Some(1000000.0)];
    }
}

pub struct Pbgi {
    p: PbgiParams,
}

impl Pbgi {
    pub fn new(p: PbgiParams) -> Self {
        Pbgi { p }
    }

    pub fn params(&self) -> &PbgiParams {
        &self.p
    }

    pub fn layout(&self) -> Layout {
        Layout::new(self.p.raster_res as usize)
    }

    /// The lit cloud for `scene` with these settings (also for tests and teaching), its
    /// bounce log and its counters.
    pub fn cloud(
        &self,
        ctx: &Context,
    ) -> (PointCloud, bounce::BounceLog, Stats, serde_json::Value) {
        let scene = ctx.scene;
        let t0 = std::time::Instant::now();
        let density = Density {
            spacing_px: self.p.point_spacing as f32,
            max_points: self.p.max_points as u64,
        };
        let mut surfels = crate::point_cloud::surfel::sample(scene, density, ctx.seed);
        let t_sample = t0.elapsed().as_secs_f64();
        let mut stats = Stats::default();
        let radiance = self.p.mode == PbgiMode::Radiance;
        if radiance {
            stats.add(&light_surfels(
                scene,
                &mut surfels,
                self.p.light_samples as u32,
                (ctx.sampler, ctx.seed),
                &ctx.watch("pbgi: lighting the point cloud").share(0.5),
            ));
        }
        let t_light = t0.elapsed().as_secs_f64() - t_sample;
        let t1 = std::time::Instant::now();
        let mut cloud = PointCloud::from_surfels(surfels);
        let t_octree = t1.elapsed().as_secs_f64();
        let log = if radiance {
            let b = match self.p.bounces {
                0 => Bounces::Converged(self.p.tolerance),
                n => Bounces::Fixed(n as u32),
            };
            // bounces cut short by the deadline leave the rest of the time to the image
            let watch = ctx
                .watch("pbgi: bouncing light in the point cloud")
                .share(0.5);
            let angle = self.p.max_solid_angle as f32;
            bounce::iterate(&mut cloud, &self.layout(), angle, b, &watch)
        } else {
            bounce::BounceLog::default()
        };
        let info = json!({
            "surfels": cloud.surfels.len(),
            "points": cloud.surfels.len() / 2,
            "octree_nodes": cloud.octree.nodes.len(),
            "octree_depth": cloud.octree.depth(),
            "bytes": cloud.bytes(),
            "bytes_per_surfel": if cloud.surfels.is_empty() { 0.0 } else { cloud.bytes() as f64 / cloud.surfels.len() as f64 },
            "sample_seconds": t_sample,
            "light_seconds": t_light,
            "octree_seconds": t_octree,
            "bounce_iterations": log.power.len().saturating_sub(1),
            "bounces": if radiance { log.power.len() } else { 0 },
            "cloud_power": log.power,
            "bounce_gathers": log.gathers,
            "bounce_seconds": log.seconds,
        });
        (cloud, log, stats, info)
    }
}

impl Integrator for Pbgi {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        ctx.send(Event::Progress {
            fraction: 0.0,
            info: json!({"phase": "pbgi: building the point cloud"}),
        });
        // the cloud caps itself at max_points (two surfels each) plus its octree
        let per = 2 * (std::mem::size_of::<crate::point_cloud::surfel::Surfel>() as u64 + 64);
        let how = format!("{} points × {per} B", self.p.max_points);
        let what = "pbgi: the point cloud (`max_points`)";
        let bytes = self.p.max_points as u64 * per;
        ctx.memory.check(what, bytes, &how, "lower max_points")?;
        let (cloud, _, cloud_stats, info) = self.cloud(ctx);
        let layout = self.layout();
        let levels = LevelCounters::new(film.crop);
        let pass = walk::Pass {
            p: &self.p,
            cloud: &cloud,
            layout: &layout,
            levels: &levels,
            gathers: AtomicU64::new(0),
            gather_ns: AtomicU64::new(0),
        };
        let t = std::time::Instant::now();
        let mut stats = run_pixels(&pass, ctx, film);
        let render_secs = t.elapsed().as_secs_f64();
        stats.add(&cloud_stats);
        levels.write(film, &cloud, &ctx.scene.camera);
        let gathers = pass.gathers.load(Ordering::Relaxed);
        let gather_secs = pass.gather_ns.load(Ordering::Relaxed) as f64 * 1e-9;
        let mut m = info;
        m["gathers"] = json!(gathers);
        m["gather_seconds"] = json!(gather_secs);
        m["gathers_per_second"] = json!(if gather_secs > 0.0 {
            gathers as f64 / gather_secs
        } else {
            0.0
        });
        m["render_seconds"] = json!(render_secs);
        m["mode"] = json!(crate::params::Choice::choice_name(&self.p.mode));
        if self.p.raster_x >= 0 && self.p.raster_y >= 0 {
            let what = match self.p.mode {
                PbgiMode::Radiance => Gathers::Radiance,
                PbgiMode::Ao => Gathers::Occlusion,
            };
            let opts = GatherOptions {
                max_solid_angle: self.p.max_solid_angle as f32,
                what,
            };
            let px = (self.p.raster_x as u32, self.p.raster_y as u32);
            m["raster"] = teach::raster_of_pixel(ctx.scene, &cloud, &layout, px, opts);
        }
        if let serde_json::Value::Object(o) = m {
            stats.method = o;
        }
        Ok(stats)
    }

    fn shared_by_halves(&self) -> Option<&'static str> {
        Some(
            "the point cloud (surfels, their direct light and bounces) is shared by both halves: its discretisation and noise are not in the estimate",
        )
    }

    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }
    /// Light passes in radiance mode (`mode = ao` renders occlusion, not light).
    fn writes_passes(&self) -> bool {
        self.p.mode == PbgiMode::Radiance
    }
}
