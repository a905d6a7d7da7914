//! A BVH too large for float nodes in cache: its top nodes keep float boxes
//! (`WideNode`: fewer operations a test, the builder's exact boxes) and the
//! rest are quantised (`CwBvhNode`, 80 instead of 256 bytes). Most node
//! visits are near the root, where a few float nodes stay in cache; the many
//! deep nodes, which wait on memory, take a third of the bytes.
//!
//! The nodes are renumbered breadth first (each node's inner children stay
//! contiguous, in slot order), so the top of the tree is one index range:
//! nodes below `split` are float, the others quantised.

use super::node_test::NodeRay;
use super::simd4::prefetch_lines;
use super::traverse::{Step, Tree, node_step};
use super::wide_node::{WideNode, quantise};
use obvhs::cwbvh::node::CwBvhNode;
use rayon::prelude::*;

#[derive(PartialEq)]
pub struct HybridNodes {
    /// Nodes 0 .. split.
    float: Vec<WideNode>,
    /// Nodes split .. (at `node − split`).
    quant: Vec<CwBvhNode>,
    split: u32,
}

impl HybridNodes {
    /// The tree of `nodes` (root at 0), its first `float_bytes` of nodes in
    /// breadth-first order kept float.
    pub fn new(nodes: &[WideNode], float_bytes: usize) -> HybridNodes {
        let bfs = breadth_first(nodes);
        let split = (float_bytes / std::mem::size_of::<WideNode>()).min(bfs.len());
        let quant = bfs[split..].par_iter().map(quantise).collect();
        let mut float = bfs;
        float.truncate(split);
        HybridNodes {
            float,
            quant,
            split: split as u32,
        }
    }

    /// How many nodes are float.
    #[cfg(test)]
    pub fn float_nodes(&self) -> usize {
        self.float.len()
    }

    pub fn bytes(&self) -> usize {
        std::mem::size_of_val(&self.float[..]) + std::mem::size_of_val(&self.quant[..])
    }
}

/// The same tree renumbered breadth first: node i's inner children are a
/// contiguous block at its new `child_base`, in the same slot order.
fn breadth_first(nodes: &[WideNode]) -> Vec<WideNode> {
    let mut order: Vec<u32> = Vec::with_capacity(nodes.len());
    let mut out: Vec<WideNode> = Vec::with_capacity(nodes.len());
    if nodes.is_empty() {
        return out;
    }
    order.push(0);
    let mut head = 0;
    while head < order.len() {
        let mut n = nodes[order[head] as usize];
        head += 1;
        let first = order.len() as u32;
        for k in 0..n.imask.count_ones() {
            order.push(n.child_base + k);
        }
        n.child_base = first;
        out.push(n);
    }
    debug_assert_eq!(out.len(), nodes.len());
    out
}

impl Tree for HybridNodes {
    #[inline(always)]
    fn is_empty(&self) -> bool {
        self.float.is_empty() && self.quant.is_empty()
    }
    #[inline(always)]
    fn step<const AVX2: bool>(
        &self,
        node: u32,
        r: &NodeRay,
        tmax: f32,
        tnear: &mut [f32; 8],
    ) -> Step {
        if node < self.split {
            node_step::<WideNode, AVX2>(&self.float[node as usize], r, tmax, tnear)
        } else {
            node_step::<CwBvhNode, AVX2>(&self.quant[(node - self.split) as usize], r, tmax, tnear)
        }
    }
    #[inline(always)]
    fn prefetch(&self, node: u32) {
        if node < self.split {
            prefetch_lines(self.float.as_ptr().wrapping_add(node as usize));
        } else {
            prefetch_lines(
                self.quant
                    .as_ptr()
                    .wrapping_add((node - self.split) as usize),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Breadth-first renumbering keeps the tree: the same nodes reached by the
    /// same child slots, level by level.
    #[test]
    fn breadth_first_order_is_the_same_tree() {
        // depth first as emitted: root's inner children A, B at 1, 2 (slots
        // 1 and 5); A's child C at 5, B's children D, E at 3, 4
        let mut d = [super::super::wide_node::EMPTY; 6];
        let prim = [100, 101, 102, 104, 105, 103]; // 100 + letter
        let kids = [(0b10_0010, 1), (0b1, 5), (0b11, 3), (0, 0), (0, 0), (0, 0)];
        for i in 0..6 {
            d[i].prim_base = prim[i];
            (d[i].imask, d[i].child_base) = kids[i];
        }
        let b = breadth_first(&d);
        let prims: Vec<u32> = b.iter().map(|x| x.prim_base).collect();
        assert_eq!(prims, [100, 101, 102, 103, 104, 105]);
        let bases: Vec<u32> = b.iter().map(|x| x.child_base).collect();
        assert_eq!(bases[..3], [1, 3, 4]);
        assert_eq!(
            b.iter().map(|x| x.imask).collect::<Vec<_>>(),
            [0b10_0010, 1, 0b11, 0, 0, 0]
        );
    }
}
