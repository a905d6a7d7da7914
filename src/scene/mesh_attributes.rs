//! Attributes Cycles derives from a mesh's connectivity, for the Geometry node: Random Per
//! Island (one random value per connected component) and Pointiness (a per-vertex curvature
//! measure). Both follow Blender's own definitions (intern/cycles/blender/mesh.cpp, Blender
//! 5.0): islands are joined over the mesh's edges in edge order by a union-by-rank disjoint
//! set and each triangle hashes the root of its first vertex; Pointiness welds coincident
//! vertices, averages each vertex's normalised edge vectors, takes acos(n · mean) / π and
//! blurs once over the edges. The code is ours.
//!
//! Blender's edges (and its vertex normals) reach the mesh through
//! [`Scene::set_mesh_edges`]; without them the edges are the triangles' own (in order of
//! first use, so a quad's diagonal counts as an edge for Pointiness) and the vertex normals
//! the corner-angle-weighted triangle normals. Computed once, at the first hit that reads
//! them.

use super::{Mesh, Scene};
use crate::shader::nodes::hash::hash_uint;
use crate::{Result, invalid};
use glam::Vec3;
use std::collections::HashSet;

/// The derived attributes of a mesh.
#[derive(Clone, Debug, Default)]
pub struct Derived {
    /// Per triangle: Random Per Island.
    pub island_random: Vec<f32>,
    /// Per vertex: Pointiness.
    pub pointiness: Vec<f32>,
}

/// Cycles' DisjointSet: union by rank, path compression in `find`.
struct DisjointSet {
    parent: Vec<u32>,
    rank: Vec<u32>,
}

impl DisjointSet {
    fn new(n: usize) -> Self {
        DisjointSet {
            parent: (0..n as u32).collect(),
            rank: vec![0; n],
        }
    }
    fn find(&mut self, mut x: u32) -> u32 {
        let mut root = x;
        while self.parent[root as usize] != root {
            root = self.parent[root as usize];
        }
        while self.parent[x as usize] != root {
            let p = self.parent[x as usize];
            self.parent[x as usize] = root;
            x = p;
        }
        root
    }
    fn join(&mut self, x: u32, y: u32) {
        let (mut a, mut b) = (self.find(x), self.find(y));
        if a == b {
            return;
        }
        if self.rank[a as usize] < self.rank[b as usize] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b as usize] = a;
        if self.rank[a as usize] == self.rank[b as usize] {
            self.rank[a as usize] += 1;
        }
    }
}

/// Cycles' `hash_uint_to_float`.
fn hash_to_float(k: u32) -> f32 {
    hash_uint(k) as f32 * (1.0 / u32::MAX as f32)
}

impl Mesh {
    /// The edges: Blender's when given, else each triangle's three in order of first use.
    fn edge_list(&self) -> Vec<[u32; 2]> {
        if !self.edges.is_empty() {
            return self.edges.clone();
        }
        let mut seen = HashSet::new();
        let mut out = Vec::new();
        for t in &self.indices {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                if seen.insert((a.min(b), a.max(b))) {
                    out.push([a, b]);
                }
            }
        }
        out
    }

    /// Vertex normals: Blender's when given, else Σ corner angle × triangle normal.
    fn vertex_normal_list(&self) -> Vec<Vec3> {
        if self.vertex_normals.len() == self.positions.len() {
            return self.vertex_normals.clone();
        }
        let mut n = vec![Vec3::ZERO; self.positions.len()];
        for t in &self.indices {
            let p = t.map(|i| self.positions[i as usize]);
            let fnrm = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            for k in 0..3 {
                let e1 = (p[(k + 1) % 3] - p[k]).normalize_or_zero();
                let e2 = (p[(k + 2) % 3] - p[k]).normalize_or_zero();
                n[t[k] as usize] += fnrm * e1.dot(e2).clamp(-1.0, 1.0).acos();
            }
        }
        n.iter().map(|v| v.normalize_or_zero()).collect()
    }

    /// Random Per Island and Pointiness (computed at the first call).
    pub fn derived(&self) -> &Derived {
        self.derived.get_or_init(|| {
            let edges = self.edge_list();
            Derived {
                island_random: self.islands(&edges),
                pointiness: self.pointiness(&edges),
            }
        })
    }

    fn islands(&self, edges: &[[u32; 2]]) -> Vec<f32> {
        let mut set = DisjointSet::new(self.positions.len());
        for e in edges {
            set.join(e[0], e[1]);
        }
        self.indices
            .iter()
            .map(|t| hash_to_float(set.find(t[0])))
            .collect()
    }

    /// Each vertex's first coincident vertex (within √FLT_EPSILON, as Cycles welds): vertices
    /// sorted by x + y + z, each pointing to the next one within reach, chains followed.
    fn welded(&self) -> Vec<u32> {
        let p = &self.positions;
        let n = p.len();
        let sum = |i: u32| p[i as usize].element_sum();
        let mut order: Vec<u32> = (0..n as u32).collect();
        order.sort_by(|&a, &b| sum(a).total_cmp(&sum(b)).then(a.cmp(&b)));
        let mut orig: Vec<u32> = (0..n as u32).collect();
        for (k, &v) in order.iter().enumerate() {
            for &w in &order[k + 1..] {
                if sum(w) - sum(v) > 3.0 * f32::EPSILON {
                    break;
                }
                if (p[w as usize] - p[v as usize]).length_squared() < f32::EPSILON {
                    orig[v as usize] = w;
                    break;
                }
            }
        }
        for v in 0..n {
            let mut o = orig[v];
            while orig[o as usize] != o {
                o = orig[o as usize];
            }
            orig[v] = o;
        }
        orig
    }

    fn pointiness(&self, edges: &[[u32; 2]]) -> Vec<f32> {
        let n = self.positions.len();
        let orig = self.welded();
        let given = self.vertex_normal_list();
        let mut normal = vec![Vec3::ZERO; n];
        for v in 0..n {
            normal[orig[v] as usize] += given[v];
        }
        // the welded edges, each once
        let mut seen = HashSet::new();
        let welded: Vec<(usize, usize)> = edges
            .iter()
            .map(|e| (orig[e[0] as usize] as usize, orig[e[1] as usize] as usize))
            .filter(|&(a, b)| seen.insert((a.min(b), a.max(b))))
            .collect();
        let mut count = vec![0u32; n];
        let mut accum = vec![Vec3::ZERO; n];
        for &(a, b) in &welded {
            let e = (self.positions[b] - self.positions[a]).normalize_or_zero();
            accum[a] += e;
            accum[b] -= e;
            count[a] += 1;
            count[b] += 1;
        }
        let mut raw = vec![0.0f32; n];
        for v in 0..n {
            if orig[v] as usize == v && count[v] > 0 {
                let d = normal[v]
                    .normalize_or_zero()
                    .dot(accum[v] / count[v] as f32);
                raw[v] = d.clamp(-1.0, 1.0).acos() * std::f32::consts::FRAC_1_PI;
            }
        }
        let mut data = raw.clone();
        count.iter_mut().for_each(|c| *c = 0);
        for &(a, b) in &welded {
            data[a] += raw[b];
            data[b] += raw[a];
            count[a] += 1;
            count[b] += 1;
        }
        for v in 0..n {
            data[v] /= (count[v] + 1) as f32;
        }
        (0..n).map(|v| data[orig[v] as usize]).collect()
    }
}

impl Scene {
    /// Give mesh `id` its source's edges ([E, 2] vertex pairs, in the source's order) and
    /// optionally its vertex normals ([V, 3]): what Random Per Island and Pointiness are
    /// computed from, as Cycles computes them from Blender's mesh.
    pub fn set_mesh_edges(
        &mut self,
        id: usize,
        edges: &[u32],
        vertex_normals: Option<&[f32]>,
    ) -> Result<()> {
        let n = self.meshes.len();
        let mesh = self
            .meshes
            .get_mut(id)
            .ok_or_else(|| invalid!("mesh id {id} does not exist ({n} meshes)"))?;
        let what = format!("mesh \"{}\"", mesh.name);
        let nv = mesh.positions.len();
        if edges.len() % 2 != 0 {
            return Err(invalid!("{what}: edges must have shape [E, 2]"));
        }
        if let Some(i) = edges.iter().position(|&i| i as usize >= nv) {
            return Err(invalid!(
                "{what}: vertex {} of edge {} is out of range (mesh has {nv} vertices)",
                edges[i],
                i / 2
            ));
        }
        let normals = match vertex_normals {
            None => Vec::new(),
            Some(v) if v.len() == nv * 3 && v.iter().all(|x| x.is_finite()) => v
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2]))
                .collect(),
            Some(v) => {
                return Err(invalid!(
                    "{what}: vertex_normals must be [V, 3] = [{nv}, 3] finite values, got {} values",
                    v.len()
                ));
            }
        };
        mesh.edges = edges.chunks_exact(2).map(|e| [e[0], e[1]]).collect();
        mesh.vertex_normals = normals;
        mesh.derived = Default::default();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quads(offsets: &[f32]) -> Mesh {
        let mut p = Vec::new();
        let mut idx = Vec::new();
        for (k, &x) in offsets.iter().enumerate() {
            let b = (k * 4) as u32;
            p.extend([
                x,
                0.0,
                0.0,
                x + 1.0,
                0.0,
                0.0,
                x + 1.0,
                1.0,
                0.0,
                x,
                1.0,
                0.0,
            ]);
            idx.extend([b, b + 1, b + 2, b, b + 2, b + 3]);
        }
        Mesh::new("q", &p, &idx, None, None, None).unwrap()
    }

    #[test]
    fn islands_are_per_component() {
        let m = quads(&[0.0, 3.0]);
        let r = &m.derived().island_random;
        assert_eq!(r[0], r[1]);
        assert_eq!(r[2], r[3]);
        assert_ne!(r[0], r[2]);
        // the root of each island is its union-by-rank root: vertex 0 and vertex 4
        assert_eq!(r[0], hash_to_float(0));
        assert_eq!(r[2], hash_to_float(4));
    }

    #[test]
    fn pointiness_is_a_half_on_flat_and_above_on_convex() {
        // flat: every edge lies in the plane, ⟂ the normal → acos(0) / π = 1/2
        let m = quads(&[0.0, 1.0]);
        for v in m.derived().pointiness.iter() {
            assert!((v - 0.5).abs() < 1e-6, "{v}");
        }
        // a cube's corners: the edges lean away from the outward normal → above 1/2
        let p: Vec<f32> = (0..8)
            .flat_map(|i| [(i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32])
            .collect();
        let idx = [
            0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4,
            6, 1, 3, 5, 3, 7, 5,
        ];
        let cube = Mesh::new("cube", &p, &idx, None, None, None).unwrap();
        for v in cube.derived().pointiness.iter() {
            assert!(*v > 0.55 && *v < 1.0, "{v}");
        }
    }
}
