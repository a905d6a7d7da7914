//! Our own traversal of 8-wide nodes (`wide_node::Node8`: float boxes, or
//! obvhs's quantised CwBvh layout; both with obvhs's slot order): a stack of (node, entry t),
//! children pushed far to near in the order the ray's octant gives (obvhs
//! arranges each node's slots so that slot ⊕ octant runs near to far), entries
//! behind the current closest hit dropped when popped, and each node's leaf
//! children handed to the caller at once as one bit set of primitive slots.

use super::node_test::NodeRay;
use super::simd4::prefetch_all;
use super::wide_node::Node8;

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
/// the leaves ended it early. On x86_64 CPUs with AVX2 (and POPCNT, LZCNT,
/// BMI) the same code is compiled for those instructions and chosen at run
/// time; the arithmetic is the same IEEE operations (no fused multiply-add).
#[inline(always)]
pub fn traverse<N: Node8, L: Leaves>(nodes: &[N], r: &NodeRay, tmax: f32, leaves: &mut L) -> bool {
    #[cfg(target_arch = "x86_64")]
    if modern_x86() {
        // SAFETY: the CPU has the features `traverse_modern` is compiled for.
        return unsafe { traverse_modern(nodes, r, tmax, leaves) };
    }
    traverse_body::<N, L, false>(nodes, r, tmax, leaves)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn traverse_modern<N: Node8, L: Leaves>(
    nodes: &[N],
    r: &NodeRay,
    tmax: f32,
    leaves: &mut L,
) -> bool {
    traverse_body::<N, L, true>(nodes, r, tmax, leaves)
}

/// Whether this CPU runs `traverse_modern` (detected once).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn modern_x86() -> bool {
    use std::sync::atomic::{AtomicU8, Ordering};
    static STATE: AtomicU8 = AtomicU8::new(0);
    match STATE.load(Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => {
            let yes = std::is_x86_feature_detected!("avx2")
                && std::is_x86_feature_detected!("bmi1")
                && std::is_x86_feature_detected!("bmi2")
                && std::is_x86_feature_detected!("lzcnt")
                && std::is_x86_feature_detected!("popcnt");
            STATE.store(if yes { 1 } else { 2 }, Ordering::Relaxed);
            yes
        }
    }
}

#[inline(always)]
fn traverse_body<N: Node8, L: Leaves, const AVX2: bool>(
    nodes: &[N],
    r: &NodeRay,
    mut tmax: f32,
    leaves: &mut L,
) -> bool {
    if nodes.is_empty() {
        return false;
    }
    let mut stack = [std::mem::MaybeUninit::<(u32, f32)>::uninit(); STACK];
    let mut sp = 0usize;
    let mut tnear = [0f32; 8];
    let mut node = 0u32;
    loop {
        let n = &nodes[node as usize];
        let hits = n.hits::<AVX2>(r, tmax, &mut tnear);
        let imask = n.imask();
        // inner children, far first so the nearest is popped next; their
        // nodes are fetched while the leaves are tested
        let mut order = by_octant(hits & imask, r.octant);
        while order != 0 {
            let i = 31 - order.leading_zeros();
            order &= !(1 << i);
            let c = i ^ r.octant;
            let child = n.child_base() + (imask & ((1 << c) - 1)).count_ones();
            prefetch_all(&nodes[child as usize]);
            stack[sp].write((child, tnear[c as usize]));
            sp += 1;
        }
        let mut leaf = hits & !imask;
        if leaf != 0 {
            let mut bits = 0u32;
            while leaf != 0 {
                let c = leaf.trailing_zeros() as usize;
                leaf &= leaf - 1;
                let m = n.meta(c);
                bits |= (m >> 5) << (m & 31);
            }
            if bits != 0 && leaves.visit(n.prim_base(), bits, &mut tmax) {
                return true;
            }
        }
        loop {
            if sp == 0 {
                return false;
            }
            sp -= 1;
            // SAFETY: entries below sp were written above
            let (c, t) = unsafe { stack[sp].assume_init() };
            if t <= tmax {
                node = c;
                break;
            }
        }
    }
}
