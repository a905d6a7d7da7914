//! `pbgi`'s camera pass. A path traces like `pt` (NEE + BSDF sampling, MIS,
//! Russian roulette); at a surface with a Lambertian lobe (Lambert,
//! Principled's diffuse layer) the diffuse part takes direct light at the
//! path's end ([`direct_light_at_end`]) and ρ_d(ωo)/π · E from the point
//! cloud's gather on the viewer's side; the rest of the BSDF (specular
//! layer, metal, glass) traces on. After [`MAX_GATHERS`] such vertices the
//! path traces the whole BSDF, as `pt`. `mode = ao`: A = 1 − occlusion of
//! the gather at the first hit (0 where camera rays escape).

use super::{PbgiMode, PbgiParams};
use crate::Rgb;
use crate::bsdf::Bsdf;
use crate::bsdf::Lobe;
use crate::film::PixelSample;
use crate::integrators::pixel::{PixelIntegrator, SampleJob};
use crate::lpe::Symbol;
use crate::lpe::path::first_surface_colors;
use crate::point_cloud::debug::LevelCounters;
use crate::point_cloud::{GatherOptions, Gathers, Layout, PointCloud, Raster, gather};
use crate::sampling::{Sampler, dims};
use crate::transport::passes::{CameraPasses, add_masked, direct_light_passes};
use crate::transport::{
    CameraRay, PathState, aov, camera_ray, direct_light_at_end, escaped_radiance,
};

const DIFFUSE: Symbol = Symbol::Reflect(Lobe::Diffuse);
use glam::Vec3;
use std::cell::RefCell;
use std::f32::consts::FRAC_1_PI;
use std::sync::atomic::{AtomicU64, Ordering};

/// Most diffuse vertices of one path that read the cloud.
pub const MAX_GATHERS: u32 = 2;

pub struct Pass<'a> {
    pub p: &'a PbgiParams,
    pub cloud: &'a PointCloud,
    pub layout: &'a Layout,
    pub levels: &'a LevelCounters,
    pub gathers: AtomicU64,
    pub gather_ns: AtomicU64,
}

thread_local! {
    static RASTER: RefCell<Option<Raster>> = const { RefCell::new(None) };
}

impl Pass<'_> {
    /// The gather at (p, n), timed and counted.
    fn gather_at(&self, p: Vec3, n: Vec3, what: Gathers) -> crate::point_cloud::Gathered {
        let opts = GatherOptions {
            max_solid_angle: self.p.max_solid_angle as f32,
            what,
        };
        let t = std::time::Instant::now();
        let g = RASTER.with(|r| {
            let mut r = r.borrow_mut();
            if r.as_ref().is_none_or(|x| x.cov.len() != self.layout.len()) {
                *r = Some(Raster::new(self.layout));
            }
            let raster = r.as_mut().expect("set above");
            gather(self.cloud, self.layout, raster, (p, n), opts)
        });
        self.gather_ns
            .fetch_add(t.elapsed().as_nanos() as u64, Ordering::Relaxed);
        self.gathers.fetch_add(1, Ordering::Relaxed);
        g
    }
}

impl PixelIntegrator for Pass<'_> {
    fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample {
        let (ctx, px, sampler, stats) = (job.ctx, job.px, job.sampler, job.stats);
        let scene = ctx.scene;
        let CameraRay { o, d, .. } = camera_ray(scene, px.as_vec2(), sampler);
        let mut path = PathState::new(o, d);
        let mut out = PixelSample::default();
        let mut l = Rgb::ZERO;
        let lights = &scene.lights;
        let max_depth = self.p.max_depth;
        let mut gathers = 0u32;
        // light passes (radiance mode): the path's place in each pass's expression
        let mut lp = ctx.passes.map(CameraPasses::new);
        let passes = job.passes;
        loop {
            stats.rays += 1;
            let Some(si) = path.intersect(scene) else {
                if path.depth == 0 {
                    aov::camera_miss(scene, &mut out);
                }
                if self.p.mode == PbgiMode::Radiance {
                    let e = path.beta * escaped_radiance(scene, path.o, path.d, path.prev);
                    l += e;
                    if let Some(lp) = &lp {
                        lp.add(Symbol::Background, e, passes);
                    }
                }
                break;
            };
            if path.depth == 0 {
                aov::first_hit(scene, &si, &mut out);
            }
            // the side of the surface the path arrives on
            let n_view = if si.ns.dot(path.d) > 0.0 {
                -si.ns
            } else {
                si.ns
            };
            if self.p.mode == PbgiMode::Ao {
                if si.material.is_some() {
                    let g = self.gather_at(si.p, n_view, Gathers::Occlusion);
                    self.levels.add(px, g.mean_level());
                    l = Vec3::splat(1.0 - g.occlusion);
                }
                break;
            }
            let e = path.beta * path.emitted(scene, &si);
            l += e;
            if let Some(lp) = &lp {
                lp.add(Symbol::Light, e, passes);
            }
            let Some(bsdf) = scene.bsdf(&si) else {
                break;
            };
            let mut bsdf: Bsdf = bsdf;
            if lp.is_some() && path.depth == 0 {
                first_surface_colors(&bsdf, path.shading_point(&si, &bsdf).wo, passes);
            }
            if max_depth >= 0 && path.depth + 1 >= max_depth {
                break;
            }
            if bsdf.is_black() {
                break;
            }
            let dim = dims::bounce(dims::CAMERA, path.depth);
            sampler.set_dimension(dim + dims::LIGHT_CHOICE);
            if gathers < MAX_GATHERS && bsdf.has_diffuse() {
                let rho = bsdf.diffuse_albedo(path.shading_point(&si, &bsdf).wo);
                let lambert = Bsdf::Lambert { albedo: rho };
                let xd = path.shading_point(&si, &lambert);
                if !lights.is_empty() {
                    let v =
                        path.beta * direct_light_at_end(scene, &xd, (&mut *sampler, dim), stats);
                    l += v;
                    if let Some(lp) = &lp {
                        lp.add_through(DIFFUSE, Symbol::Light, v, passes);
                    }
                }
                // indirect light is at least one segment longer
                if max_depth < 0 || path.depth + 2 < max_depth {
                    let g = self.gather_at(si.p, n_view, Gathers::Radiance);
                    if gathers == 0 && path.depth == 0 {
                        self.levels.add(px, g.mean_level());
                    }
                    let v = path.beta * rho * FRAC_1_PI * g.e;
                    l += v;
                    if let Some(lp) = &lp {
                        // indirect light of unknown path: one diffuse vertex more
                        add_masked(&lp.mask_through(&[DIFFUSE; 2], Symbol::Light), v, passes);
                    }
                }
                gathers += 1;
                match bsdf.without_diffuse() {
                    Some(rest) => bsdf = rest,
                    None => break,
                }
                sampler.set_dimension(dim + dims::LIGHT_CHOICE);
            }
            let x = path.shading_point(&si, &bsdf);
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
        out.radiance = l;
        out
    }
}
