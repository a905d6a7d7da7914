//! A ray prepared for node tests (`wide_node::child_hits`): origin, inverse
//! direction, and the near/far planes chosen once per ray from its direction
//! signs. The interval starts at the ray's own tmin (obvhs cuts at a fixed
//! 1e-4), and a NaN slab (a zero direction component on a plane) is ignored,
//! which only keeps a box: the boxes are padded at build, the test errs
//! towards visiting.

use glam::Vec3A;

/// A ray prepared for node tests (in the BVH's scaled space).
pub struct NodeRay {
    pub(crate) org: Vec3A,
    pub(crate) inv: Vec3A,
    /// Per axis: 1 if the direction is negative (the near plane is the max).
    pub(crate) neg: [usize; 3],
    /// Direction octant (x < 0: 4, y < 0: 2, z < 0: 1), the child order key.
    pub octant: u32,
    pub tmin: f32,
}

impl NodeRay {
    /// `dir` must have no −0.0 components (see `blas::positive_zeros`).
    #[inline(always)]
    pub fn new(org: Vec3A, dir: Vec3A, tmin: f32) -> NodeRay {
        let neg = [
            (dir.x < 0.0) as usize,
            (dir.y < 0.0) as usize,
            (dir.z < 0.0) as usize,
        ];
        NodeRay {
            org,
            inv: Vec3A::ONE / dir,
            neg,
            octant: (neg[0] as u32) << 2 | (neg[1] as u32) << 1 | neg[2] as u32,
            tmin,
        }
    }
}
