//! An 8-wide BVH node with float child boxes (built by `wide_build` from
//! obvhs's BVH2: obvhs's CwBvh tree and child slots, so the octant order runs
//! near to far, but each child's exact box, the union of its padded primitive
//! boxes, in f32), laid out by (side, axis, child) in four cache lines. A child test is
//! `(plane − origin) · (1 / direction)`: no dequantisation, and the boxes are
//! the builder's own (tighter than the quantised ones).

use super::node_test::NodeRay;
use super::simd4::F4;
use glam::Vec3A;
use obvhs::cwbvh::node::CwBvhNode;
#[cfg(test)]
use obvhs::{aabb::Aabb, cwbvh::CwBvh};
#[cfg(test)]
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct WideNode {
    /// `b[side][axis][child]`, side 0 = min, 1 = max. An empty slot holds
    /// min = +inf, max = −inf, which no ray enters.
    pub b: [[[f32; 8]; 3]; 2],
    /// First node of the inner children (in slot order).
    pub child_base: u32,
    /// First leaf slot of the leaf children.
    pub prim_base: u32,
    /// Bit c: slot c is an inner node.
    pub imask: u8,
    /// CwBvh child meta: for a leaf child, its offset (low 5 bits) and a
    /// unary count of its primitives (high 3 bits).
    pub meta: [u8; 8],
}

pub(super) const EMPTY: WideNode = WideNode {
    b: [[[f32::INFINITY; 8]; 3], [[f32::NEG_INFINITY; 8]; 3]],
    child_base: 0,
    prim_base: 0,
    imask: 0,
    meta: [0; 8],
};

impl WideNode {
    #[inline]
    fn child_min(&self, c: usize) -> Vec3A {
        Vec3A::new(self.b[0][0][c], self.b[0][1][c], self.b[0][2][c])
    }
    #[inline]
    fn child_max(&self, c: usize) -> Vec3A {
        Vec3A::new(self.b[1][0][c], self.b[1][1][c], self.b[1][2][c])
    }
    #[cfg(test)]
    fn set(&mut self, c: usize, b: &Aabb) {
        for axis in 0..3 {
            self.b[0][axis][c] = b.min[axis];
            self.b[1][axis][c] = b.max[axis];
        }
    }
}

/// obvhs's own conversion made float (for the test of `wide_build::collapse`):
/// the float nodes of `bvh`, which must carry its exact node boxes
/// (`include_exact_node_aabbs`) and still index `prim_boxes` through its
/// `primitive_indices` (i.e. before `leaf_layout::pack_leaves`). Node by
/// node in parallel; the result does not depend on the thread count.
#[cfg(test)]
pub fn widen(bvh: &CwBvh, prim_boxes: &[Aabb]) -> Vec<WideNode> {
    let exact = bvh
        .exact_node_aabbs
        .as_ref()
        .expect("the CwBvh was built with its exact node boxes");
    bvh.nodes
        .par_iter()
        .map(|n| {
            let mut w = EMPTY;
            w.child_base = n.child_base_idx;
            w.prim_base = n.primitive_base_idx;
            w.imask = n.imask;
            w.meta = n.child_meta;
            for c in 0..8 {
                if n.imask & (1 << c) != 0 {
                    let k = (n.imask as u32 & ((1 << c) - 1)).count_ones();
                    w.set(c, &exact[(n.child_base_idx + k) as usize]);
                } else if n.child_meta[c] != 0 {
                    w.set(c, &leaf_box(bvh, n, c, prim_boxes));
                }
            }
            w
        })
        .collect()
}

#[cfg(test)]
fn leaf_box(bvh: &CwBvh, n: &CwBvhNode, c: usize, prim_boxes: &[Aabb]) -> Aabb {
    let m = n.child_meta[c] as u32;
    let first = (n.primitive_base_idx + (m & 31)) as usize;
    let mut b = Aabb::empty();
    for i in 0..(m >> 5).count_ones() as usize {
        b = b.union(&prim_boxes[bvh.primitive_indices[first + i] as usize]);
    }
    b
}

/// Bit c set for each child slot c whose box the ray enters before `tmax`;
/// `tnear[c]` is where it enters. Near and far planes by the direction signs;
/// a NaN slab (zero direction on a plane) is ignored, which only keeps a box.
#[inline(always)]
pub fn child_hits(n: &WideNode, r: &NodeRay, tmax: f32, tnear: &mut [f32; 8]) -> u32 {
    let lo = F4::splat(r.tmin);
    let hi = F4::splat(tmax);
    let (mut n0, mut n1, mut f0, mut f1) = (lo, lo, hi, hi);
    for axis in 0..3 {
        let (o, inv) = (F4::splat(r.org[axis]), F4::splat(r.inv[axis]));
        let near = &n.b[r.neg[axis]][axis];
        let far = &n.b[1 - r.neg[axis]][axis];
        let half = |row: &[f32; 8], k: usize| {
            F4::load(row[4 * k..4 * k + 4].try_into().expect("four lanes"))
        };
        n0 = ((half(near, 0) - o) * inv).max(n0);
        n1 = ((half(near, 1) - o) * inv).max(n1);
        f0 = ((half(far, 0) - o) * inv).min(f0);
        f1 = ((half(far, 1) - o) * inv).min(f1);
    }
    super::node_test::hits_of_halves(n0, n1, f0, f1, tnear)
}

/// [`child_hits`] with all eight children in one AVX2 step: the same
/// operations per child, so the same result. Call it only from code compiled
/// for AVX2 (`traverse_modern`), where it inlines.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub unsafe fn child_hits8(n: &WideNode, r: &NodeRay, tmax: f32, tnear: &mut [f32; 8]) -> u32 {
    use std::arch::x86_64::*;
    // SAFETY: the caller runs on an AVX2 CPU; each row is 32 bytes at a
    // 32-byte aligned offset of a 64-byte aligned node.
    unsafe {
        let mut near = _mm256_set1_ps(r.tmin);
        let mut far = _mm256_set1_ps(tmax);
        for axis in 0..3 {
            let o = _mm256_set1_ps(r.org[axis]);
            let inv = _mm256_set1_ps(r.inv[axis]);
            let nb = _mm256_load_ps(n.b[r.neg[axis]][axis].as_ptr());
            let fb = _mm256_load_ps(n.b[1 - r.neg[axis]][axis].as_ptr());
            near = _mm256_max_ps(_mm256_mul_ps(_mm256_sub_ps(nb, o), inv), near);
            far = _mm256_min_ps(_mm256_mul_ps(_mm256_sub_ps(fb, o), inv), far);
        }
        _mm256_storeu_ps(tnear.as_mut_ptr(), near);
        _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32
    }
}

/// The node in obvhs's quantised CwBvh form (80 bytes, two cache lines):
/// boxes `p + 2^e · q` with q in bytes, rounded outwards, by obvhs's own
/// formulas, so it is the node obvhs's conversion makes. The node's box is the
/// union of its children's (exact: min and max do not round).
pub fn quantise(w: &WideNode) -> CwBvhNode {
    let (mut lo, mut hi) = (Vec3A::splat(f32::INFINITY), Vec3A::splat(f32::NEG_INFINITY));
    for c in 0..8 {
        lo = lo.min(w.child_min(c));
        hi = hi.max(w.child_max(c));
    }
    let e = ((hi - lo).max(Vec3A::splat(1e-20)) * (1.0 / 255.0))
        .log2()
        .ceil()
        .exp2();
    let rcp_e = 1.0 / e;
    let mut n = CwBvhNode {
        p: lo.into(),
        e: [0, 1, 2].map(|a| (e[a].to_bits() >> 23) as u8),
        imask: w.imask,
        child_base_idx: w.child_base,
        primitive_base_idx: w.prim_base,
        child_meta: w.meta,
        ..Default::default()
    };
    for c in 0..8 {
        if w.b[0][0][c] > w.b[1][0][c] {
            continue; // empty slot
        }
        #[allow(clippy::identity_op)] // obvhs subtracts a padding of 0.0
        let qmin = ((w.child_min(c) - lo - 0.0) * rcp_e)
            .floor()
            .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
        let qmax = ((w.child_max(c) - lo + 0.0) * rcp_e)
            .ceil()
            .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
        n.child_min_x[c] = qmin.x as u8;
        n.child_min_y[c] = qmin.y as u8;
        n.child_min_z[c] = qmin.z as u8;
        n.child_max_x[c] = qmax.x as u8;
        n.child_max_y[c] = qmax.y as u8;
        n.child_max_z[c] = qmax.z as u8;
    }
    n
}

/// A node layout the traversal runs over.
pub trait Node8 {
    /// Bit c set for each child slot c whose box the ray enters before
    /// `tmax`, `tnear[c]` where it enters; `AVX2` only in code compiled for it.
    fn hits<const AVX2: bool>(&self, r: &NodeRay, tmax: f32, tnear: &mut [f32; 8]) -> u32;
    fn imask(&self) -> u32;
    fn child_base(&self) -> u32;
    fn prim_base(&self) -> u32;
    /// The eight slots' meta bytes, slot c in byte c.
    fn meta8(&self) -> u64;
}

impl Node8 for WideNode {
    #[inline(always)]
    fn hits<const AVX2: bool>(&self, r: &NodeRay, tmax: f32, tnear: &mut [f32; 8]) -> u32 {
        #[cfg(target_arch = "x86_64")]
        if AVX2 {
            // SAFETY: AVX2 is true only inside `traverse_modern`.
            return unsafe { child_hits8(self, r, tmax, tnear) };
        }
        child_hits(self, r, tmax, tnear)
    }
    #[inline(always)]
    fn imask(&self) -> u32 {
        self.imask as u32
    }
    #[inline(always)]
    fn child_base(&self) -> u32 {
        self.child_base
    }
    #[inline(always)]
    fn prim_base(&self) -> u32 {
        self.prim_base
    }
    #[inline(always)]
    fn meta8(&self) -> u64 {
        u64::from_le_bytes(self.meta)
    }
}

impl Node8 for CwBvhNode {
    #[inline(always)]
    fn hits<const AVX2: bool>(&self, r: &NodeRay, tmax: f32, tnear: &mut [f32; 8]) -> u32 {
        #[cfg(target_arch = "x86_64")]
        if AVX2 {
            // SAFETY: AVX2 is true only inside `traverse_modern`.
            return unsafe { super::node_test::child_hits8(self, r, tmax, tnear) };
        }
        super::node_test::child_hits(self, r, tmax, tnear)
    }
    #[inline(always)]
    fn imask(&self) -> u32 {
        self.imask as u32
    }
    #[inline(always)]
    fn child_base(&self) -> u32 {
        self.child_base_idx
    }
    #[inline(always)]
    fn prim_base(&self) -> u32 {
        self.primitive_base_idx
    }
    #[inline(always)]
    fn meta8(&self) -> u64 {
        u64::from_le_bytes(self.child_meta)
    }
}
