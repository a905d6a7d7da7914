//! Sampling rays leaving the lights (light tracing, BDPT light subpaths,
//! photons, VPLs): a point with its area density and a direction with its
//! solid-angle density. Delta positions (point lights) have pdf_pos = 1.
//! The per-type code lives with each light; here are the sample, the
//! dispatch of `Light::sample_le` / `pdf_le` and the position / direction
//! densities several types share.

use super::{Light, distant, environment, point, sphere, spot};
use crate::Rgb;
use crate::bsdf::Frame;
use crate::sampling::warp;
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

#[derive(Clone, Copy, Debug)]
pub struct EmissionSample {
    pub p: Vec3,
    /// Surface normal at `p` (zero for point lights; for the environment, the
    /// ray direction).
    pub n: Vec3,
    /// Unit direction of the emitted ray.
    pub dir: Vec3,
    /// Radiance (intensity for point lights) along `dir`.
    pub le: Rgb,
    pub pdf_pos: f32,
    pub pdf_dir: f32,
}

impl EmissionSample {
    /// From a delta position `p` (point, spot).
    pub(super) fn from_point(p: Vec3, dir: Vec3, le: Rgb, pdf_dir: f32) -> EmissionSample {
        EmissionSample {
            p,
            n: Vec3::ZERO,
            dir,
            le,
            pdf_pos: 1.0,
            pdf_dir,
        }
    }

    /// From the point `p` (normal `n`, area density `pdf_pos`) of a light
    /// surface, cosine-weighted about `n` (on both sides when `two_sided`).
    pub(super) fn from_surface(
        p: Vec3,
        n: Vec3,
        two_sided: bool,
        le: Rgb,
        pdf_pos: f32,
        u_dir: Vec2,
    ) -> EmissionSample {
        let (dir, pdf_dir) = cosine_dir(n, two_sided, u_dir);
        EmissionSample {
            p,
            n,
            dir,
            le,
            pdf_pos,
            pdf_dir,
        }
    }

    /// From a light at infinity (environment, sun) along `dir`: a point on the
    /// disk of radius `r` facing `dir`, behind the scene's bounding sphere.
    pub(super) fn from_infinity(
        center: Vec3,
        r: f32,
        dir: Vec3,
        le: Rgb,
        pdf_dir: f32,
        u_pos: Vec2,
    ) -> EmissionSample {
        EmissionSample {
            p: disk_point(center, dir, r, u_pos),
            n: dir,
            dir,
            le,
            pdf_pos: disk_pdf(r),
            pdf_dir,
        }
    }
}

impl Light {
    /// Sample an emitted ray; `u_pos` picks the point, `u_dir` the direction.
    pub fn sample_le(
        &self,
        u_pos: Vec2,
        u_dir: Vec2,
        scene_center: Vec3,
    ) -> Option<EmissionSample> {
        let out = match self {
            Light::Point { pos, intensity } => point::sample_le(*pos, *intensity, u_dir),
            Light::Sphere {
                center,
                radius,
                radiance,
            } => sphere::sample_le(*center, *radius, *radiance, u_pos, u_dir),
            Light::Rect { .. } | Light::Disk { .. } | Light::Triangle { .. } => {
                let (p, e) = self.area_point(u_pos)?;
                e.sample_le(p, u_dir)
            }
            Light::Environment {
                radiance,
                radius,
                map,
            } => environment::sample_le(*radiance, *radius, map, u_pos, u_dir, scene_center)?,
            Light::Spot {
                pos,
                dir,
                intensity,
                cos_half,
                smooth,
            } => spot::sample_le(*pos, *dir, *intensity, *cos_half, *smooth, u_dir),
            Light::Distant {
                dir,
                irradiance,
                cos_half,
                radius,
            } => distant::sample_le(
                *dir,
                *irradiance,
                *cos_half,
                *radius,
                u_pos,
                u_dir,
                scene_center,
            ),
        };
        (out.pdf_pos > 0.0 && out.pdf_dir > 0.0 && out.pdf_pos.is_finite()).then_some(out)
    }

    /// Densities that `sample_le` emits from point `p` (normal `n`) along `dir`.
    pub fn pdf_le(&self, n: Vec3, dir: Vec3) -> (f32, f32) {
        match self {
            Light::Point { .. } => point::pdf_le(),
            Light::Sphere { radius, .. } => sphere::pdf_le(*radius, n, dir),
            Light::Rect { .. } | Light::Disk { .. } | Light::Triangle { .. } => {
                self.emitter().map_or((0.0, 0.0), |e| e.pdf_le(dir))
            }
            Light::Environment { radius, map, .. } => environment::pdf_le(*radius, map, dir),
            Light::Spot {
                dir: axis,
                cos_half,
                ..
            } => spot::pdf_le(*axis, *cos_half, dir),
            Light::Distant {
                dir: d,
                cos_half,
                radius,
                ..
            } => distant::pdf_le(*d, *cos_half, *radius, dir),
        }
    }
}

/// A point on the disk of radius `r` facing `dir`, behind the scene's bounding sphere.
fn disk_point(center: Vec3, dir: Vec3, r: f32, u: Vec2) -> Vec3 {
    let d = warp::uniform_disk(u) * r;
    let f = Frame::from_normal(dir);
    center - dir * r + f.s * d.x + f.t * d.y
}

/// Area density of `disk_point` on the disk of radius `r`.
#[inline]
pub(super) fn disk_pdf(r: f32) -> f32 {
    1.0 / (PI * r * r)
}

/// Cosine-weighted direction about `n`, on both sides when `two_sided`.
fn cosine_dir(n: Vec3, two_sided: bool, u: Vec2) -> (Vec3, f32) {
    let (n, uy, scale) = if two_sided {
        if u.y < 0.5 {
            (n, u.y * 2.0, 0.5)
        } else {
            (-n, u.y * 2.0 - 1.0, 0.5)
        }
    } else {
        (n, u.y, 1.0)
    };
    let l = warp::cosine_hemisphere(Vec2::new(u.x, uy.min(0.999_999_94)));
    (Frame::from_normal(n).to_world(l), l.z * FRAC_1_PI * scale)
}

/// Density of `cosine_dir` about `n` for `dir`.
pub(super) fn cosine_pdf(n: Vec3, two_sided: bool, dir: Vec3) -> f32 {
    let c = n.dot(dir);
    if c > 0.0 {
        c * FRAC_1_PI * if two_sided { 0.5 } else { 1.0 }
    } else if two_sided && c < 0.0 {
        -c * FRAC_1_PI * 0.5
    } else {
        0.0
    }
}

/// A uniform direction in the cone of half-angle cos_half around unit `axis`.
#[inline]
pub(super) fn cone_dir(axis: Vec3, u: Vec2, cos_half: f32) -> Vec3 {
    Frame::from_normal(axis)
        .to_world(warp::uniform_cone(u, cos_half))
        .normalize()
}

/// Density of `cone_dir` around `axis` for `w` (zero outside the cone).
#[inline]
pub(super) fn cone_pdf(w: Vec3, axis: Vec3, cos_half: f32) -> f32 {
    if w.dot(axis) >= cos_half {
        warp::uniform_cone_pdf(cos_half)
    } else {
        0.0
    }
}
