//! Camera paths up to the first non-specular vertex (the "visible point" /
//! "hit point" of photon mapping, the receiver of instant radiosity): delta bounces (mirrors, smooth glass) are
//! followed by sampling the BSDF (one branch per path, chosen by its
//! weight); emission met on the way (and at the visible point itself) is
//! collected, since nothing else can count light seen through a specular
//! chain.
//!
//! A BSDF with both delta and non-delta lobes (Principled with a smooth
//! specular layer or coat over its diffuse base) is split, one branch per
//! path: with the probability q that its sampling picks a delta lobe the path
//! follows the delta lobes (weight / q), otherwise it stops here and the
//! visible point keeps the non-delta lobes (weight / (1 − q)). So the mirror
//! part of a mixed surface shows what it reflects.

use super::emission::unweighted_emission;
use super::{ShadingPoint, Stats, aov, sample_bsdf};
use crate::Rgb;
use crate::bsdf::{Bsdf, Lobe, Transport};
use crate::film::PixelSample;
use crate::lpe::{Symbol, Symbols};
use crate::sampling::Sampler;
use crate::sampling::dims::{MAX_SPECULAR, SPECULAR_BOUNCE};
use crate::scene::RayKind;
use crate::shader::nodes::view::PathDepth;
use crate::world::{Interaction, RenderScene};
use glam::Vec3;

/// The first non-specular vertex of a camera path.
#[derive(Clone, Debug)]
pub struct VisiblePoint {
    pub si: Interaction,
    pub bsdf: Bsdf,
    /// Unit direction toward the camera.
    pub wo: Vec3,
    /// Path throughput from the camera to here.
    pub beta: Rgb,
    /// Length of the path from the camera (for the pixel footprint).
    pub distance: f32,
    /// Specular scatterings before it (0: seen directly by the camera).
    pub bounces: u32,
    /// Their symbols, in camera order (light passes).
    pub chain: Symbols,
}

/// A camera path's result.
#[derive(Clone, Debug, Default)]
pub struct EyePath {
    /// Emission seen along the specular chain, including at the visible point.
    pub le: Rgb,
    pub vp: Option<VisiblePoint>,
    /// AOVs of the first hit (radiance left at zero).
    pub aov: PixelSample,
}

/// Follow the ray (o, d) through delta bounces; dimensions from `dim0`; `depth`: where the
/// ray stands on its camera path (Light Path's depths; zero for a camera ray).
/// With `emission` false, emitters met are not counted (final-gather rays:
/// that light is next-event estimation's or the caustic map's).
pub fn trace_eye(
    scene: &RenderScene,
    (o, d, depth): (Vec3, Vec3, PathDepth),
    sampler: &mut impl Sampler,
    dim0: u32,
    emission: bool,
    stats: &mut Stats,
) -> EyePath {
    trace_eye_with(
        scene,
        (o, d, depth),
        sampler,
        dim0,
        emission,
        stats,
        &mut |_, _, _| {},
    )
}

/// [`trace_eye`], telling `emitted` each emission it counts with the chain before it and
/// the emitter's symbol (light passes).
pub fn trace_eye_with(
    scene: &RenderScene,
    (mut o, mut d, mut depth): (Vec3, Vec3, PathDepth),
    sampler: &mut impl Sampler,
    dim0: u32,
    emission: bool,
    stats: &mut Stats,
    emitted: &mut impl FnMut(Symbols, Symbol, Rgb),
) -> EyePath {
    let mut out = EyePath::default();
    let mut chain = Symbols::new(false);
    let mut beta = Rgb::ONE;
    let mut distance = 0.0f32;
    // a camera ray, or a final-gather ray (taken as diffuse)
    let mut kind = if depth.depth == 0 {
        RayKind::Camera
    } else {
        RayKind::Diffuse
    };
    for bounce in 0..=MAX_SPECULAR {
        stats.rays += 1;
        let Some(mut si) = scene.intersect(o, d, f32::INFINITY, kind) else {
            if emission {
                let e = beta * unweighted_emission(scene, None, d);
                out.le += e;
                emitted(chain, Symbol::Background, e);
            }
            break;
        };
        si.on_path(depth);
        distance += si.t;
        if bounce == 0 {
            aov::first_hit(scene, &si, &mut out.aov);
        }
        if emission && si.light.is_some() {
            let e = beta * unweighted_emission(scene, Some(&si), d);
            out.le += e;
            emitted(chain, Symbol::Light, e);
        }
        let Some(mut bsdf) = scene.bsdf(&si) else {
            break;
        };
        sampler.set_dimension(dim0 + SPECULAR_BOUNCE * bounce as u32);
        let mut uc;
        if bsdf.has_smooth() {
            let q = bsdf.delta_probability(ShadingPoint::new(&si, &bsdf, d).wo);
            uc = if q > 0.0 { sampler.next_1d() } else { 1.0 };
            if uc >= q {
                let smooth = if q > 0.0 { bsdf.only_smooth() } else { None };
                out.vp = Some(VisiblePoint {
                    si,
                    bsdf: smooth.unwrap_or(bsdf),
                    wo: -d,
                    beta: beta / (1.0 - q),
                    distance,
                    bounces: bounce as u32,
                    chain,
                });
                break;
            }
            // the delta branch: uc / q picks among the delta lobes
            let Some(delta) = bsdf.only_delta() else {
                break;
            };
            bsdf = delta;
            beta /= q;
            uc /= q;
        } else {
            uc = sampler.next_1d();
        }
        if bounce == MAX_SPECULAR || bsdf.is_black() {
            break;
        }
        let x = ShadingPoint::new(&si, &bsdf, d);
        let u = sampler.next_2d();
        let Some(s) = sample_bsdf(&x, uc, u, Transport::Radiance) else {
            break;
        };
        beta *= s.weight;
        if !(beta.max_element() > 0.0) || !beta.is_finite() {
            break;
        }
        kind = s.kind(&x);
        depth = s.depth_after(&x);
        chain.push_back(Symbol::scatter(Lobe::Singular, x.wo.z * s.bs.wi.z < 0.0));
        o = si.spawn(s.wi);
        d = s.wi;
    }
    out
}

/// The camera path of a sample through pixel corner `px` (full frame): the camera ray
/// (dimensions 0–3: film and lens), then its specular chain from [`dims::CAMERA`], counting
/// the emission it meets.
pub fn camera_path(
    scene: &RenderScene,
    px: glam::UVec2,
    sampler: &mut impl Sampler,
    stats: &mut Stats,
) -> EyePath {
    camera_path_with(scene, px, sampler, stats, &mut |_, _, _| {})
}

/// [`camera_path`], telling `emitted` each emission it counts ([`trace_eye_with`]).
pub fn camera_path_with(
    scene: &RenderScene,
    px: glam::UVec2,
    sampler: &mut impl Sampler,
    stats: &mut Stats,
    emitted: &mut impl FnMut(Symbols, Symbol, Rgb),
) -> EyePath {
    let super::CameraRay { o, d, .. } = super::camera_ray(scene, px.as_vec2(), sampler);
    let dim = crate::sampling::dims::CAMERA;
    trace_eye_with(
        scene,
        (o, d, PathDepth::default()),
        sampler,
        dim,
        true,
        stats,
        emitted,
    )
}
