//! Our own traversal of obvhs's CwBvh layout: a stack of (node, entry t),
//! children pushed far to near in the order the ray's octant gives (obvhs
//! arranges each node's slots so that slot ⊕ octant runs near to far), entries
//! behind the current closest hit dropped when popped, and each node's leaf
//! children handed to the caller at once as one bit set of primitive slots.

use super::node_test::{NodeRay, child_hits};
use obvhs::cwbvh::node::CwBvhNode;

/// What a traversal does at the leaves.
pub trait Leaves {
    /// Test the primitives in slots `base + i` for every bit i of `bits`
    /// (i < 24); may lower `tmax`. Returns true to end the traversal.
    fn visit(&mut self, base: u32, bits: u32, tmax: &mut f32) -> bool;
}

/// Deep enough for any CwBvh obvhs builds (depth < 32, ≤ 7 pending per level).
const STACK: usize = 256;

/// Bit i of the result is bit i ⊕ `octant` of `m` (8 bits).
#[inline(always)]
fn by_octant(mut m: u32, octant: u32) -> u32 {
    if octant & 4 != 0 {
        m = ((m & 0x0f) << 4) | ((m >> 4) & 0x0f);
    }
    if octant & 2 != 0 {
        m = ((m & 0x33) << 2) | ((m >> 2) & 0x33);
    }
    if octant & 1 != 0 {
        m = ((m & 0x55) << 1) | ((m >> 1) & 0x55);
    }
    m
}

/// Traverse `nodes` (root at 0) with the ray in (r.tmin, tmax). Returns true if
/// the leaves ended it early.
#[inline(always)]
pub fn traverse<L: Leaves>(
    nodes: &[CwBvhNode],
    r: &NodeRay,
    mut tmax: f32,
    leaves: &mut L,
) -> bool {
    if nodes.is_empty() {
        return false;
    }
    let mut stack = [(0u32, 0f32); STACK];
    let mut sp = 0usize;
    let mut tnear = [0f32; 8];
    let mut node = 0u32;
    loop {
        let n = &nodes[node as usize];
        let hits = child_hits(n, r, tmax, &mut tnear);
        let imask = n.imask as u32;
        let mut leaf = hits & !imask;
        if leaf != 0 {
            let mut bits = 0u32;
            while leaf != 0 {
                let c = leaf.trailing_zeros() as usize;
                leaf &= leaf - 1;
                let m = n.child_meta[c] as u32;
                bits |= (m >> 5) << (m & 31);
            }
            if bits != 0 && leaves.visit(n.primitive_base_idx, bits, &mut tmax) {
                return true;
            }
        }
        // inner children, far first so the nearest is popped next
        let mut order = by_octant(hits & imask, r.octant);
        while order != 0 {
            let i = 31 - order.leading_zeros();
            order &= !(1 << i);
            let c = i ^ r.octant;
            let child = n.child_base_idx + (imask & ((1 << c) - 1)).count_ones();
            stack[sp] = (child, tnear[c as usize]);
            sp += 1;
        }
        loop {
            if sp == 0 {
                return false;
            }
            sp -= 1;
            let (c, t) = stack[sp];
            if t <= tmax {
                node = c;
                break;
            }
        }
    }
}
