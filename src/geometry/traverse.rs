//! Our own traversal of 8-wide nodes (`wide_node::Node8`: float boxes, or
//! obvhs's quantised CwBvh layout; both with obvhs's slot order): a stack of (node, entry t),
//! children pushed far to near in the order the ray's octant gives (obvhs
//! arranges each node's slots so that slot ⊕ octant runs near to far), entries
//! behind the current closest hit dropped when popped, and each node's leaf
//! children handed to the caller at once as one bit set of primitive slots.

use super::node_test::NodeRay;
use super::simd4::prefetch_lines;
use super::wide_node::Node8;

/// One node visit: which children the ray enters, and the node's fields.
pub struct Step {
    /// Bit c: the ray enters child slot c.
    pub hits: u32,
    /// Bit c: slot c is an inner node.
    pub imask: u32,
    /// First node of the inner children.
    pub child_base: u32,
    /// First primitive slot of the leaf children.
    pub prim_base: u32,
    /// CwBvh child meta, byte c for slot c (see `WideNode::meta`).
    pub meta: u64,
}

/// A tree of 8-wide nodes the traversal runs over (root at node 0).
pub trait Tree {
    fn is_empty(&self) -> bool;
    /// Test node `node`'s children (`AVX2` only in code compiled for it);
    /// `tnear[c]` is where the ray enters child c.
    fn step<const AVX2: bool>(
        &self,
        node: u32,
        r: &NodeRay,
        tmax: f32,
        tnear: &mut [f32; 8],
    ) -> Step;
    /// Start fetching node `node` (an index past the end is harmless).
    fn prefetch(&self, node: u32);
}

/// The visit of one node of layout `N`.
#[inline(always)]
pub fn node_step<N: Node8, const AVX2: bool>(
    n: &N,
    r: &NodeRay,
    tmax: f32,
    tnear: &mut [f32; 8],
) -> Step {
    Step {
        hits: n.hits::<AVX2>(r, tmax, tnear),
        imask: n.imask(),
        child_base: n.child_base(),
        prim_base: n.prim_base(),
        meta: n.meta8(),
    }
}

impl<N: Node8> Tree for [N] {
    #[inline(always)]
    fn is_empty(&self) -> bool {
        <[N]>::is_empty(self)
    }
    #[inline(always)]
    fn step<const AVX2: bool>(
        &self,
        node: u32,
        r: &NodeRay,
        tmax: f32,
        tnear: &mut [f32; 8],
    ) -> Step {
        node_step::<N, AVX2>(&self[node as usize], r, tmax, tnear)
    }
    #[inline(always)]
    fn prefetch(&self, node: u32) {
        prefetch_lines(self.as_ptr().wrapping_add(node as usize));
    }
}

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
pub fn traverse<T: Tree + ?Sized, L: Leaves>(
    nodes: &T,
    r: &NodeRay,
    tmax: f32,
    leaves: &mut L,
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if modern_x86() {
        // SAFETY: the CPU has the features `traverse_modern` is compiled for.
        return unsafe { traverse_modern(nodes, r, tmax, leaves) };
    }
    traverse_body::<T, L, false>(nodes, r, tmax, leaves)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,lzcnt,popcnt")]
unsafe fn traverse_modern<T: Tree + ?Sized, L: Leaves>(
    nodes: &T,
    r: &NodeRay,
    tmax: f32,
    leaves: &mut L,
) -> bool {
    traverse_body::<T, L, true>(nodes, r, tmax, leaves)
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
fn traverse_body<T: Tree + ?Sized, L: Leaves, const AVX2: bool>(
    nodes: &T,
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
        let s = nodes.step::<AVX2>(node, r, tmax, &mut tnear);
        // inner children, far first so the nearest is popped next; their
        // nodes are fetched while the leaves are tested
        let mut order = by_octant(s.hits & s.imask, r.octant);
        while order != 0 {
            let i = 31 - order.leading_zeros();
            order &= !(1 << i);
            let c = i ^ r.octant;
            let child = s.child_base + (s.imask & ((1 << c) - 1)).count_ones();
            nodes.prefetch(child);
            stack[sp].write((child, tnear[(c & 7) as usize]));
            sp += 1;
        }
        let mut leaf = s.hits & !s.imask;
        if leaf != 0 {
            let mut bits = 0u32;
            while leaf != 0 {
                let c = leaf.trailing_zeros();
                leaf &= leaf - 1;
                let m = (s.meta >> (8 * c)) as u32 & 0xff;
                bits |= (m >> 5) << (m & 31);
            }
            if bits != 0 && leaves.visit(s.prim_base, bits, &mut tmax) {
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

impl<N: Node8> Tree for Vec<N> {
    #[inline(always)]
    fn is_empty(&self) -> bool {
        <[N]>::is_empty(self)
    }
    #[inline(always)]
    fn step<const AVX2: bool>(
        &self,
        node: u32,
        r: &NodeRay,
        tmax: f32,
        tnear: &mut [f32; 8],
    ) -> Step {
        self[..].step::<AVX2>(node, r, tmax, tnear)
    }
    #[inline(always)]
    fn prefetch(&self, node: u32) {
        self[..].prefetch(node);
    }
}
