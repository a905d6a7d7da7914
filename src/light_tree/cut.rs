//! The lightcut of one shading point: a set of nodes covering every light once, each
//! standing for its lights by its representative (estimate = the representative's exact
//! contribution × node intensity / representative intensity), refined largest error
//! bound first.

use super::build::{LightTree, Node};
use crate::Rgb;
use glam::Vec3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// What a cut needs from the shading point.
pub trait CutEval {
    /// Light `i`'s contribution at the shading point, visibility included, and the part of
    /// it a clamp removed (both zero when it does not reach the point).
    fn light(&mut self, i: u32) -> (Rgb, Rgb);
    /// An upper bound, per unit of intensity, of what any light of `node` can contribute
    /// (material × geometric term, from its box and normal cone; visibility bounded by 1).
    fn bound(&self, node: &Node) -> f32;
}

/// A cut's estimate, the clamped part of it, and its size.
#[derive(Clone, Copy, Debug, Default)]
pub struct CutResult {
    pub value: Rgb,
    pub clamped: Rgb,
    pub size: usize,
}

struct Entry {
    error: f32,
    node: u32,
    value: Rgb,
    clamped: Rgb,
}

impl PartialEq for Entry {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        self.error
            .total_cmp(&o.error)
            .then_with(|| o.node.cmp(&self.node))
    }
}

/// Walter et al.'s cosine bound: the largest cos θ to the normal `n` from `x` over the box
/// [lo, hi], from the box's extent in a frame around `n` (0 when the box lies behind).
pub fn cos_bound(x: Vec3, n: Vec3, lo: Vec3, hi: Vec3) -> f32 {
    let frame = crate::bsdf::Frame::from_normal(n);
    let (mut l, mut h) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for c in 0..8 {
        let corner = Vec3::new(
            if c & 1 == 0 { lo.x } else { hi.x },
            if c & 2 == 0 { lo.y } else { hi.y },
            if c & 4 == 0 { lo.z } else { hi.z },
        );
        let q = frame.to_local(corner - x);
        l = l.min(q);
        h = h.max(q);
    }
    if h.z <= 0.0 {
        return 0.0;
    }
    let min_sq = |a: f32, b: f32| {
        if a <= 0.0 && b >= 0.0 {
            0.0
        } else {
            (a * a).min(b * b)
        }
    };
    let r2 = min_sq(l.x, h.x) + min_sq(l.y, h.y);
    if r2 <= 0.0 {
        return 1.0;
    }
    h.z / (r2 + h.z * h.z).sqrt()
}

/// The largest cosine at a light of `node` (normal cone around `axis`, n · axis ≥
/// `cos_spread`) toward the point `x`: 1 without a cone.
pub fn emitter_cos_bound(node: &Node, x: Vec3) -> f32 {
    if node.cos_spread < -1.0 {
        return 1.0;
    }
    // the smallest angle between the axis and a direction from the box to x
    let c = cos_bound(x, -node.axis, node.lo, node.hi);
    let alpha = c.clamp(-1.0, 1.0).acos();
    let theta = node.cos_spread.clamp(-1.0, 1.0).acos();
    (alpha - theta).max(0.0).cos()
}

/// The lightcut through `tree` at the shading point `eval`: refine while the largest error
/// bound exceeds `error_ratio` × the estimate's largest channel and the cut has fewer than
/// `max_cut` nodes. A child whose representative is its parent's reuses its contribution.
pub fn lightcut(
    tree: &LightTree,
    eval: &mut impl CutEval,
    error_ratio: f32,
    max_cut: usize,
) -> CutResult {
    if tree.is_empty() {
        return CutResult::default();
    }
    let nodes = &tree.nodes;
    // node i with its representative's contribution (v, c)
    let entry = |eval: &dyn CutEval, i: u32, (v, c): (Rgb, Rgb)| {
        let n = &nodes[i as usize];
        let rep = tree.intensity[n.rep as usize];
        let scale = if rep > 0.0 { n.intensity / rep } else { 0.0 };
        let error = match n.children {
            None => 0.0,
            Some(_) => n.intensity * eval.bound(n),
        };
        Entry {
            error,
            node: i,
            value: v * scale,
            clamped: c * scale,
        }
    };
    let rv = eval.light(nodes[0].rep);
    let root = entry(eval, 0, rv);
    let mut total = root.value;
    let mut clamped = root.clamped;
    let mut heap = BinaryHeap::new();
    heap.push(root);
    while heap.len() < max_cut.max(1) {
        let Some(top) = heap.peek() else { break };
        if !(top.error > error_ratio * total.max_element()) {
            break;
        }
        let top = heap.pop().expect("peeked");
        let n = &nodes[top.node as usize];
        let Some(children) = n.children else {
            heap.push(top);
            break;
        };
        total -= top.value;
        clamped -= top.clamped;
        let rep_i = tree.intensity[n.rep as usize];
        let unscale = if n.intensity > 0.0 {
            rep_i / n.intensity
        } else {
            0.0
        };
        let rep_value = (top.value * unscale, top.clamped * unscale);
        for c in children {
            let cn = &nodes[c as usize];
            let vc = if cn.rep == n.rep {
                rep_value
            } else {
                eval.light(cn.rep)
            };
            let e = entry(eval, c, vc);
            total += e.value;
            clamped += e.clamped;
            heap.push(e);
        }
    }
    // sum in a fixed order (the heap's is not): the same value on any thread
    let mut cut: Vec<Entry> = heap.into_vec();
    cut.sort_unstable_by_key(|e| e.node);
    let (value, clamped) = cut.iter().fold((Rgb::ZERO, Rgb::ZERO), |(v, c), e| {
        (v + e.value, c + e.clamped)
    });
    CutResult {
        value: value.max(Rgb::ZERO),
        clamped: clamped.max(Rgb::ZERO),
        size: cut.len(),
    }
}
