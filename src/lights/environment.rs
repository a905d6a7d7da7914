//! Environment light: radiance from every direction, constant or times a
//! lat-long map (`envmap::EnvMap`, importance-sampled). Emitted rays start on
//! a disk of the scene's bounding radius, outside the scene.

use super::LightSample;
use super::emit::{self, EmissionSample};
use super::envmap::EnvMap;
use crate::Rgb;
use crate::sampling::warp;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;
use std::sync::Arc;

type Map = Option<Arc<EnvMap>>;

pub(super) fn power(radiance: Rgb, radius: f32, map: &Map) -> f32 {
    let mean = map.as_ref().map_or(Rgb::ONE, |e| e.mean);
    PI * radius * radius * 4.0 * PI * super::mean(radiance * mean)
}

/// Radiance arriving from direction `toward` (toward the environment).
pub(super) fn li(radiance: Rgb, map: &Map, toward: Vec3) -> Rgb {
    match map {
        Some(e) => radiance * e.eval(toward),
        None => radiance,
    }
}

/// Solid-angle density of `sample_dir` for `toward`.
pub(super) fn pdf_dir(map: &Map, toward: Vec3) -> f32 {
    map.as_ref()
        .map_or(warp::UNIFORM_SPHERE_PDF, |e| e.pdf(toward))
}

/// A direction toward the environment, its density and the radiance from it.
fn sample_dir(radiance: Rgb, map: &Map, u: Vec2) -> Option<(Vec3, f32, Rgb)> {
    let (w, pdf) = match map {
        Some(e) => e.sample(u)?,
        None => (warp::uniform_sphere(u), warp::UNIFORM_SPHERE_PDF),
    };
    Some((w, pdf, li(radiance, map, w)))
}

pub(super) fn sample_li(radiance: Rgb, map: &Map, u: Vec2) -> Option<LightSample> {
    let (wi, pdf, li) = sample_dir(radiance, map, u)?;
    Some(LightSample::from_infinity(li, wi, pdf, false))
}

pub(super) fn sample_le(
    radiance: Rgb,
    radius: f32,
    map: &Map,
    u_pos: Vec2,
    u_dir: Vec2,
    scene_center: Vec3,
) -> Option<EmissionSample> {
    // a direction into the scene, then a point on the disk of the
    // bounding sphere's radius facing it, outside the scene
    let (toward, pdf_dir, le) = sample_dir(radiance, map, u_dir)?;
    let dir = -toward;
    Some(EmissionSample::from_infinity(
        scene_center,
        radius,
        dir,
        le,
        pdf_dir,
        u_pos,
    ))
}

pub(super) fn pdf_le(radius: f32, map: &Map, dir: Vec3) -> (f32, f32) {
    (emit::disk_pdf(radius), pdf_dir(map, -dir))
}
