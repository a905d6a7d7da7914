//! Distant (sun) light: irradiance along `dir` from infinity, either a delta
//! (cos_half = 1) or spread uniformly over a disc of half-angle cos_half.
//! Emitted rays start on a disk behind the scene's bounding sphere.

use super::LightSample;
use super::emit::{self, EmissionSample};
use crate::Rgb;
use crate::sampling::warp;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

pub(super) fn power(irradiance: Rgb, radius: f32) -> f32 {
    PI * radius * radius * super::mean(irradiance)
}

#[inline]
pub(super) fn is_delta(cos_half: f32) -> bool {
    cos_half >= 1.0
}

/// Radiance of a sun disc (irradiance spread over its cone).
#[inline]
fn radiance(irradiance: Rgb, cos_half: f32) -> Rgb {
    let sin2 = (1.0 - cos_half * cos_half).max(1e-12);
    irradiance / (PI * sin2)
}

/// `w` (the way light travels) lies in the disc around `dir` of a non-delta sun.
#[inline]
fn in_disc(w: Vec3, dir: Vec3, cos_half: f32) -> bool {
    cos_half < 1.0 && w.dot(dir) >= cos_half
}

pub(super) fn sample_li(dir: Vec3, irradiance: Rgb, cos_half: f32, u: Vec2) -> Option<LightSample> {
    if is_delta(cos_half) {
        return Some(LightSample::from_infinity(irradiance, -dir, 1.0, true));
    }
    Some(LightSample::from_infinity(
        radiance(irradiance, cos_half),
        emit::cone_dir(-dir, u, cos_half),
        warp::uniform_cone_pdf(cos_half),
        false,
    ))
}

pub(super) fn pdf_li(dir: Vec3, cos_half: f32, wi: Vec3) -> f32 {
    if in_disc(-wi, dir, cos_half) {
        warp::uniform_cone_pdf(cos_half)
    } else {
        0.0
    }
}

pub(super) fn le(dir: Vec3, irradiance: Rgb, cos_half: f32, w_out: Vec3) -> Rgb {
    if in_disc(w_out, dir, cos_half) {
        radiance(irradiance, cos_half)
    } else {
        Rgb::ZERO
    }
}

pub(super) fn sample_le(
    dir: Vec3,
    irradiance: Rgb,
    cos_half: f32,
    radius: f32,
    u_pos: Vec2,
    u_dir: Vec2,
    scene_center: Vec3,
) -> EmissionSample {
    let (d, pdf_dir, le) = if is_delta(cos_half) {
        (dir, 1.0, irradiance)
    } else {
        let d = emit::cone_dir(dir, u_dir, cos_half);
        (
            d,
            warp::uniform_cone_pdf(cos_half),
            radiance(irradiance, cos_half),
        )
    };
    EmissionSample::from_infinity(scene_center, radius, d, le, pdf_dir, u_pos)
}

/// Densities of `sample_le` along `dir` (`d`: the sun's direction).
pub(super) fn pdf_le(d: Vec3, cos_half: f32, radius: f32, dir: Vec3) -> (f32, f32) {
    let pdf_dir = if is_delta(cos_half) {
        1.0
    } else {
        emit::cone_pdf(dir, d, cos_half)
    };
    (emit::disk_pdf(radius), pdf_dir)
}
