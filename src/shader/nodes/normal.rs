//! Normal Map and Bump: the shading normal from a tangent-space (or world-space) colour, and
//! from the surface gradient of a height (Mikkelsen's formulation, as Cycles' bump node).
//! Both return a unit world-space normal on the side of the interpolated normal; the
//! renderer then keeps it valid for the view ([`crate::shader::valid_normal`]).

use crate::shader::ShadePoint;
use glam::Vec3;

/// The tangent frame at `sp`: T along ∂p/∂u, B completing it, both ⟂ N (Gram–Schmidt), with
/// B's handedness from ∂p/∂v.
fn frame(sp: &ShadePoint) -> Option<(Vec3, Vec3, Vec3)> {
    let n = sp.normal;
    let t = (sp.dpdu - n * n.dot(sp.dpdu)).try_normalize()?;
    let b = n.cross(t);
    let b = if b.dot(sp.dpdv) < 0.0 { -b } else { b };
    Some((t, b, n))
}

pub fn normal_map(world: bool, strength: f32, color: Vec3, sp: &ShadePoint) -> Vec3 {
    let n = sp.normal;
    let v = color * 2.0 - Vec3::ONE;
    let m = if world {
        v
    } else {
        match frame(sp) {
            Some((t, b, n)) => t * v.x + b * v.y + n * v.z,
            None => return n,
        }
    };
    let m = m.try_normalize().unwrap_or(n);
    let s = strength.max(0.0);
    let out = (n + (m - n) * s).try_normalize().unwrap_or(n);
    if out.is_finite() { out } else { n }
}

/// Bump from the height's UV derivatives `dhdu`, `dhdv`, applied to `normal`.
pub fn bump(
    strength: f32,
    distance: f32,
    invert: bool,
    dhdu: f32,
    dhdv: f32,
    normal: Vec3,
    sp: &ShadePoint,
) -> Vec3 {
    let n = normal.try_normalize().unwrap_or(sp.normal);
    let d = if invert { -distance } else { distance };
    let (dhdu, dhdv) = (dhdu * d, dhdv * d);
    // surface gradient: R1 = ∂p/∂v × N, R2 = N × ∂p/∂u, det = ∂p/∂u · R1
    let r1 = sp.dpdv.cross(n);
    let r2 = n.cross(sp.dpdu);
    let det = sp.dpdu.dot(r1);
    if !(det.abs() > 0.0 && dhdu.is_finite() && dhdv.is_finite()) {
        return n;
    }
    let grad = det.signum() * (dhdu * r1 + dhdv * r2);
    let bumped = (det.abs() * n - grad).try_normalize().unwrap_or(n);
    let s = strength.clamp(0.0, 1.0);
    (n * (1.0 - s) + bumped * s).try_normalize().unwrap_or(n)
}
