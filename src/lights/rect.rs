//! Rectangle (parallelogram) area light `center ± ex ± ey`: its points. The
//! emitting side is `area::Emitter`, the ray hit `shapes::intersect_parallelogram`.

use glam::{Vec2, Vec3};

/// A uniformly distributed point.
pub(super) fn point(center: Vec3, ex: Vec3, ey: Vec3, u: Vec2) -> Vec3 {
    center + ex * (2.0 * u.x - 1.0) + ey * (2.0 * u.y - 1.0)
}
