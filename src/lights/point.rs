//! Point light: intensity `I` (W/sr) from a position, the same in every
//! direction. A delta: never hit, so no `le` and a zero `pdf_li`.

use super::LightSample;
use super::emit::EmissionSample;
use crate::Rgb;
use crate::sampling::warp;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

pub(super) fn power(intensity: Rgb) -> f32 {
    4.0 * PI * super::mean(intensity)
}

/// Unit direction from `p` toward `pos` and the squared distance (none if
/// `p` is at `pos`).
#[inline]
pub(super) fn toward(pos: Vec3, p: Vec3) -> Option<(Vec3, f32)> {
    let d = pos - p;
    let d2 = d.length_squared();
    if d2 <= 0.0 {
        return None;
    }
    Some((d / d2.sqrt(), d2))
}

pub(super) fn sample_li(pos: Vec3, intensity: Rgb, p: Vec3) -> Option<LightSample> {
    let (wi, d2) = toward(pos, p)?;
    Some(LightSample::from_point(intensity / d2, wi, pos))
}

pub(super) fn sample_le(pos: Vec3, intensity: Rgb, u_dir: Vec2) -> EmissionSample {
    EmissionSample::from_point(
        pos,
        warp::uniform_sphere(u_dir),
        intensity,
        warp::UNIFORM_SPHERE_PDF,
    )
}

pub(super) fn pdf_le() -> (f32, f32) {
    (1.0, warp::UNIFORM_SPHERE_PDF)
}
