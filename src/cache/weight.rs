//! Which records may be interpolated at a point, and with what weight:
//! Tabellion–Lamorlette's weight and the "behind" test.

use super::record::Record;
use glam::Vec3;

/// √(1 − cos 10°): normals 10° apart make the normal term 1.
const NORMAL_SCALE: f32 = 0.123_256_83;

/// Fraction of R_i by which p may lie below the record's tangent plane
/// before the record counts as "in front of" p (scale independent).
pub const BEHIND_TOLERANCE: f32 = 0.05;

/// w_i(p) = 1 − κ·max(‖p − p_i‖ / clamp(2R_i, R_min, R_max), √(1 − n·n_i)/√(1 − cos 10°)).
#[inline]
pub fn weight(rec: &Record, p: Vec3, n: Vec3, kappa: f32) -> f32 {
    let d = (p - rec.p).length() / rec.scale();
    let a = (1.0 - n.dot(rec.n)).max(0.0).sqrt() / NORMAL_SCALE;
    1.0 - kappa * d.max(a)
}

/// The heuristic behind test: p_i is in front of p when p lies below the
/// mean tangent plane of the two points by more than a fraction of R_i.
#[inline]
pub fn in_front(rec: &Record, p: Vec3, n: Vec3) -> bool {
    (p - rec.p).dot((n + rec.n) * 0.5) < -BEHIND_TOLERANCE * rec.r
}

/// The record's weight if it is usable at (p, n): w > 0 and not in front.
#[inline]
pub fn usable(rec: &Record, p: Vec3, n: Vec3, kappa: f32) -> Option<f32> {
    let w = weight(rec, p, n, kappa);
    (w > 0.0 && !in_front(rec, p, n)).then_some(w)
}
