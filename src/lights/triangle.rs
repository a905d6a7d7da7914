//! Emissive mesh triangle: an area light found by the BVH (no `intersect`
//! of its own); its emitting side is `area::Emitter`.

use crate::sampling::warp;
use glam::{Vec2, Vec3};

/// A uniformly distributed point on the triangle `v`.
pub(super) fn point(v: &[Vec3; 3], u: Vec2) -> Vec3 {
    let b = warp::uniform_triangle(u);
    v[0] * (1.0 - b.x - b.y) + v[1] * b.x + v[2] * b.y
}
