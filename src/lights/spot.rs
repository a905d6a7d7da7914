//! Spot light: a point light whose intensity is cut to a cone around its
//! axis, with Cycles' smoothstep blend at the edge. A delta, like the point.

use super::LightSample;
use super::emit::{self, EmissionSample};
use super::point;
use crate::Rgb;
use crate::sampling::warp;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// Half-angle cone factor of a spot light for cos θ to its axis.
#[inline]
pub(super) fn falloff(cos: f32, cos_half: f32, smooth: f32) -> f32 {
    let t = cos - cos_half;
    if t <= 0.0 {
        return 0.0;
    }
    if smooth > 0.0 && t < smooth {
        let x = t / smooth;
        x * x * (3.0 - 2.0 * x)
    } else {
        1.0
    }
}

pub(super) fn power(intensity: Rgb, cos_half: f32) -> f32 {
    2.0 * PI * (1.0 - cos_half) * super::mean(intensity)
}

pub(super) fn sample_li(
    pos: Vec3,
    dir: Vec3,
    intensity: Rgb,
    cos_half: f32,
    smooth: f32,
    p: Vec3,
) -> Option<LightSample> {
    let (wi, d2) = point::toward(pos, p)?;
    let f = falloff((-wi).dot(dir), cos_half, smooth);
    if f <= 0.0 {
        return None;
    }
    Some(LightSample::from_point(intensity * (f / d2), wi, pos))
}

pub(super) fn sample_le(
    pos: Vec3,
    dir: Vec3,
    intensity: Rgb,
    cos_half: f32,
    smooth: f32,
    u_dir: Vec2,
) -> EmissionSample {
    let d = emit::cone_dir(dir, u_dir, cos_half);
    EmissionSample::from_point(
        pos,
        d,
        intensity * falloff(d.dot(dir), cos_half, smooth),
        warp::uniform_cone_pdf(cos_half),
    )
}

/// Densities of `sample_le` along `dir` (the cone about `axis`).
pub(super) fn pdf_le(axis: Vec3, cos_half: f32, dir: Vec3) -> (f32, f32) {
    (1.0, emit::cone_pdf(dir, axis, cos_half))
}
