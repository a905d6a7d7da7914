//! The one BSDF-continuation step of every method: sample the BSDF at a
//! surface point, apply the one side test, and return the direction with
//! its throughput weight f·|cos θ|/pdf (shading-corrected for importance).

use super::shading::ShadingPoint;
use crate::Rgb;
use crate::bsdf::{BsdfSample, Transport};
use glam::{Vec2, Vec3};

/// The side test: the geometric normal `ng` and the shading frame agree on
/// the side of the world direction `w` (whose shading-frame z is `w_local_z`).
/// Where they disagree, light would leak through the surface.
#[inline]
pub fn same_side(ng: Vec3, w: Vec3, w_local_z: f32) -> bool {
    w.dot(ng) * w_local_z > 0.0
}

/// Shading-normal correction for importance transport (Veach 1997, §5.3).
#[inline]
pub fn shading_correction(ng: Vec3, ns: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    let num = wo.dot(ns).abs() * wi.dot(ng).abs();
    let den = wo.dot(ng).abs() * wi.dot(ns).abs();
    if den == 0.0 { 0.0 } else { num / den }
}

/// A sampled continuation.
#[derive(Clone, Copy, Debug)]
pub struct Scattered {
    /// The BSDF sample (`bs.wi` local to the frame).
    pub bs: BsdfSample,
    /// The new direction in world space.
    pub wi: Vec3,
    /// Throughput factor f·|cos θ_i|/pdf, times the shading correction when
    /// transporting importance.
    pub weight: Rgb,
}

impl Scattered {
    /// The kind of the ray this continuation makes from `x` ([`super::scatter_kind`]).
    #[inline]
    pub fn kind(&self, x: &ShadingPoint) -> crate::scene::RayKind {
        super::scatter_kind(x.bsdf, x.wo, self.bs.wi, self.bs.delta)
    }

    /// Where the ray this continuation makes from `x` stands on its path (Light Path's
    /// depths): `x`'s own, one bounce on.
    #[inline]
    pub fn depth_after(&self, x: &ShadingPoint) -> crate::shader::nodes::view::PathDepth {
        x.si.hit.path.after(self.kind(x), self.bs.delta)
    }
}

/// Sample the BSDF at `x` with lobe sample `uc` and direction sample `u`. None when the
/// BSDF gives nothing, the pdf is not positive, or either direction fails the side test.
#[inline]
pub fn sample_bsdf(x: &ShadingPoint, uc: f32, u: Vec2, mode: Transport) -> Option<Scattered> {
    let (si, d, wo) = (x.si, x.d, x.wo);
    let bs = x.bsdf.sample_mode(wo, uc, u, mode)?;
    let wi = x.frame.to_world(bs.wi);
    if !same_side(si.ng, wi, bs.wi.z) || !same_side(si.ng, -d, wo.z) || !(bs.pdf > 0.0) {
        return None;
    }
    let mut weight = bs.f * (bs.wi.z.abs() / bs.pdf);
    if mode == Transport::Importance {
        weight *= shading_correction(si.ng, si.ns, -d, wi);
    }
    Some(Scattered { bs, wi, weight })
}
