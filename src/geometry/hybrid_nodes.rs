//! A BVH too large for float nodes in cache: its top nodes keep float boxes
//! (`WideNode`: fewer operations a test, the builder's exact boxes) and the
//! rest are quantised (`CwBvhNode`, 80 instead of 256 bytes). Most node
//! visits are near the root, where a few float nodes stay in cache; the many
//! deep nodes, which wait on memory, take a third of the bytes.
//!
//! The top nodes are taken breadth first, whole child blocks at a time, and
//! put first; the other nodes follow in their build (depth-first) order, so a
//! deep subtree stays together in memory. Each node's inner children stay
//! contiguous, in slot order: nodes below `split` are float, the others
//! quantised.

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
        let (order, split) = top_first(nodes, float_bytes / std::mem::size_of::<WideNode>());
        let quant = order[split..].par_iter().map(quantise).collect();
        let mut float = order;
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

    /// The root node: float, or quantised when no node is float (None when empty).
    pub fn root(&self) -> Option<Result<&WideNode, &CwBvhNode>> {
        match (self.float.first(), self.quant.first()) {
            (Some(f), _) => Some(Ok(f)),
            (None, Some(q)) => Some(Err(q)),
            (None, None) => None,
        }
    }

    pub fn bytes(&self) -> usize {
        std::mem::size_of_val(&self.float[..]) + std::mem::size_of_val(&self.quant[..])
    }
}

/// The same tree renumbered: the root and then whole child blocks breadth
/// first while they fit in `max_top` nodes, then every other node in its
/// old order. Returns the nodes and how many came from the top. Each node's
/// inner children stay one contiguous block, in slot order.
fn top_first(nodes: &[WideNode], max_top: usize) -> (Vec<WideNode>, usize) {
    if nodes.is_empty() {
        return (vec![], 0);
    }
    let mut top: Vec<u32> = vec![0];
    let mut in_top = vec![false; nodes.len()];
    in_top[0] = true;
    let mut head = 0;
    while head < top.len() {
        let n = &nodes[top[head] as usize];
        head += 1;
        let k = n.imask.count_ones();
        if k == 0 {
            continue;
        }
        if top.len() + k as usize > max_top {
            break;
        }
        for c in n.child_base..n.child_base + k {
            top.push(c);
            in_top[c as usize] = true;
        }
    }
    if max_top == 0 {
        top.clear();
        in_top[0] = false;
    }
    let split = top.len();
    let mut order = top;
    order.extend((0..nodes.len() as u32).filter(|&i| !in_top[i as usize]));
    let mut new_of = vec![0u32; nodes.len()];
    for (new, &old) in order.iter().enumerate() {
        new_of[old as usize] = new as u32;
    }
    let out = order
        .iter()
        .map(|&old| {
            let mut n = nodes[old as usize];
            if n.imask != 0 {
                n.child_base = new_of[n.child_base as usize];
            }
            n
        })
        .collect();
    (out, split)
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

    /// Top-first renumbering keeps the tree: the same nodes reached by the
    /// same child slots; the top breadth first, the rest in old order.
    #[test]
    fn top_first_order_is_the_same_tree() {
        // depth first as emitted: root's inner children A, B at 1, 2 (slots
        // 1 and 5); A's child C at 5, B's children D, E at 3, 4
        let mut d = [super::super::wide_node::EMPTY; 6];
        let prim = [100, 101, 102, 104, 105, 103]; // 100 + letter
        let kids = [(0b10_0010, 1), (0b1, 5), (0b11, 3), (0, 0), (0, 0), (0, 0)];
        for i in 0..6 {
            d[i].prim_base = prim[i];
            (d[i].imask, d[i].child_base) = kids[i];
        }
        let key = |b: &[WideNode]| -> Vec<(u32, u8, u32)> {
            b.iter()
                .map(|x| (x.prim_base, x.imask, x.child_base))
                .collect()
        };
        // everything on top: breadth first
        let (b, split) = top_first(&d, 6);
        assert_eq!(split, 6);
        let want = [
            (100, 0b10_0010, 1),
            (101, 1, 3),
            (102, 0b11, 4),
            (103, 0, 0),
            (104, 0, 0),
            (105, 0, 0),
        ];
        assert_eq!(key(&b), want);
        // top = root, A, B, C (D, E's block does not fit): D, E follow in old order
        let (b, split) = top_first(&d, 4);
        assert_eq!(split, 4);
        let want = [
            (100, 0b10_0010, 1),
            (101, 1, 3),
            (102, 0b11, 4),
            (103, 0, 0),
            (104, 0, 0),
            (105, 0, 0),
        ];
        assert_eq!(key(&b), want);
        // top = root only: the rest in old order
        let (b, split) = top_first(&d, 2);
        assert_eq!(split, 1);
        let want = [
            (100, 0b10_0010, 1),
            (101, 1, 5),
            (102, 0b11, 3),
            (104, 0, 0),
            (105, 0, 0),
            (103, 0, 0),
        ];
        assert_eq!(key(&b), want);
        // no top: the old order
        let (b, split) = top_first(&d, 0);
        assert_eq!(split, 0);
        assert_eq!(key(&b), key(&d));
    }
}
