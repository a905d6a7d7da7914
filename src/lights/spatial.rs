//! Light selection for next-event estimation that depends on where the shading point is (a
//! light BVH, as pbrt-v4's `BVHLightSampler` and Cycles' light tree): the finite lights sit
//! in a binary tree (`light_tree::LightTree`: Morton order, split by the emitting side's
//! axis); from the root, a child is taken with probability proportional to its importance
//! at the point x,
//!
//!   I(node, x, n) = power · cos θ′ · cos θ′ᵢ / max(|x − c|², r²),
//!
//! (c, r) the bounding sphere of the node's lights (their extents included), θ′ = max(0,
//! θ_w − θ_o − θ_b) the angle between the node's emitting axis and the direction to x
//! less the axis cone's half-angle θ_o and the sphere's angular radius θ_b (cos θ′ = 1 for
//! lights that emit to every side), θ′ᵢ = max(0, θᵢ − θ_b) the angle between the receiver's
//! geometric normal n (either side: transmission and two-sided shading receive from both)
//! and the direction to c less θ_b. Together the two cosines over d² bound the form factor:
//! inside a uniformly emitting sphere (the white furnace) every light gets about its area's
//! share, as the choice by power gives. A node whose lights face away, or lie in the
//! receiver's tangent plane, gets a small floor, never zero, so the bounds need no exactness. The probability of the light
//! reached is the product of the choices; [`SpatialPicker::pmf`] retraces the same choices
//! along the light's path from the root, with the same arithmetic, so sampling and the MIS
//! weights of emitters hit by BSDF sampling agree exactly.
//!
//! A quarter of the choices are made by power alone ([`BY_POWER`], a defensive mixture; the
//! probability of a light is the mixture's). Lights at infinity (sun, environment) are not in
//! the tree: the tree as a whole is
//! chosen with the finite lights' share of the total power, the lights at infinity by
//! power among themselves. With a power-only choice a lamp in the next room takes as many
//! shadow rays as the one in this room; on `scenes/blender-interior.usda` (a bright panel
//! behind a doorway, a small reading lamp by the camera) the power choice gave the reading
//! lamp 5 % of the samples.

mod lanes;

use super::Light;
use crate::light_tree::{LightTree, TreeLight};
use crate::sampling::Distribution1D;
use glam::Vec3;

const NONE: u32 = u32::MAX;
/// The share of importance a node keeps when its lights face away from x.
const CONE_FLOOR: f32 = 1e-3;
/// The share of the finite lights' choices made by power alone (a defensive mixture, as in
/// Hesterberg's defensive importance sampling): where the tree's bounds mislead — inside a
/// closed uniformly emitting sphere every emitter's form factor is the same, the choice by
/// power is exact there and the tree's 1/d² is not — no light gets less than a quarter of
/// its share by power, so the variance is never more than 4× the power choice's.
const BY_POWER: f32 = 0.25;
/// Largest u below 1 in f32.
const ONE_MINUS_EPS: f32 = 1.0 - f32::EPSILON / 2.0;

pub struct SpatialPicker {
    tree: LightTree,
    /// Per node: bounding sphere centre and radius² of its lights (extents included).
    centre: Vec<Vec3>,
    radius2: Vec<f32>,
    /// Tree light k → light index, and back (NONE: not in the tree).
    finite: Vec<u32>,
    slot: Vec<u32>,
    /// Per tree light: its choices from the root (bit l: second child at level l), depth.
    path: Vec<(u64, u32)>,
    /// Probability of choosing the tree.
    p_tree: f32,
    /// The finite lights by power (tree light order): the defensive share [`BY_POWER`].
    by_power: Distribution1D,
    /// The other lights (at infinity), by power, and their light indices.
    rest: Distribution1D,
    rest_index: Vec<u32>,
    rest_slot: Vec<u32>,
    /// Per node: its four grandchildren's bounds as lanes (the first child's children in
    /// lanes 0 and 1, the second's in 2 and 3; a leaf child's lanes unused), and the root's
    /// children in lanes 0 and 1 ([`lanes::importance4`]).
    #[cfg(target_arch = "x86_64")]
    grand: Vec<lanes::Lanes>,
    /// Per node: some child of it is an inner node (it has grandchildren to evaluate).
    has_grand: Vec<bool>,
    #[cfg(target_arch = "x86_64")]
    root: lanes::Lanes,
}

/// Where a light is for the tree: centre, radius of its extent, the normal of the one side
/// it emits to (zero: every side).
fn place(light: &Light) -> Option<(Vec3, f32, Vec3)> {
    let side = |n: Vec3, two_sided: bool| if two_sided { Vec3::ZERO } else { n };
    Some(match light {
        Light::Point { pos, .. } | Light::Spot { pos, .. } => (*pos, 0.0, Vec3::ZERO),
        Light::Sphere { center, radius, .. } => (*center, *radius, Vec3::ZERO),
        Light::Rect {
            center,
            ex,
            ey,
            n,
            two_sided,
            ..
        } => (
            *center,
            (ex.length_squared() + ey.length_squared()).sqrt(),
            side(*n, *two_sided),
        ),
        Light::Disk {
            center,
            ex,
            ey,
            n,
            two_sided,
            ..
        } => (*center, ex.length().max(ey.length()), side(*n, *two_sided)),
        Light::Triangle {
            p, n, two_sided, ..
        } => {
            let c = (p[0] + p[1] + p[2]) / 3.0;
            let r = p.iter().map(|v| v.distance(c)).fold(0.0, f32::max);
            (c, r, side(*n, *two_sided))
        }
        Light::Distant { .. } | Light::Environment { .. } => return None,
    })
}

impl SpatialPicker {
    /// The picker over `lights` with scalar `powers`; None unless at least two finite lights
    /// have power (then the choice by power is already the spatial one).
    pub fn build(lights: &[Light], powers: &[f32]) -> Option<SpatialPicker> {
        let mut finite = Vec::new();
        let mut tree_lights = Vec::new();
        let mut radius = Vec::new();
        let mut slot = vec![NONE; lights.len()];
        let (mut rest_w, mut rest_index, mut rest_slot) =
            (Vec::new(), Vec::new(), vec![NONE; lights.len()]);
        let (mut p_fin, mut p_all) = (0.0f64, 0.0f64);
        for (i, l) in lights.iter().enumerate() {
            let w = powers[i].max(0.0);
            p_all += w as f64;
            match place(l) {
                Some((c, r, n)) if w > 0.0 && c.is_finite() && r.is_finite() => {
                    slot[i] = finite.len() as u32;
                    finite.push(i as u32);
                    tree_lights.push(TreeLight {
                        p: c,
                        intensity: w,
                        n,
                    });
                    radius.push(r);
                    p_fin += w as f64;
                }
                Some(_) => {}
                None => {
                    rest_slot[i] = rest_index.len() as u32;
                    rest_index.push(i as u32);
                    rest_w.push(w);
                }
            }
        }
        if finite.len() < 2 {
            return None;
        }
        let tree = LightTree::build(&tree_lights, 0);
        let n = tree.nodes.len();
        let (mut centre, mut radius2) = (vec![Vec3::ZERO; n], vec![0.0; n]);
        // children come after their parent: fill the largest light radius bottom-up
        let mut max_r = vec![0.0f32; n];
        for i in (0..n).rev() {
            let node = &tree.nodes[i];
            max_r[i] = match node.children {
                None => radius[node.rep as usize],
                Some([a, b]) => max_r[a as usize].max(max_r[b as usize]),
            };
            centre[i] = 0.5 * (node.lo + node.hi);
            let r = 0.5 * (node.hi - node.lo).length() + max_r[i];
            radius2[i] = r * r;
        }
        let mut path = vec![(0u64, 0u32); finite.len()];
        let mut stack = vec![(0u32, 0u64, 0u32)];
        while let Some((i, bits, depth)) = stack.pop() {
            match tree.nodes[i as usize].children {
                None => path[tree.nodes[i as usize].rep as usize] = (bits, depth),
                Some([a, b]) => {
                    if depth >= 63 {
                        return None; // deeper than a path's bits: keep the power choice
                    }
                    stack.push((a, bits, depth + 1));
                    stack.push((b, bits | (1 << depth), depth + 1));
                }
            }
        }
        #[cfg(target_arch = "x86_64")]
        let (grand, root) = {
            let unused = lanes::Child {
                centre: Vec3::ZERO,
                radius2: 0.0,
                axis: Vec3::ZERO,
                intensity: 0.0,
                cos_spread: -2.0,
            };
            let child = |i: u32| {
                let node = &tree.nodes[i as usize];
                lanes::Child {
                    centre: centre[i as usize],
                    radius2: radius2[i as usize],
                    axis: node.axis,
                    intensity: node.intensity,
                    cos_spread: node.cos_spread,
                }
            };
            // the two children of node i (unused lanes for a leaf)
            let kids = |i: u32| match tree.nodes[i as usize].children {
                Some([a, b]) => [child(a), child(b)],
                None => [unused; 2],
            };
            let grand = (0..n as u32)
                .map(|i| match tree.nodes[i as usize].children {
                    Some([a, b]) => {
                        let ([a0, a1], [b0, b1]) = (kids(a), kids(b));
                        lanes::Lanes::new([&a0, &a1, &b0, &b1])
                    }
                    None => lanes::Lanes::new([&unused, &unused, &unused, &unused]),
                })
                .collect();
            let [r0, r1] = kids(0);
            (grand, lanes::Lanes::new([&r0, &r1, &r0, &r1]))
        };
        let inner = |c: u32| tree.nodes[c as usize].children.is_some();
        let has_grand = (tree.nodes.iter())
            .map(|node| node.children.is_some_and(|[a, b]| inner(a) || inner(b)))
            .collect();
        Some(SpatialPicker {
            has_grand,
            #[cfg(target_arch = "x86_64")]
            grand,
            #[cfg(target_arch = "x86_64")]
            root,
            tree,
            centre,
            radius2,
            finite,
            slot,
            path,
            by_power: Distribution1D::new(
                &tree_lights.iter().map(|l| l.intensity).collect::<Vec<_>>(),
            ),
            p_tree: if p_all > 0.0 {
                (p_fin / p_all) as f32
            } else {
                1.0
            },
            rest: Distribution1D::new(&rest_w),
            rest_index,
            rest_slot,
        })
    }

    /// The importance of the root's two children at `x` (the root an inner node).
    #[inline]
    fn root_children(&self, x: Vec3, n: Vec3) -> [f32; 2] {
        #[cfg(target_arch = "x86_64")]
        {
            let [a, b, _, _] = lanes::importance4(&self.root, x, n);
            [a, b]
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            self.children_of(0, x, n)
        }
    }

    /// The importance of inner node `i`'s four grandchildren at `x`: its first child's two
    /// children, then its second's (unused values for a leaf child). One SSE evaluation
    /// where there is SSE ([`lanes`]: the same bits as [`Self::importance`]).
    #[inline]
    fn grandchildren(&self, i: usize, x: Vec3, n: Vec3) -> [f32; 4] {
        #[cfg(target_arch = "x86_64")]
        {
            lanes::importance4(&self.grand[i], x, n)
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let [a, b] = self.tree.nodes[i].children.unwrap_or([i as u32; 2]);
            let [a0, a1] = self.children_of(a as usize, x, n);
            let [b0, b1] = self.children_of(b as usize, x, n);
            [a0, a1, b0, b1]
        }
    }

    /// The importance of node `i`'s two children one after the other (zero for a leaf).
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    fn children_of(&self, i: usize, x: Vec3, n: Vec3) -> [f32; 2] {
        match self.tree.nodes[i].children {
            Some(ch) => ch.map(|c| self.importance(c as usize, x, n)),
            None => [0.0; 2],
        }
    }

    /// The importance of node `i` at `x` with normal `n` (no trigonometric calls: the angles
    /// are combined through their cosines and sines, as pbrt-v4's `LightBounds::Importance`).
    #[cfg_attr(target_arch = "x86_64", allow(dead_code))]
    #[inline]
    fn importance(&self, i: usize, x: Vec3, n: Vec3) -> f32 {
        let node = &self.tree.nodes[i];
        let v = x - self.centre[i];
        let d2 = v.length_squared();
        let r2 = self.radius2[i];
        if d2 <= r2 {
            return node.intensity / r2.max(1e-12);
        }
        let inv_d = d2.sqrt().recip();
        let sin_b = (r2 / d2).sqrt();
        let cos_b = (1.0 - sin_b * sin_b).max(0.0).sqrt();
        // the receiver: cos(max(0, θ_i − θ_b)), θ_i from |n · direction|
        let cos_i = (n.dot(v).abs() * inv_d).min(1.0);
        let recv = if cos_i >= cos_b {
            1.0
        } else {
            let sin_i = (1.0 - cos_i * cos_i).max(0.0).sqrt();
            (cos_i * cos_b + sin_i * sin_b).max(CONE_FLOOR)
        };
        let mut cone = 1.0;
        if node.cos_spread >= -1.0 {
            let cos_w = (v.dot(node.axis) * inv_d).clamp(-1.0, 1.0);
            let sin_w = (1.0 - cos_w * cos_w).max(0.0).sqrt();
            let cos_o = node.cos_spread.min(1.0);
            let sin_o = (1.0 - cos_o * cos_o).max(0.0).sqrt();
            // θ_o + θ_b: past π the cone reaches every direction
            let cos_ob = cos_o * cos_b - sin_o * sin_b;
            let sin_ob = sin_o * cos_b + cos_o * sin_b;
            cone = if sin_ob < 0.0 || cos_w >= cos_ob {
                1.0 // θ_o + θ_b ≥ π, or x inside the widened cone
            } else {
                // cos(θ_w − θ_ob)
                (cos_w * cos_ob + sin_w * sin_ob).max(CONE_FLOOR)
            };
        }
        node.intensity * cone * recv / d2.max(1e-12)
    }

    /// Probability of the first of two children with importance `ia`, `ib`.
    #[inline]
    fn first([ia, ib]: [f32; 2]) -> f32 {
        let s = ia + ib;
        if s > 0.0 && s.is_finite() {
            ia / s
        } else {
            0.5
        }
    }

    /// Importance of the children of the child `second` (0 or 1) of a node, from that
    /// node's grandchildren.
    #[inline]
    fn half(grand: [f32; 4], second: bool) -> [f32; 2] {
        if second {
            [grand[2], grand[3]]
        } else {
            [grand[0], grand[1]]
        }
    }

    /// A light for a shading point at `x` (geometric normal `n`) with `u`: (light index,
    /// probability).
    pub fn choose(&self, x: Vec3, n: Vec3, u: f32) -> Option<(u32, f32)> {
        if u < self.p_tree {
            let u = (u / self.p_tree).min(ONE_MINUS_EPS);
            let (k, p_tree) = if u < BY_POWER {
                let (k, _) = self.by_power.sample((u / BY_POWER).min(ONE_MINUS_EPS))?;
                (k, self.tree_pmf(x, n, k))
            } else {
                self.walk(x, n, ((u - BY_POWER) / (1.0 - BY_POWER)).min(ONE_MINUS_EPS))
            };
            let pmf = self.p_tree * self.mix(k, p_tree);
            (pmf > 0.0).then(|| (self.finite[k], pmf))
        } else {
            let u = ((u - self.p_tree) / (1.0 - self.p_tree)).min(ONE_MINUS_EPS);
            let (j, p) = self.rest.sample(u)?;
            Some((self.rest_index[j], (1.0 - self.p_tree) * p))
        }
    }

    /// The finite light's probability from its tree probability: the defensive mixture.
    #[inline]
    fn mix(&self, k: usize, p_tree: f32) -> f32 {
        BY_POWER * self.by_power.pmf(k) + (1.0 - BY_POWER) * p_tree
    }

    /// Down the tree with `u`: (tree light, its probability in the tree). At each inner node
    /// its children's importance is known (from the level above) and its grandchildren's is
    /// computed before the choice between the children, not after it.
    fn walk(&self, x: Vec3, n: Vec3, mut u: f32) -> (usize, f32) {
        let (mut i, mut pmf) = (0usize, 1.0f32);
        let Some(mut ch) = self.tree.nodes[0].children else {
            return (self.tree.nodes[0].rep as usize, pmf);
        };
        let mut imp = self.root_children(x, n);
        loop {
            // (not when both children are lights: nothing below them to choose)
            let grand = if self.has_grand[i] {
                self.grandchildren(i, x, n)
            } else {
                [0.0; 4]
            };
            let pa = Self::first(imp);
            let second = !(u < pa);
            if second {
                u = ((u - pa) / (1.0 - pa)).min(ONE_MINUS_EPS);
                pmf *= 1.0 - pa;
            } else {
                u = (u / pa).min(ONE_MINUS_EPS);
                pmf *= pa;
            }
            i = ch[second as usize] as usize;
            imp = Self::half(grand, second);
            match self.tree.nodes[i].children {
                Some(c) => ch = c,
                None => break,
            }
        }
        (self.tree.nodes[i].rep as usize, pmf)
    }

    /// The probability that [`SpatialPicker::walk`] reaches tree light `k` (the same choices
    /// along its path, the same arithmetic).
    fn tree_pmf(&self, x: Vec3, n: Vec3, k: usize) -> f32 {
        let (bits, depth) = self.path[k];
        let (mut i, mut pmf) = (0usize, 1.0f32);
        if depth == 0 || self.tree.nodes[0].children.is_none() {
            return pmf;
        }
        let mut imp = self.root_children(x, n);
        for level in 0..depth {
            let Some(ch) = self.tree.nodes[i].children else {
                break;
            };
            let second = bits >> level & 1 == 1;
            let pa = Self::first(imp);
            pmf *= if second { 1.0 - pa } else { pa };
            if level + 1 < depth {
                imp = Self::half(self.grandchildren(i, x, n), second);
            }
            i = ch[second as usize] as usize;
        }
        pmf
    }

    /// The probability that [`SpatialPicker::choose`] at (`x`, `n`) gives light `li`.
    pub fn pmf(&self, x: Vec3, n: Vec3, li: u32) -> f32 {
        let k = self.slot[li as usize];
        if k == NONE {
            let j = self.rest_slot[li as usize];
            return if j == NONE {
                0.0
            } else {
                (1.0 - self.p_tree) * self.rest.pmf(j as usize)
            };
        }
        self.p_tree * self.mix(k as usize, self.tree_pmf(x, n, k as usize))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rgb;

    fn lights() -> Vec<Light> {
        let mut v = Vec::new();
        for i in 0..23 {
            let c = Vec3::new((i % 5) as f32, (i / 5) as f32 * 0.7, (i % 3) as f32 * 0.4);
            let n = [Vec3::Z, -Vec3::Z, Vec3::X][i % 3];
            let (t1, t2) = if n.x != 0.0 {
                (Vec3::Y, Vec3::Z)
            } else {
                (Vec3::X, Vec3::Y)
            };
            v.push(Light::Triangle {
                p: [c, c + 0.3 * t1, c + 0.2 * t2],
                n,
                area: 0.03,
                radiance: Rgb::splat(1.0 + i as f32),
                two_sided: i % 4 == 0,
                shaded: None,
            });
        }
        v.push(Light::Point {
            pos: Vec3::new(2.0, 1.0, 3.0),
            intensity: Rgb::splat(5.0),
        });
        v.push(Light::Environment {
            radiance: Rgb::splat(0.2),
            radius: 10.0,
            map: None,
        });
        v
    }

    #[test]
    fn pmf_sums_to_one_and_matches_sampling() {
        let ls = lights();
        let powers: Vec<f32> = ls.iter().map(|l| l.power()).collect();
        let s = SpatialPicker::build(&ls, &powers).expect("a tree");
        for x in [
            Vec3::new(0.5, 0.5, 0.5),
            Vec3::new(-3.0, 2.0, 1.0),
            Vec3::new(2.0, 1.0, 2.9),
        ] {
            let nrm = Vec3::new(0.3, -0.2, 0.9).normalize();
            let total: f32 = (0..ls.len() as u32).map(|i| s.pmf(x, nrm, i)).sum();
            assert!((total - 1.0).abs() < 1e-4, "sum {total}");
            // every sample's probability is pmf(x, light); frequencies follow it (chi-square)
            let n = 200_000;
            let mut count = vec![0u32; ls.len()];
            for j in 0..n {
                let u = (j as f32 + 0.5) / n as f32;
                let (li, p) = s.choose(x, nrm, u).unwrap();
                let q = s.pmf(x, nrm, li);
                assert!((p - q).abs() <= 1e-6 * p.max(1e-6), "pmf {p} vs {q}");
                count[li as usize] += 1;
            }
            let mut chi2 = 0.0;
            for (i, &c) in count.iter().enumerate() {
                let e = s.pmf(x, nrm, i as u32) as f64 * n as f64;
                if e > 5.0 {
                    chi2 += (c as f64 - e).powi(2) / e;
                } else {
                    assert!(c as f64 <= e + 10.0);
                }
            }
            // stratified u: far below the chi-square bound of 24 dof (p = 1e-3: 51)
            assert!(chi2 < 51.0, "chi2 {chi2}");
        }
    }

    /// Four nodes' importance in one evaluation is the scalar bound's, bit for bit, at
    /// points near, inside and far from the nodes, for receiver normals of every side.
    #[test]
    fn importance_by_lanes_is_the_scalar_one() {
        let ls = lights();
        let powers: Vec<f32> = ls.iter().map(|l| l.power()).collect();
        let s = SpatialPicker::build(&ls, &powers).expect("a tree");
        let mut rng = crate::sampling::hash::Pcg32::new(7, 1);
        let mut checked = 0;
        let bits = |v: &[f32]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        for k in 0..4000 {
            let scale = [0.05, 1.0, 4.0, 100.0][k % 4];
            let r = |rng: &mut crate::sampling::hash::Pcg32| (rng.next_f32() - 0.3) * scale;
            let x = Vec3::new(2.0, 1.4, 0.4) + Vec3::new(r(&mut rng), r(&mut rng), r(&mut rng));
            let n = Vec3::new(r(&mut rng), r(&mut rng), r(&mut rng)).normalize_or_zero();
            assert_eq!(bits(&s.root_children(x, n)), bits(&s.children_of(0, x, n)));
            for (i, node) in s.tree.nodes.iter().enumerate() {
                let Some([a, b]) = node.children else {
                    continue;
                };
                let g = s.grandchildren(i, x, n);
                for (c, lanes) in [(a, &g[..2]), (b, &g[2..])] {
                    if s.tree.nodes[c as usize].children.is_some() {
                        assert_eq!(
                            bits(lanes),
                            bits(&s.children_of(c as usize, x, n)),
                            "{x} {n} node {c}"
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 40_000, "{checked}");
    }

    /// The probability `choose` returns with its light is `pmf` of that light, bit for bit
    /// (bdpt's s = 1 weight reads the one instead of computing the other).
    #[test]
    fn chosen_probability_is_the_pmf_bit_for_bit() {
        let ls = lights();
        let powers: Vec<f32> = ls.iter().map(|l| l.power()).collect();
        let s = SpatialPicker::build(&ls, &powers).expect("a tree");
        let mut rng = crate::sampling::hash::Pcg32::new(9, 2);
        let mut checked = 0;
        for k in 0..20_000 {
            let scale = [0.05, 1.0, 4.0, 100.0][k % 4];
            let r = |rng: &mut crate::sampling::hash::Pcg32| (rng.next_f32() - 0.3) * scale;
            let x = Vec3::new(2.0, 1.4, 0.4) + Vec3::new(r(&mut rng), r(&mut rng), r(&mut rng));
            let n = Vec3::new(r(&mut rng), r(&mut rng), r(&mut rng)).normalize_or_zero();
            let u = rng.next_f32();
            if let Some((li, pmf)) = s.choose(x, n, u) {
                assert_eq!(pmf.to_bits(), s.pmf(x, n, li).to_bits(), "{x} {n} u {u}");
                checked += 1;
            }
        }
        assert!(checked > 15_000, "{checked}");
    }

    #[test]
    fn nearer_lights_are_chosen_more_often() {
        let a = Light::Sphere {
            center: Vec3::ZERO,
            radius: 0.05,
            radiance: Rgb::ONE,
        };
        let mut b = a.clone();
        if let Light::Sphere { center, .. } = &mut b {
            *center = Vec3::new(10.0, 0.0, 0.0);
        }
        let ls = vec![a, b];
        let s = SpatialPicker::build(&ls, &[1.0, 1.0]).unwrap();
        let near_a = s.pmf(Vec3::new(1.0, 0.0, 0.0), Vec3::X, 0);
        // the tree gives the near light > 95 %; a quarter of the choices are by power (1/2)
        assert!(
            near_a > BY_POWER * 0.5 + (1.0 - BY_POWER) * 0.95,
            "{near_a}"
        );
        assert!((s.pmf(Vec3::new(5.0, 0.0, 0.0), Vec3::Y, 0) - 0.5).abs() < 1e-6);
    }
}
