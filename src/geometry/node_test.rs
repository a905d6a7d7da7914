//! One ray against the eight quantised child boxes of a CwBvh node (obvhs's
//! layout: boxes `p + 2^e · q`, q in bytes), four children per SIMD step.
//! Near and far planes are chosen once per ray from its direction signs.
//! The interval starts at the ray's own tmin (obvhs cuts at a fixed 1e-4),
//! and a NaN slab (a zero direction component on a plane) is ignored, which
//! only keeps a box: the boxes are padded at build, the test errs towards
//! visiting.

use super::simd4::F4;
use glam::Vec3A;
use obvhs::cwbvh::node::CwBvhNode;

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

/// Bit c set for each child slot c whose box the ray enters before `tmax`;
/// `tnear[c]` is where it enters.
#[inline(always)]
pub fn child_hits(n: &CwBvhNode, r: &NodeRay, tmax: f32, tnear: &mut [f32; 8]) -> u32 {
    let e = n.compute_extent();
    let s = e * r.inv;
    let o = (Vec3A::from(n.p) - r.org) * r.inv;
    let q = [
        [
            u64::from_le_bytes(n.child_min_x),
            u64::from_le_bytes(n.child_max_x),
        ],
        [
            u64::from_le_bytes(n.child_min_y),
            u64::from_le_bytes(n.child_max_y),
        ],
        [
            u64::from_le_bytes(n.child_min_z),
            u64::from_le_bytes(n.child_max_z),
        ],
    ];
    let lo = F4::splat(r.tmin);
    let hi = F4::splat(tmax);
    let (mut n0, mut n1, mut f0, mut f1) = (lo, lo, hi, hi);
    for axis in 0..3 {
        let (sa, oa) = (F4::splat(s[axis]), F4::splat(o[axis]));
        let (na, nb) = F4::from_bytes8(q[axis][r.neg[axis]]);
        let (fa, fb) = F4::from_bytes8(q[axis][1 - r.neg[axis]]);
        n0 = (na * sa + oa).max(n0);
        n1 = (nb * sa + oa).max(n1);
        f0 = (fa * sa + oa).min(f0);
        f1 = (fb * sa + oa).min(f1);
    }
    hits_of_halves(n0, n1, f0, f1, tnear)
}

/// The eight children's entry distances (two halves of four) into `tnear`, and the mask of
/// the children whose slab interval is not empty.
#[inline(always)]
pub fn hits_of_halves(n0: F4, n1: F4, f0: F4, f1: F4, tnear: &mut [f32; 8]) -> u32 {
    let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
    n0.store(&mut a);
    n1.store(&mut b);
    tnear[..4].copy_from_slice(&a);
    tnear[4..].copy_from_slice(&b);
    n0.le(f0).bits() | n1.le(f1).bits() << 4
}

/// [`child_hits`] with all eight children in one AVX2 step: the same
/// operations per child, so the same result. Call it only from code compiled
/// for AVX2 (`traverse_modern`), where it inlines.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub unsafe fn child_hits8(n: &CwBvhNode, r: &NodeRay, tmax: f32, tnear: &mut [f32; 8]) -> u32 {
    use std::arch::x86_64::*;
    // SAFETY: the caller runs on an AVX2 CPU; loads read 8-byte fields.
    unsafe {
        let e = n.compute_extent();
        let s = e * r.inv;
        let o = (Vec3A::from(n.p) - r.org) * r.inv;
        let q = [
            [&n.child_min_x, &n.child_max_x],
            [&n.child_min_y, &n.child_max_y],
            [&n.child_min_z, &n.child_max_z],
        ];
        let bytes = |b: &[u8; 8]| {
            _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64(
                b.as_ptr() as *const __m128i
            )))
        };
        let mut near = _mm256_set1_ps(r.tmin);
        let mut far = _mm256_set1_ps(tmax);
        for axis in 0..3 {
            let (sa, oa) = (_mm256_set1_ps(s[axis]), _mm256_set1_ps(o[axis]));
            let na = bytes(q[axis][r.neg[axis]]);
            let fa = bytes(q[axis][1 - r.neg[axis]]);
            near = _mm256_max_ps(_mm256_add_ps(_mm256_mul_ps(na, sa), oa), near);
            far = _mm256_min_ps(_mm256_add_ps(_mm256_mul_ps(fa, sa), oa), far);
        }
        _mm256_storeu_ps(tnear.as_mut_ptr(), near);
        _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32
    }
}
