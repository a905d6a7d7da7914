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

/// Normal Map: `color` decoded as 2c − 1; tangent space applies the strength there, as
/// Cycles (x, y scaled, z mixed toward 1), world space mixes the normals linearly.
pub fn normal_map(world: bool, strength: f32, color: Vec3, sp: &ShadePoint) -> Vec3 {
    let n = sp.normal;
    let mut v = color * 2.0 - Vec3::ONE;
    let m = if world {
        let m = v.try_normalize().unwrap_or(n);
        let s = strength.max(0.0);
        n + (m - n) * s
    } else {
        let Some((t, b, n)) = frame(sp) else {
            return n;
        };
        v.x *= strength;
        v.y *= strength;
        v.z = 1.0 + (v.z - 1.0) * strength.clamp(0.0, 1.0);
        t * v.x + b * v.y + n * v.z
    };
    match m.try_normalize() {
        Some(m) if m.is_finite() => m,
        _ => n,
    }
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
