//! Disk (ellipse) area light with semi-axes `ex`, `ey`: its points. The
//! emitting side is `area::Emitter`, the ray hit `shapes::intersect_parallelogram`.

use crate::sampling::warp;
use glam::{Vec2, Vec3};

/// A uniformly distributed point.
pub(super) fn point(center: Vec3, ex: Vec3, ey: Vec3, u: Vec2) -> Vec3 {
    let d = warp::uniform_disk(u);
    center + ex * d.x + ey * d.y
}
