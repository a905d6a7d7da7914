//! A surface point where a ray stopped, and how rays leave it.

use crate::geometry::offset_point;
use glam::{Vec2, Vec3};

/// Which triangle of which instance a point lies on, and where (for node programs that
/// read object-space positions, generated coordinates, normals).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitRef {
    pub instance: u32,
    pub prim: u32,
    pub b1: f32,
    pub b2: f32,
}

impl HitRef {
    /// Not on a mesh (analytic light shapes, synthetic points).
    pub const NONE: HitRef = HitRef {
        instance: u32::MAX,
        prim: 0,
        b1: 0.0,
        b2: 0.0,
    };
}

/// A surface point where a ray stopped.
#[derive(Clone, Copy, Debug)]
pub struct Interaction {
    pub p: Vec3,
    pub t: f32,
    /// Unit geometric normal (front = counter-clockwise side).
    pub ng: Vec3,
    /// Unit shading normal, on the same side as `ng`.
    pub ns: Vec3,
    pub uv: Vec2,
    /// None for the analytic shape of a light (not a scattering surface).
    pub material: Option<u32>,
    /// The light this point emits as, if any.
    pub light: Option<u32>,
    /// Bound on the floating-point error of `p` (for ray offsets).
    pub err: f32,
    /// A holdout object seen by a camera ray: the path ends here in black and the pixel is
    /// transparent (other rays see the object as it is).
    pub holdout: bool,
    /// The triangle and barycentrics of the point.
    pub hit: HitRef,
}

impl Interaction {
    /// Ray origin for leaving toward `w` (offset to the side of `w`).
    #[inline]
    pub fn spawn(&self, w: Vec3) -> Vec3 {
        let n = if self.ng.dot(w) >= 0.0 {
            self.ng
        } else {
            -self.ng
        };
        offset_point(self.p, n, self.err)
    }
}
