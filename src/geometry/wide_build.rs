//! Our own collapse of obvhs's BVH2 into float 8-wide nodes, in parallel.
//! It makes the tree obvhs's `bvh2_to_cwbvh` makes — the same SAH cost
//! table (the CwBvh paper's: a node is a leaf of ≤ 3 primitives, an inner
//! node, or distributes its slots over its two children), the same greedy
//! assignment of children to octant slots, the same depth-first node and
//! primitive order — but writes float boxes straight from the BVH2 (no
//! quantisation), and both passes split over subtrees. Every value is a pure
//! function of the BVH2, so the result does not depend on the thread count
//! (a unit test checks it against obvhs's sequential conversion).

use super::wide_node::{EMPTY, WideNode};
use glam::{Vec3A, vec3a};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::PlocBuilder;

/// The wide BVH over `boxes`: obvhs's PLOC build and reinsertion (the steps of
/// its `build_cwbvh`), then [`collapse`] with ≤ 3 primitives per leaf child.
/// Returns the nodes and, per leaf slot, the index into `boxes`.
pub fn build(boxes: &[Aabb], p: BvhBuildParams) -> (Vec<WideNode>, Vec<u32>) {
    if boxes.is_empty() {
        return (Vec::new(), Vec::new());
    }
    let mut bvh2 = bvh2(boxes, p);
    ReinsertionOptimizer::default().run(&mut bvh2, p.reinsertion_batch_ratio, None);
    collapse(&bvh2, p.max_prims_per_leaf)
}

fn bvh2(boxes: &[Aabb], p: BvhBuildParams) -> Bvh2 {
    PlocBuilder::with_capacity(boxes.len()).build(
        p.ploc_search_distance,
        boxes,
        (0..boxes.len() as u32).collect(),
        p.sort_precision,
        p.search_depth_threshold,
    )
}

const LEAF: u8 = 0;
const INTERNAL: u8 = 1;
const DISTRIBUTE: u8 = 2;
/// No split found (a slot count of 0–6 is a split's side).
const NONE: u8 = 7;
/// A primitive's SAH cost relative to a node's (the CwBvh paper's value).
const PRIM_COST: f32 = 0.3;
/// Subtrees with fewer primitives are done on one thread (layout passes).
const SPLIT: u32 = 4096;
/// The cost pass splits the BVH2's top levels over threads.
const SPLIT_DEPTH: u32 = 10;

/// What a BVH2 node becomes for a given number of extra slots, in one byte
/// (kind in bits 6–7, the slots given to the left child in bits 0–2 and to
/// the right one in bits 3–5): the table is 7 bytes a node. The costs the
/// choice was made by live only on the cost pass's stack.
#[derive(Clone, Copy, Default, PartialEq, Debug)]
struct Decision(u8);

impl Decision {
    fn new(kind: u8, left: u8, right: u8) -> Decision {
        Decision(kind << 6 | right << 3 | left)
    }
    fn kind(self) -> u8 {
        self.0 >> 6
    }
    fn left(self) -> usize {
        (self.0 & 7) as usize
    }
    fn right(self) -> usize {
        (self.0 >> 3 & 7) as usize
    }
}

/// A slice written at disjoint indices from several threads.
pub(super) struct Shared<T>(pub(super) *mut T);
// SAFETY: each index is written by exactly one task (the one owning the
// subtree it belongs to) and read only after every writer has joined.
unsafe impl<T> Sync for Shared<T> {}
unsafe impl<T> Send for Shared<T> {}
impl<T> Shared<T> {
    /// SAFETY: `i` in bounds and written by this task only.
    pub(super) unsafe fn write(&self, i: usize, v: T) {
        unsafe { self.0.add(i).write(v) }
    }
}

/// The wide nodes (root at 0) and, per leaf slot, the BVH2 primitive index.
/// `max_prims` (1–3) bounds a leaf child's primitives.
pub fn collapse(bvh2: &Bvh2, max_prims: u32) -> (Vec<WideNode>, Vec<u32>) {
    let n2 = bvh2.nodes.len();
    if n2 == 0 {
        return (Vec::new(), Vec::new());
    }
    let max_prims = max_prims.clamp(1, 3);
    let mut decisions = vec![[Decision::default(); 7]; n2];
    let mut prims = vec![0u32; n2];
    {
        let c = Cost {
            bvh2,
            max_prims,
            dec: Shared(decisions.as_mut_ptr()),
            prims: Shared(prims.as_mut_ptr()),
        };
        c.run(0, 0);
    }
    let mut layout = Layout {
        bvh2,
        dec: &decisions,
        prims: &prims,
        count8: vec![0u32; n2],
    };
    let total = {
        let count8 = Shared(layout.count8.as_mut_ptr());
        layout.count(0, &count8)
    };
    let mut nodes = vec![EMPTY; total as usize];
    let mut indices = vec![0u32; prims[0] as usize];
    {
        let out = Emit {
            l: &layout,
            nodes: Shared(nodes.as_mut_ptr()),
            indices: Shared(indices.as_mut_ptr()),
        };
        out.node(0, 0, 1, 0);
    }
    (nodes, indices)
}

/// The SAH cost table, bottom-up.
struct Cost<'a> {
    bvh2: &'a Bvh2,
    max_prims: u32,
    dec: Shared<[Decision; 7]>,
    prims: Shared<u32>,
}

impl Cost<'_> {
    /// Fills `dec[node]` and `prims[node]` for the subtree; returns its
    /// primitive count and its costs for 0–6 extra slots.
    fn run(&self, node: usize, depth: u32) -> (u32, [f32; 7]) {
        let n = &self.bvh2.nodes[node];
        let half_area = n.aabb().half_area();
        let mut d = [Decision::default(); 7];
        let mut cost = [0f32; 7];
        let count;
        if n.is_leaf() {
            assert!(n.prim_count == 1, "the BVH2 has one primitive per leaf");
            count = 1;
            cost = [half_area * count as f32 * PRIM_COST; 7];
            d = [Decision::new(LEAF, 0, 0); 7];
        } else {
            let (a, b) = (n.first_index as usize, n.first_index as usize + 1);
            let ((ca, da), (cb, db)) = if depth < SPLIT_DEPTH {
                rayon::join(|| self.run(a, depth + 1), || self.run(b, depth + 1))
            } else {
                (self.run(a, depth + 1), self.run(b, depth + 1))
            };
            count = ca + cb;
            let cost_leaf = if count <= self.max_prims {
                count as f32 * half_area * PRIM_COST
            } else {
                f32::INFINITY
            };
            let (mut best, mut left, mut right) = (f32::INFINITY, NONE, NONE);
            for k in 0..7 {
                let c = da[k] + db[6 - k];
                if c < best {
                    (best, left, right) = (c, k as u8, 6 - k as u8);
                }
            }
            let cost_internal = best + half_area;
            (cost[0], d[0]) = if cost_leaf < cost_internal {
                (cost_leaf, Decision::new(LEAF, left, right))
            } else {
                (cost_internal, Decision::new(INTERNAL, left, right))
            };
            for i in 1..7 {
                let (mut best, mut left, mut right) = (cost[i - 1], NONE, NONE);
                for k in 0..i {
                    let c = da[k] + db[i - k - 1];
                    if c < best {
                        (best, left, right) = (c, k as u8, (i - k - 1) as u8);
                    }
                }
                (cost[i], d[i]) = if left != NONE {
                    (best, Decision::new(DISTRIBUTE, left, right))
                } else {
                    (cost[i - 1], d[i - 1])
                };
            }
        }
        // SAFETY: this task owns `node`.
        unsafe {
            self.dec.write(node, d);
            self.prims.write(node, count);
        }
        (count, cost)
    }
}

struct Layout<'a> {
    bvh2: &'a Bvh2,
    dec: &'a [[Decision; 7]],
    prims: &'a [u32],
    /// Wide nodes in the subtree of a BVH2 node that becomes a wide node.
    count8: Vec<u32>,
}

impl Layout<'_> {
    /// The BVH2 nodes that become the children of wide node `node`, in
    /// BVH2 order (obvhs's `get_children`), and how many.
    fn children(&self, node: usize) -> ([u32; 8], usize) {
        let mut out = [u32::MAX; 8];
        let mut k = 0;
        self.gather(node, 0, &mut out, &mut k);
        (out, k)
    }

    fn gather(&self, node: usize, i: usize, out: &mut [u32; 8], k: &mut usize) {
        let n = &self.bvh2.nodes[node];
        if n.is_leaf() {
            out[*k] = node as u32;
            *k += 1;
            return;
        }
        let d = self.dec[node][i];
        for (child, j) in [(n.first_index, d.left()), (n.first_index + 1, d.right())] {
            if self.dec[child as usize][j].kind() == DISTRIBUTE {
                self.gather(child as usize, j, out, k);
            } else {
                out[*k] = child;
                *k += 1;
            }
        }
    }

    fn is_inner(&self, child: u32) -> bool {
        self.dec[child as usize][0].kind() == INTERNAL
    }

    /// Wide nodes in the subtree of `node` (a wide node), filling `count8`.
    fn count(&self, node: usize, out: &Shared<u32>) -> u32 {
        let (ch, k) = self.children(node);
        let mut inner = [0u32; 8];
        let mut ni = 0;
        for &c in &ch[..k] {
            if self.is_inner(c) {
                inner[ni] = c;
                ni += 1;
            }
        }
        let inner = &inner[..ni];
        let sum: u32 = if self.prims[node] > SPLIT {
            use rayon::prelude::*;
            inner.par_iter().map(|&c| self.count(c as usize, out)).sum()
        } else {
            inner.iter().map(|&c| self.count(c as usize, out)).sum()
        };
        // SAFETY: this task owns `node`.
        unsafe { out.write(node, 1 + sum) };
        1 + sum
    }

    /// obvhs's greedy assignment of children to the 8 octant slots: the
    /// cheapest (child, slot) pair by `direction · (child centre − centre)`
    /// first.
    fn order(&self, node: usize, ch: [u32; 8], k: usize) -> [u32; 8] {
        let p = self.bvh2.nodes[node].aabb().center();
        let mut cost = [[f32::MAX; 8]; 8];
        for (row, &child) in cost.iter_mut().zip(&ch[..k]) {
            let v = self.bvh2.nodes[child as usize].aabb().center() - p;
            for (s, x) in row.iter_mut().enumerate() {
                *x = octant_direction(s).dot(v);
            }
        }
        let mut slot_of = [usize::MAX; 8];
        let mut filled = [false; 8];
        loop {
            let (mut min, mut ms, mut mc) = (f32::MAX, usize::MAX, usize::MAX);
            for c in 0..k {
                if slot_of[c] != usize::MAX {
                    continue;
                }
                for s in 0..8 {
                    if !filled[s] && cost[c][s] < min {
                        (min, ms, mc) = (cost[c][s], s, c);
                    }
                }
            }
            if ms == usize::MAX {
                break;
            }
            filled[ms] = true;
            slot_of[mc] = ms;
        }
        let mut out = [u32::MAX; 8];
        for c in 0..k {
            out[slot_of[c]] = ch[c];
        }
        out
    }
}

fn octant_direction(s: usize) -> Vec3A {
    let f = |bit: usize| if s & bit != 0 { -1.0 } else { 1.0 };
    vec3a(f(4), f(2), f(1))
}

struct Emit<'a> {
    l: &'a Layout<'a>,
    nodes: Shared<WideNode>,
    indices: Shared<u32>,
}

impl Emit<'_> {
    /// Write wide node `at` for BVH2 node `node`, its children's block from
    /// wide index `block`, its leaf primitives from slot `prim_at`, and
    /// (recursively) its subtree, as obvhs lays it out depth first: a node's
    /// inner children as one block, then each inner child's subtree in slot
    /// order; a node's leaf primitives, then each inner child's subtree's.
    fn node(&self, node: usize, at: u32, block: u32, prim_at: u32) {
        let l = self.l;
        let (ch, k) = l.children(node);
        let slots = l.order(node, ch, k);
        let mut w = EMPTY;
        w.child_base = block;
        w.prim_base = prim_at;
        let mut next_prim = prim_at;
        for (c, &child) in slots.iter().enumerate() {
            if child == u32::MAX {
                continue;
            }
            let b = l.bvh2.nodes[child as usize].aabb();
            for axis in 0..3 {
                w.b[0][axis][c] = b.min[axis];
                w.b[1][axis][c] = b.max[axis];
            }
            if l.is_inner(child) {
                w.imask |= 1 << c;
                w.meta[c] = (24 + c as u8) | 0b0010_0000;
            } else {
                let count = self.leaf_prims(child as usize, next_prim);
                w.meta[c] = (next_prim - prim_at) as u8
                    | match count {
                        1 => 0b0010_0000,
                        2 => 0b0110_0000,
                        _ => 0b1110_0000,
                    };
                next_prim += count;
            }
        }
        // SAFETY: this task owns wide index `at`.
        unsafe { self.nodes.write(at as usize, w) };
        // (BVH2 node, wide index, its block, its first primitive slot)
        let mut jobs = [(0u32, 0u32, 0u32, 0u32); 8];
        let mut nj = 0;
        let mut next_block = block + w.imask.count_ones();
        for &child in slots.iter() {
            if child != u32::MAX && l.is_inner(child) {
                jobs[nj] = (child, block + nj as u32, next_block, next_prim);
                next_block += l.count8[child as usize] - 1;
                next_prim += l.prims[child as usize];
                nj += 1;
            }
        }
        let run = &|i: usize| {
            let (child, idx, b, p) = jobs[i];
            self.node(child as usize, idx, b, p);
        };
        if l.prims[node] > SPLIT {
            rayon::scope(|s| {
                for i in 0..nj {
                    s.spawn(move |_| run(i));
                }
            });
        } else {
            (0..nj).for_each(run);
        }
    }

    /// Write the primitives under leaf child `node` from slot `at`; their count.
    fn leaf_prims(&self, node: usize, at: u32) -> u32 {
        let n = &self.l.bvh2.nodes[node];
        if n.is_leaf() {
            // SAFETY: slot `at` belongs to this node's leaf range.
            unsafe {
                self.indices.write(
                    at as usize,
                    self.l.bvh2.primitive_indices[n.first_index as usize],
                )
            };
            return 1;
        }
        let a = self.leaf_prims(n.first_index as usize, at);
        a + self.leaf_prims(n.first_index as usize + 1, at + a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::wide_node::{quantise, widen};
    use obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh;

    /// Boxes of a random soup (an LCG: no dependency), some of them equal.
    fn soup(n: usize) -> Vec<Aabb> {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let mut r = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 40) as f32 / (1u64 << 24) as f32
        };
        (0..n)
            .map(|i| {
                if i % 7 == 3 {
                    return Aabb::new(Vec3A::splat(0.5), Vec3A::splat(0.5 + 1e-3));
                }
                let c = vec3a(r(), r(), r()) * 1000.0;
                let e = vec3a(r(), r(), r()) * 20.0;
                Aabb::new(c - e, c + e)
            })
            .collect()
    }

    #[test]
    fn the_collapse_is_obvhs_conversion_with_float_boxes_for_any_thread_count() {
        for n in [1, 2, 3, 5, 9, 100, 20_000] {
            let boxes = soup(n);
            let p = BvhBuildParams::medium_build();
            let mut b2 = bvh2(&boxes, p);
            ReinsertionOptimizer::default().run(&mut b2, p.reinsertion_batch_ratio, None);
            let cw = bvh2_to_cwbvh(&b2, 3, true, true);
            let theirs = widen(&cw, &boxes);
            for threads in [1, 2, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let (nodes, indices) = pool.install(|| collapse(&b2, 3));
                assert_eq!(indices, cw.primitive_indices, "n = {n}");
                assert_eq!(nodes.len(), theirs.len(), "n = {n}");
                for (i, (a, b)) in nodes.iter().zip(&theirs).enumerate() {
                    assert_eq!(a, b, "node {i} of {n}");
                    assert!(quantise(a) == cw.nodes[i], "quantised node {i} of {n}");
                }
            }
        }
    }
}
