//! Spherical area light: uniform radiance leaving its outside. Sampled by the
//! cone it subtends from a shading point (by area from inside it); emits
//! cosine-weighted rays from uniform points on its surface.

use super::LightSample;
use super::emit::{self, EmissionSample};
use super::shapes::intersect_sphere;
use crate::Rgb;
use crate::bsdf::Frame;
use crate::sampling::warp;
use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

pub(super) fn power(radius: f32, radiance: Rgb) -> f32 {
    4.0 * PI * PI * radius * radius * super::mean(radiance)
}

/// `p` (at squared distance `d2` from the centre) is inside or on the
/// sphere of radius `r`: sampled by area rather than by cone.
#[inline]
fn inside(r: f32, d2: f32) -> bool {
    d2 <= r * r * 1.0001
}

/// Solid-angle density of a uniform area sample at squared distance `dist2`
/// seen at cosine `cos` to its normal.
#[inline]
fn area_pdf(dist2: f32, cos: f32, r: f32) -> f32 {
    dist2 / (cos * 4.0 * PI * r * r)
}

/// sin² and cos of the half-angle of the cone the sphere subtends at squared
/// distance `d2` from its centre.
#[inline]
fn cone(r: f32, d2: f32) -> (f32, f32) {
    let sin2 = (r * r / d2).min(1.0);
    let cos_max = (1.0 - sin2).max(0.0).sqrt();
    (sin2, cos_max)
}

/// Sample the cone the sphere subtends from `p` (or its area if p is inside).
pub(super) fn sample_li(c: Vec3, r: f32, radiance: Rgb, p: Vec3, u: Vec2) -> Option<LightSample> {
    let to_c = c - p;
    let d2 = to_c.length_squared();
    if inside(r, d2) {
        // inside (or on) the sphere: uniform area sampling
        let n = warp::uniform_sphere(u);
        let q = c + n * r;
        let d = q - p;
        let dist2 = d.length_squared();
        if dist2 <= 0.0 {
            return None;
        }
        let wi = d / dist2.sqrt();
        let cos = n.dot(-wi);
        if cos <= 0.0 {
            return None;
        }
        return Some(LightSample::from_surface(
            radiance,
            wi,
            q,
            n,
            area_pdf(dist2, cos, r),
        ));
    }
    let dist_c = d2.sqrt();
    let (sin2, cos_max) = cone(r, d2);
    let frame = Frame::from_normal(to_c / dist_c);
    let omc = sin2 / (1.0 + cos_max);
    let local = warp::uniform_cone_omc(u, omc);
    let wi = frame.to_world(local).normalize();
    let (t, n) = match intersect_sphere(c, r, p, wi, f32::INFINITY) {
        Some(h) => h,
        None => {
            // grazing: take the tangent point
            let t = dist_c * local.z;
            let q = p + wi * t;
            (t, (q - c).normalize())
        }
    };
    Some(LightSample::from_surface(
        radiance,
        wi,
        p + wi * t,
        n,
        1.0 / (TAU * omc),
    ))
}

pub(super) fn pdf_li(c: Vec3, r: f32, p: Vec3, nq: Vec3, wi: Vec3, dist: f32) -> f32 {
    let d2 = (c - p).length_squared();
    if inside(r, d2) {
        let cos = nq.dot(-wi);
        if cos <= 0.0 {
            return 0.0;
        }
        return area_pdf(dist * dist, cos, r);
    }
    let (sin2, cos_max) = cone(r, d2);
    // (TAU · sin²) / (1 + cos): not the same rounding as sample_li's TAU · omc
    1.0 / (TAU * sin2 / (1.0 + cos_max))
}

/// Radiance toward `w_out` from the surface point with outward normal `n`.
pub(super) fn le(radiance: Rgb, n: Vec3, w_out: Vec3) -> Rgb {
    if n.dot(w_out) > 0.0 {
        radiance
    } else {
        Rgb::ZERO
    }
}

/// Area density of `sample_le`'s points.
#[inline]
fn pdf_pos(radius: f32) -> f32 {
    1.0 / (4.0 * PI * radius * radius)
}

pub(super) fn sample_le(
    center: Vec3,
    radius: f32,
    radiance: Rgb,
    u_pos: Vec2,
    u_dir: Vec2,
) -> EmissionSample {
    let n = warp::uniform_sphere(u_pos);
    EmissionSample::from_surface(
        center + n * radius,
        n,
        false,
        radiance,
        pdf_pos(radius),
        u_dir,
    )
}

pub(super) fn pdf_le(radius: f32, n: Vec3, dir: Vec3) -> (f32, f32) {
    (pdf_pos(radius), emit::cosine_pdf(n, false, dir))
}
