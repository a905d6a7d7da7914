//! Camera paths up to the first non-specular vertex (the "visible point" /
//! "hit point" of photon mapping): delta bounces (mirrors, smooth glass) are
//! followed by sampling the BSDF (one branch per path, chosen by its
//! weight); emission met on the way (and at the visible point itself) is
//! collected, since nothing else can count light seen through a specular
//! chain.

use crate::Rgb;
use crate::bsdf::{Bsdf, Frame};
use crate::film::PixelSample;
use crate::integrators::Stats;
use crate::render::scene::{Interaction, RenderScene};
use crate::sampling::Sampler;
use glam::{Vec2, Vec3};

/// Longest specular chain followed from the camera (and by final-gather rays).
pub const MAX_SPECULAR: usize = 32;
/// Sampler dimensions per specular bounce: lobe (1), direction (2).
pub const DIMS_PER_BOUNCE: u32 = 3;

/// The first non-specular vertex of a camera path.
#[derive(Clone, Copy, Debug)]
pub struct VisiblePoint {
    pub si: Interaction,
    pub bsdf: Bsdf,
    /// Unit direction toward the camera.
    pub wo: Vec3,
    /// Path throughput from the camera to here.
    pub beta: Rgb,
    /// Length of the path from the camera (for the pixel footprint).
    pub distance: f32,
}

/// A camera path's result.
#[derive(Clone, Copy, Debug, Default)]
pub struct EyePath {
    /// Emission seen along the specular chain, including at the visible point.
    pub le: Rgb,
    pub vp: Option<VisiblePoint>,
    /// AOVs of the first hit (radiance left at zero).
    pub aov: PixelSample,
}

/// Follow the ray (o, d) through delta bounces; dimensions from `dim0`.
/// With `emission` false, emitters met are not counted (final-gather rays:
/// that light is next-event estimation's or the caustic map's).
pub fn trace_eye(
    scene: &RenderScene,
    mut o: Vec3,
    mut d: Vec3,
    sampler: &mut Sampler,
    dim0: u32,
    emission: bool,
    stats: &mut Stats,
) -> EyePath {
    let mut out = EyePath::default();
    let mut beta = Rgb::ONE;
    let mut distance = 0.0f32;
    let lights = &scene.lights;
    for bounce in 0..=MAX_SPECULAR {
        stats.rays += 1;
        let Some(si) = scene.intersect(o, d, f32::INFINITY) else {
            if emission {
                for &e in &lights.infinite {
                    out.le += beta * lights.lights[e as usize].le(Vec3::ZERO, -d);
                }
            }
            break;
        };
        distance += si.t;
        if bounce == 0 {
            out.aov.depth = Some(si.t);
            out.aov.normal = si.ns;
            out.aov.albedo = scene.bsdf(&si).map_or(Vec3::ZERO, |b| b.albedo());
        }
        if emission && let Some(li) = si.light {
            out.le += beta * lights.lights[li as usize].le(si.ng, -d);
        }
        let Some(bsdf) = scene.bsdf(&si) else { break };
        if bsdf.has_smooth() {
            out.vp = Some(VisiblePoint {
                si,
                bsdf,
                wo: -d,
                beta,
                distance,
            });
            break;
        }
        if bounce == MAX_SPECULAR || bsdf.is_black() {
            break;
        }
        sampler.set_dimension(dim0 + DIMS_PER_BOUNCE * bounce as u32);
        let frame = Frame::from_normal(si.ns);
        let wo = frame.to_local(-d);
        let uc = sampler.next_1d();
        let Some(bs) = bsdf.sample(wo, uc, sampler.next_2d()) else {
            break;
        };
        let wi = frame.to_world(bs.wi);
        if wi.dot(si.ng) * bs.wi.z <= 0.0 || !(bs.pdf > 0.0) {
            break;
        }
        beta *= bs.f * (bs.wi.z.abs() / bs.pdf);
        if !(beta.max_element() > 0.0) || !beta.is_finite() {
            break;
        }
        o = si.spawn(wi);
        d = wi;
    }
    out
}

/// Width of a pixel's footprint at distance `t` along its camera ray
/// (the spread between neighbouring pixels' central rays).
pub fn pixel_footprint(scene: &RenderScene, film: Vec2, t: f32) -> f32 {
    let c = Vec2::splat(0.5);
    let (o0, d0) = scene.camera.generate_ray(film, c);
    let (o1, d1) = scene.camera.generate_ray(film + Vec2::new(1.0, 0.0), c);
    let (o2, d2) = scene.camera.generate_ray(film + Vec2::new(0.0, 1.0), c);
    let w = (o1 - o0).length() + t * (d1 - d0).length();
    let h = (o2 - o0).length() + t * (d2 - d0).length();
    w.max(h)
}
