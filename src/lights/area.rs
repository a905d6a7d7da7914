//! The emitting side shared by the planar area lights (rect, disk, emissive
//! triangle): uniform radiance along the normal `n` (both ways if
//! two-sided), sampled by area, emitting cosine-weighted rays. Each shape's
//! points are in its own file.

use super::LightSample;
use super::emit::{self, EmissionSample};
use crate::Rgb;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

#[derive(Clone, Copy, Debug)]
pub(super) struct Emitter {
    n: Vec3,
    area: f32,
    radiance: Rgb,
    two_sided: bool,
}

/// Solid-angle density of a uniform point on `area` seen along `wi` at
/// distance `dist` (normal `nq` there).
pub(super) fn pdf_li(area: f32, nq: Vec3, wi: Vec3, dist: f32) -> f32 {
    let c = nq.dot(wi).abs();
    if c > 0.0 && area > 0.0 {
        dist * dist / (c * area)
    } else {
        0.0
    }
}

impl Emitter {
    pub(super) fn new(n: Vec3, area: f32, radiance: Rgb, two_sided: bool) -> Emitter {
        Emitter {
            n,
            area,
            radiance,
            two_sided,
        }
    }

    pub(super) fn power(&self) -> f32 {
        PI * self.area * super::mean(self.radiance) * if self.two_sided { 2.0 } else { 1.0 }
    }

    #[inline]
    pub(super) fn emits(&self, w_out: Vec3) -> bool {
        let c = self.n.dot(w_out);
        c > 0.0 || (self.two_sided && c < 0.0)
    }

    /// Toward the uniformly chosen point `q` from `p`.
    pub(super) fn sample_li(&self, p: Vec3, q: Vec3) -> Option<LightSample> {
        let d = q - p;
        let d2 = d.length_squared();
        if d2 <= 0.0 || self.area <= 0.0 {
            return None;
        }
        let dist = d2.sqrt();
        let wi = d / dist;
        if !self.emits(-wi) {
            return None;
        }
        let c = self.n.dot(wi).abs();
        if c <= 0.0 {
            return None;
        }
        Some(LightSample::from_surface(
            self.radiance,
            wi,
            q,
            self.n,
            d2 / (c * self.area),
        ))
    }

    pub(super) fn le(&self, w_out: Vec3) -> Rgb {
        if self.emits(w_out) {
            self.radiance
        } else {
            Rgb::ZERO
        }
    }

    /// A ray from the uniformly chosen point `p`.
    pub(super) fn sample_le(&self, p: Vec3, u_dir: Vec2) -> EmissionSample {
        EmissionSample::from_surface(
            p,
            self.n,
            self.two_sided,
            self.radiance,
            1.0 / self.area,
            u_dir,
        )
    }

    pub(super) fn pdf_le(&self, dir: Vec3) -> (f32, f32) {
        (
            1.0 / self.area,
            emit::cosine_pdf(self.n, self.two_sided, dir),
        )
    }
}
