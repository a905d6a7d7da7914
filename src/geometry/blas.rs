//! One BVH per mesh, in the mesh's local space (shared by all its instances).

use super::hybrid_nodes::HybridNodes;
use super::leaf_layout::pack_leaves;
use super::node_test::NodeRay;
use super::packet::{PacketHits, PacketRay, TriPacket, intersect4};
use super::simd4::prefetch_lines;
use super::traverse::{Leaves, traverse};
use super::triangle::TriHit;
use super::wide_build;
use super::wide_node::WideNode;
use crate::scene::Mesh;
use glam::Vec3A;
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

/// Above this many bytes of float nodes a BLAS keeps only its top nodes float
/// and quantises the rest (`HybridNodes`). Float boxes cost fewer
/// operations per node and are tighter, so a BVH whose nodes stay in cache is
/// faster with them (measured −15…−20 % CPU on 100k triangles); at 1M
/// triangles (27 MB of float nodes against this machine's 16 MB L3)
/// incoherent rays were 15–35 % slower with them than with quantised nodes (8.5 MB).
const FLOAT_NODES_MAX_BYTES: usize = 8 << 20;

/// Float nodes kept at the top of a larger BVH (breadth first): at 1M
/// triangles ≤ 4096 of ≈ 105 000 nodes. Against the quantised-only layout,
/// 1 MiB measured coherent 1M rows −10 % CPU and incoherent ones within
/// noise (±4 %); 4 MiB won more on coherent rays but lost 7–11 % on incoherent
/// ones (its 4-line nodes leave the L2).
const FLOAT_TOP_BYTES: usize = 1 << 20;

/// A BLAS's nodes (same tree either way, see `wide_node`).
#[derive(PartialEq)]
enum Nodes {
    Float(Vec<WideNode>),
    Hybrid(HybridNodes),
}

pub struct Blas {
    /// 8-wide nodes whose leaf bases index `packets` slots (see `leaf_layout`).
    nodes: Nodes,
    /// Triangle vertices in leaf order, four per packet.
    packets: Vec<TriPacket>,
    /// Original triangle index per slot.
    prim: Vec<u32>,
    /// Triangles in the BVH.
    count: usize,
    pub bounds: Aabb,
    /// Zero-area or non-finite triangles left out of the BVH.
    pub degenerate: usize,
    /// Power of two the BVH space is scaled by (see [`traversal_scale`]).
    scale: f32,
}

/// obvhs culls BVH nodes closer than a fixed t = 1e-4 along the ray (its
/// `EPSILON`): an absolute length, wrong for small scenes. BVHs are therefore
/// built in a space scaled by a power of two (exact in floating point) that
/// makes their extent at least 1024, so the cut-off is ≤ 1e-7 of the extent.
pub fn traversal_scale(b: &Aabb) -> f32 {
    let extent = (b.max - b.min).max_element();
    let mut s = 1.0f32;
    if extent.is_finite() && extent > 0.0 {
        while extent * s < 1024.0 && s < 1e30 {
            s *= 2.0;
        }
    }
    s
}

/// Closest hit inside one BLAS.
#[derive(Clone, Copy, Debug)]
pub struct BlasHit {
    pub prim: u32,
    pub hit: TriHit,
}

/// The triangle of corners `v`, unless its area is zero or not finite (such
/// triangles are left out of the BVH and counted as degenerate).
pub fn non_degenerate(v: [Vec3A; 3]) -> Option<Triangle> {
    let area2 = (v[1] - v[0]).cross(v[2] - v[0]).length_squared();
    (area2 > 0.0 && area2.is_finite()).then_some(Triangle {
        v0: v[0],
        v1: v[1],
        v2: v[2],
    })
}

impl Blas {
    pub fn build(mesh: &Mesh) -> Blas {
        let (tris, ids): (Vec<Triangle>, Vec<u32>) = (mesh.indices.par_iter().enumerate())
            .filter_map(|(t, idx)| {
                let v = idx.map(|i| Vec3A::from(mesh.positions[i as usize]));
                non_degenerate(v).map(|tri| (tri, t as u32))
            })
            .unzip();
        let degenerate = mesh.indices.len() - tris.len();
        Self::from_triangles(tris, ids, degenerate)
    }

    /// Build from world triangles directly (benchmarks, tests).
    pub fn from_triangles(tris: Vec<Triangle>, ids: Vec<u32>, degenerate: usize) -> Blas {
        Self::from_triangles_in(
            tris,
            ids,
            degenerate,
            FLOAT_NODES_MAX_BYTES,
            FLOAT_TOP_BYTES,
        )
    }

    /// [`Blas::from_triangles`] with float nodes up to `float_max` bytes of
    /// them, else float nodes for the top `float_top` bytes and quantised below.
    fn from_triangles_in(
        tris: Vec<Triangle>,
        ids: Vec<u32>,
        degenerate: usize,
        float_max: usize,
        float_top: usize,
    ) -> Blas {
        let mut bounds = Aabb::empty();
        for t in &tris {
            bounds.extend(t.v0).extend(t.v1).extend(t.v2);
        }
        if tris.is_empty() {
            return Blas {
                degenerate,
                bounds,
                ..Blas::empty()
            };
        }
        let scale = traversal_scale(&bounds);
        let tris: Vec<Triangle> = tris
            .par_iter()
            .map(|t| Triangle {
                v0: t.v0 * scale,
                v1: t.v1 * scale,
                v2: t.v2 * scale,
            })
            .collect();
        // Boxes padded by a few ULPs of their coordinates: obvhs's slab test is
        // not conservative, and a ray through a shared vertex or edge that lies
        // exactly on a box face could otherwise skip the node.
        let boxes: Vec<Aabb> = tris
            .par_iter()
            .map(|t| {
                let b = t.aabb();
                let pad = b.min.abs().max(b.max.abs()).max_element() * 4.0e-7 + 1e-30;
                Aabb::new(b.min - Vec3A::splat(pad), b.max + Vec3A::splat(pad))
            })
            .collect();
        let (mut nodes, prim_indices) = wide_build::build(&boxes, BvhBuildParams::medium_build());
        drop(boxes);
        let layout = pack_leaves(&mut nodes, &prim_indices, &tris, &ids);
        let nodes = if nodes.len() * std::mem::size_of::<WideNode>() <= float_max {
            Nodes::Float(nodes)
        } else {
            Nodes::Hybrid(HybridNodes::new(&nodes, float_top))
        };
        Blas {
            nodes,
            packets: layout.packets,
            prim: layout.ids,
            count: tris.len(),
            bounds,
            degenerate,
            scale,
        }
    }

    pub fn empty() -> Blas {
        Blas {
            nodes: Nodes::Float(vec![]),
            packets: vec![],
            prim: vec![],
            count: 0,
            bounds: Aabb::empty(),
            degenerate: 0,
            scale: 1.0,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The boxes of the root's children, in the mesh's space (their union
    /// holds every triangle; for tight instance boxes in the TLAS).
    pub fn top_boxes(&self) -> Vec<Aabb> {
        let inv = 1.0 / self.scale; // exact: a power of two
        let scaled = |b: Aabb| Aabb::new(b.min * inv, b.max * inv);
        let float = |n: &WideNode| -> Vec<Aabb> {
            (0..8)
                .filter(|&c| n.meta[c] != 0)
                .map(|c| {
                    let corner = |s: usize| Vec3A::new(n.b[s][0][c], n.b[s][1][c], n.b[s][2][c]);
                    scaled(Aabb::new(corner(0), corner(1)))
                })
                .collect()
        };
        match &self.nodes {
            Nodes::Float(n) if !n.is_empty() => float(&n[0]),
            Nodes::Hybrid(h) => match h.root() {
                Some(Ok(n)) => float(n),
                Some(Err(q)) => (0..8)
                    .filter(|&c| q.child_meta[c] != 0)
                    .map(|c| scaled(q.child_aabb(c)))
                    .collect(),
                None => vec![self.bounds],
            },
            _ => vec![self.bounds],
        }
    }

    #[inline(always)]
    fn traverse<L: Leaves>(&self, r: &NodeRay, tmax: f32, leaves: &mut L) -> bool {
        match &self.nodes {
            Nodes::Float(n) => traverse(&n[..], r, tmax, leaves),
            Nodes::Hybrid(n) => traverse(n, r, tmax, leaves),
        }
    }

    /// Fetch the packets a leaf visit will test.
    #[inline(always)]
    fn prefetch(&self, base: u32, mut bits: u32) {
        while bits != 0 {
            let j = bits.trailing_zeros() / 4;
            bits &= !(0xf << (4 * j));
            prefetch_lines(self.packets.as_ptr().wrapping_add((base / 4 + j) as usize));
        }
    }

    /// Same nodes and the same slot order (for determinism tests: the build must not
    /// depend on the thread count).
    pub fn same_layout(&self, other: &Blas) -> bool {
        self.nodes == other.nodes && self.prim == other.prim
    }

    /// Bytes held by the BVH nodes and the leaf packets.
    pub fn bytes(&self) -> usize {
        let nodes = match &self.nodes {
            Nodes::Float(n) => std::mem::size_of_val(&n[..]),
            Nodes::Hybrid(n) => n.bytes(),
        };
        nodes + self.packets.len() * std::mem::size_of::<TriPacket>() + self.prim.len() * 4
    }

    /// Closest hit with t in (tmin, tmax).
    #[inline]
    pub fn closest(&self, org: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> Option<BlasHit> {
        self.closest_filtered(org, dir, tmin, tmax, |_, _, _| true)
    }

    /// Closest hit with t in (tmin, tmax) among those `keep(prim, b1, b2)` accepts
    /// (alpha cut-outs: a rejected hit is passed through).
    #[inline]
    pub fn closest_filtered(
        &self,
        org: Vec3A,
        dir: Vec3A,
        tmin: f32,
        tmax: f32,
        keep: impl Fn(u32, f32, f32) -> bool,
    ) -> Option<BlasHit> {
        if self.count == 0 {
            return None;
        }
        let dir = positive_zeros(dir);
        let (org, k) = (org * self.scale, self.scale);
        let mut c = Closest {
            blas: self,
            ray: LazyRay::new(org, dir),
            hits: PacketHits::default(),
            tmin: tmin * k,
            keep,
            best: None,
        };
        self.traverse(&NodeRay::new(org, dir, tmin * k), tmax * k, &mut c);
        c.best.map(|mut b| {
            b.hit.t /= k;
            b
        })
    }

    /// Whether anything is hit with t in (tmin, tmax).
    #[inline]
    pub fn any(&self, org: Vec3A, dir: Vec3A, tmin: f32, tmax: f32) -> bool {
        self.any_filtered(org, dir, tmin, tmax, |_, _, _| true)
    }

    /// Whether anything `keep(prim, b1, b2)` accepts is hit with t in (tmin, tmax).
    #[inline]
    pub fn any_filtered(
        &self,
        org: Vec3A,
        dir: Vec3A,
        tmin: f32,
        tmax: f32,
        keep: impl Fn(u32, f32, f32) -> bool,
    ) -> bool {
        if self.count == 0 {
            return false;
        }
        let dir = positive_zeros(dir);
        let (org, k) = (org * self.scale, self.scale);
        let mut a = Any {
            blas: self,
            ray: LazyRay::new(org, dir),
            hits: PacketHits::default(),
            tmin: tmin * k,
            keep,
        };
        self.traverse(&NodeRay::new(org, dir, tmin * k), tmax * k, &mut a)
    }
}

/// The sheared ray of the triangle test, made at the first leaf visit: a ray
/// that enters an instance's box but reaches no leaf of its BLAS (loose boxes
/// of rotated instances) does not pay for it.
struct LazyRay {
    org: Vec3A,
    dir: Vec3A,
    ray: Option<PacketRay>,
}

impl LazyRay {
    #[inline(always)]
    fn new(org: Vec3A, dir: Vec3A) -> LazyRay {
        LazyRay {
            org,
            dir,
            ray: None,
        }
    }

    #[inline(always)]
    fn get(&mut self) -> &PacketRay {
        let (org, dir) = (self.org, self.dir);
        self.ray.get_or_insert_with(|| PacketRay::new(org, dir))
    }
}

/// Closest-hit leaves: every packet of the node's hit leaves, the nearest
/// accepted lane lowering tmax.
struct Closest<'a, K> {
    blas: &'a Blas,
    ray: LazyRay,
    hits: PacketHits,
    tmin: f32,
    keep: K,
    best: Option<BlasHit>,
}

impl<K: Fn(u32, f32, f32) -> bool> Leaves for Closest<'_, K> {
    #[inline(always)]
    fn visit(&mut self, base: u32, mut bits: u32, tmax: &mut f32) -> bool {
        self.blas.prefetch(base, bits);
        let ray = self.ray.get();
        while bits != 0 {
            let (pi, lanes) = take_packet(base, &mut bits);
            let h = &mut self.hits;
            intersect4(ray, &self.blas.packets[pi], lanes, self.tmin, *tmax, h);
            let mut m = h.mask;
            while m != 0 {
                let i = m.trailing_zeros() as usize & 3;
                m &= m - 1;
                let prim = self.blas.prim[pi * 4 + i];
                if h.t[i] < *tmax && (self.keep)(prim, h.b1[i], h.b2[i]) {
                    *tmax = h.t[i];
                    self.best = Some(BlasHit {
                        prim,
                        hit: h.lane(i),
                    });
                }
            }
        }
        false
    }
}

/// The next packet of a leaf's lane mask (four bits per packet): its index and its lanes,
/// cleared from `bits`.
#[inline(always)]
fn take_packet(base: u32, bits: &mut u32) -> (usize, u32) {
    let j = bits.trailing_zeros() / 4;
    let lanes = (*bits >> (4 * j)) & 0xf;
    *bits &= !(0xf << (4 * j));
    ((base / 4 + j) as usize, lanes)
}

/// Any-hit leaves: stop at the first accepted lane.
struct Any<'a, K> {
    blas: &'a Blas,
    ray: LazyRay,
    hits: PacketHits,
    tmin: f32,
    keep: K,
}

impl<K: Fn(u32, f32, f32) -> bool> Leaves for Any<'_, K> {
    #[inline(always)]
    fn visit(&mut self, base: u32, mut bits: u32, tmax: &mut f32) -> bool {
        self.blas.prefetch(base, bits);
        let ray = self.ray.get();
        while bits != 0 {
            let (pi, lanes) = take_packet(base, &mut bits);
            let h = &mut self.hits;
            intersect4(ray, &self.blas.packets[pi], lanes, self.tmin, *tmax, h);
            let mut m = h.mask;
            while m != 0 {
                let i = m.trailing_zeros() as usize & 3;
                m &= m - 1;
                if (self.keep)(self.blas.prim[pi * 4 + i], h.b1[i], h.b2[i]) {
                    return true;
                }
            }
        }
        false
    }
}

/// Turn −0.0 components into +0.0: obvhs picks the near slab by `d < 0`
/// but inverts −0.0 to −∞, so a −0.0 component would skip every box.
#[inline]
pub fn positive_zeros(d: Vec3A) -> Vec3A {
    d + Vec3A::ZERO
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every layout finds the same closest hit (triangle and bit-identical t)
    /// and the same occlusion: float nodes, quantised nodes (no float top),
    /// and float top nodes over quantised ones.
    #[test]
    fn float_quantised_and_hybrid_nodes_give_the_same_hits() {
        let mut seed = 7u64;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 40) as f32 / (1u64 << 24) as f32
        };
        let mut tris = Vec::new();
        for _ in 0..4000 {
            let c = Vec3A::new(rnd(), rnd(), rnd()) * 10.0;
            let v = |r: &mut dyn FnMut() -> f32| c + Vec3A::new(r(), r(), r()) * 0.4;
            tris.push(Triangle {
                v0: v(&mut rnd),
                v1: v(&mut rnd),
                v2: v(&mut rnd),
            });
        }
        let ids: Vec<u32> = (0..tris.len() as u32).collect();
        let float = Blas::from_triangles_in(tris.clone(), ids.clone(), 0, usize::MAX, 0);
        let quant = Blas::from_triangles_in(tris.clone(), ids.clone(), 0, 0, 0);
        // at most 20 float nodes: the root, its children, and whole blocks below
        let hybrid = Blas::from_triangles_in(tris, ids, 0, 0, 20 * 256);
        assert!(matches!(float.nodes, Nodes::Float(_)));
        assert!(matches!(&hybrid.nodes, Nodes::Hybrid(h) if (9..=20).contains(&h.float_nodes())));
        assert!(matches!(&quant.nodes, Nodes::Hybrid(h) if h.float_nodes() == 0));
        let mut hits = 0;
        for _ in 0..3000 {
            let o = Vec3A::new(rnd(), rnd(), rnd()) * 12.0 - 1.0;
            let d = Vec3A::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
            let want = float.closest(o, d, 0.0, f32::INFINITY);
            let want_any = float.any(o, d, 0.0, 3.0);
            hits += want.is_some() as usize;
            for b in [&quant, &hybrid] {
                let got = b.closest(o, d, 0.0, f32::INFINITY);
                assert_eq!(
                    got.map(|h| (h.prim, h.hit.t.to_bits())),
                    want.map(|h| (h.prim, h.hit.t.to_bits()))
                );
                assert_eq!(b.any(o, d, 0.0, 3.0), want_any);
            }
        }
        assert!(hits > 300, "{hits} hits: the test should hit often");
        // the TLAS's instance boxes: every layout's root children hold every triangle
        for b in [&float, &quant, &hybrid] {
            let boxes = b.top_boxes();
            assert!(
                (2..=8).contains(&boxes.len()),
                "{} root children",
                boxes.len()
            );
            let mut all = Aabb::empty();
            for x in &boxes {
                all = all.union(x);
            }
            let (lo, hi) = (all.min.cmple(b.bounds.min), all.max.cmpge(b.bounds.max));
            assert!(lo.all() && hi.all(), "{all:?} vs the mesh's {:?}", b.bounds);
        }
    }
}
