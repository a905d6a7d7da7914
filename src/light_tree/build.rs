//! The light tree's build: lights sorted by the Morton code of their position in the
//! lights' bounding box, then split in halves recursively (a balanced binary tree).

use crate::sampling::hash::mix64;
use glam::Vec3;

/// A light as the tree sees it: where it is, a scalar bound of its intensity (the
/// largest channel of its power times its largest BSDF value), and the normal of the side
/// it emits to (zero: every side).
#[derive(Clone, Copy, Debug)]
pub struct TreeLight {
    pub p: Vec3,
    pub intensity: f32,
    pub n: Vec3,
}

/// A node: its box, total intensity, representative light, children (`None` at a leaf,
/// which holds the light `rep`), and its normal cone: every light's normal n has
/// n · `axis` ≥ `cos_spread` (`cos_spread` < −1 … no bound: the node's lights emit to
/// every side, or its children's cones differ).
#[derive(Clone, Copy, Debug)]
pub struct Node {
    pub lo: Vec3,
    pub hi: Vec3,
    pub intensity: f32,
    pub rep: u32,
    pub children: Option<[u32; 2]>,
    pub axis: Vec3,
    pub cos_spread: f32,
}

/// No normal bound.
const UNBOUNDED: f32 = -2.0;

/// The bin of a normal: its dominant axis and sign (6 bins), or 6 for no normal.
fn bin(n: Vec3) -> usize {
    if n == Vec3::ZERO {
        return 6;
    }
    let a = n.abs();
    let (axis, v) = if a.x >= a.y && a.x >= a.z {
        (0, n.x)
    } else if a.y >= a.z {
        (1, n.y)
    } else {
        (2, n.z)
    };
    2 * axis + (v < 0.0) as usize
}

fn bin_axis(b: usize) -> Vec3 {
    if b >= 6 {
        return Vec3::ZERO;
    }
    let mut a = Vec3::ZERO;
    a[b / 2] = if b % 2 == 0 { 1.0 } else { -1.0 };
    a
}

pub struct LightTree {
    pub nodes: Vec<Node>,
    /// Each light's intensity (representatives scale by node / representative).
    pub intensity: Vec<f32>,
}

/// Spread the low 10 bits of `v` to every third bit.
fn spread(v: u32) -> u32 {
    let mut x = v & 0x3ff;
    x = (x | (x << 16)) & 0x0300_00ff;
    x = (x | (x << 8)) & 0x0300_f00f;
    x = (x | (x << 4)) & 0x030c_30c3;
    (x | (x << 2)) & 0x0924_9249
}

fn morton(p: Vec3, lo: Vec3, inv: Vec3) -> u32 {
    let q = ((p - lo) * inv).clamp(Vec3::ZERO, Vec3::splat(1023.0));
    spread(q.x as u32) | (spread(q.y as u32) << 1) | (spread(q.z as u32) << 2)
}

impl LightTree {
    /// The tree over `lights` (none: an empty tree); `seed` makes the representatives'
    /// choice (the same seed, the same tree).
    pub fn build(lights: &[TreeLight], seed: u64) -> LightTree {
        let mut tree = LightTree {
            nodes: Vec::with_capacity(2 * lights.len()),
            intensity: lights.iter().map(|l| l.intensity).collect(),
        };
        if lights.is_empty() {
            return tree;
        }
        let (lo, hi) = lights.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), l| (lo.min(l.p), hi.max(l.p)),
        );
        let ext = (hi - lo).max(Vec3::splat(1e-20));
        let inv = Vec3::splat(1023.0) / ext;
        // lights binned by the dominant axis of their normal (a cone per bin), each bin in
        // Morton order; the bins' subtrees are joined at the top
        let mut order: Vec<(usize, u32, u32)> = lights
            .iter()
            .enumerate()
            .map(|(i, l)| (bin(l.n), morton(l.p, lo, inv), i as u32))
            .collect();
        order.sort_unstable();
        let idx: Vec<u32> = order.iter().map(|o| o.2).collect();
        let bins: Vec<usize> = order.iter().map(|o| o.0).collect();
        tree.nodes.push(leaf(&lights[idx[0] as usize], idx[0])); // the root's slot
        tree.split(lights, (&idx, &bins), 0, seed);
        tree
    }

    /// Fill node `at` over the lights `idx` (at least one; `bins` their normal bins, sorted):
    /// split between bins first, else in the Morton order's middle.
    fn split(
        &mut self,
        lights: &[TreeLight],
        (idx, bins): (&[u32], &[usize]),
        at: usize,
        seed: u64,
    ) {
        if idx.len() == 1 {
            self.nodes[at] = leaf(&lights[idx[0] as usize], idx[0]);
            return;
        }
        let mid = if bins[0] != bins[bins.len() - 1] {
            let first = bins[0];
            // the bin boundary nearest the middle
            let bounds = (1..bins.len()).filter(|&i| bins[i] != bins[i - 1]);
            let half = bins.len() / 2;
            bounds
                .min_by_key(|&i| i.abs_diff(half))
                .unwrap_or_else(|| bins.iter().position(|&b| b != first).unwrap_or(half))
        } else {
            idx.len() / 2
        };
        let (a, b) = (self.nodes.len(), self.nodes.len() + 1);
        self.nodes.push(self.nodes[at]);
        self.nodes.push(self.nodes[at]);
        self.split(lights, (&idx[..mid], &bins[..mid]), a, seed);
        self.split(lights, (&idx[mid..], &bins[mid..]), b, seed);
        let (na, nb) = (self.nodes[a], self.nodes[b]);
        let intensity = na.intensity + nb.intensity;
        let u = (mix64(seed ^ (at as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)) >> 40) as f32
            / (1u64 << 24) as f32;
        let rep = if intensity > 0.0 && u * intensity >= na.intensity {
            nb.rep
        } else {
            na.rep
        };
        let same = na.axis == nb.axis && na.axis != Vec3::ZERO;
        self.nodes[at] = Node {
            lo: na.lo.min(nb.lo),
            hi: na.hi.max(nb.hi),
            intensity,
            rep,
            children: Some([a as u32, b as u32]),
            axis: if same { na.axis } else { Vec3::ZERO },
            cos_spread: if same {
                na.cos_spread.min(nb.cos_spread)
            } else {
                UNBOUNDED
            },
        };
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>() + self.intensity.len() * 4
    }
}

fn leaf(l: &TreeLight, i: u32) -> Node {
    let axis = bin_axis(bin(l.n));
    Node {
        lo: l.p,
        hi: l.p,
        intensity: l.intensity,
        rep: i,
        children: None,
        axis,
        cos_spread: if axis == Vec3::ZERO {
            UNBOUNDED
        } else {
            l.n.dot(axis)
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_light_is_one_leaf_and_intensities_add_up() {
        let lights: Vec<TreeLight> = (0..37)
            .map(|i| TreeLight {
                p: Vec3::new((i * 7 % 11) as f32, (i % 5) as f32, i as f32 * 0.1),
                intensity: 1.0 + i as f32,
                n: [Vec3::X, -Vec3::Z, Vec3::ZERO][i % 3],
            })
            .collect();
        let t = LightTree::build(&lights, 3);
        assert_eq!(t.nodes.len(), 2 * lights.len() - 1);
        let mut seen = vec![0; lights.len()];
        for n in &t.nodes {
            if n.children.is_none() {
                seen[n.rep as usize] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
        let total: f32 = lights.iter().map(|l| l.intensity).sum();
        assert!((t.nodes[0].intensity - total).abs() < 1e-3 * total);
    }
}
