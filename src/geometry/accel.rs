//! Two-level acceleration: a TLAS (CwBvh over instance bounds) whose leaves are
//! instances; each instance transforms the ray into its mesh's local space and
//! traverses that mesh's BLAS. Render space is world space shifted so the
//! camera sits at the origin (f64 → f32 after the shift keeps precision far
//! from the world origin).

use super::blas::{Blas, non_degenerate, positive_zeros};
use super::node_test::NodeRay;
use super::traverse::{Leaves, traverse};
use super::wide_build;
use super::wide_node::WideNode;
use crate::Result;
use crate::budget::{BuildCheck, NoCheck, build};
use crate::scene::Mesh;
use glam::{Affine3A, DMat4, DVec3, Mat3A, Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb;
use obvhs::triangle::Triangle;
use rayon::prelude::*;
use std::sync::Arc;

pub struct RenderInstance {
    pub mesh: usize,
    pub to_render: Affine3A,
    pub to_local: Affine3A,
    /// Inverse transpose of the linear part, for normals.
    pub normal_matrix: Mat3A,
    /// Largest column norm of the linear part and largest |translation|
    /// (render space): magnitudes for hit-point error bounds.
    pub scale: f32,
    pub shift: f32,
}

impl RenderInstance {
    /// `transform` is local→world; `origin` is the render-space origin in world space.
    pub fn new(mesh: usize, transform: DMat4, origin: DVec3) -> Self {
        let shifted = DMat4::from_translation(-origin) * transform;
        let inv = shifted.inverse();
        let to_render = Affine3A::from_mat4(shifted.as_mat4());
        let to_local = Affine3A::from_mat4(inv.as_mat4());
        let lin = glam::DMat3::from_mat4(shifted);
        let normal_matrix = Mat3A::from(lin.inverse().transpose().as_mat3());
        let scale = [lin.x_axis, lin.y_axis, lin.z_axis]
            .iter()
            .map(|c| c.length())
            .fold(0.0f64, f64::max) as f32;
        let shift = shifted.w_axis.truncate().abs().max_element() as f32;
        RenderInstance {
            mesh,
            to_render,
            to_local,
            normal_matrix,
            scale,
            shift,
        }
    }
}

/// A closest hit: instance, original triangle, t along the (render-space) ray,
/// barycentric weights of vertices 1 and 2.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub instance: u32,
    pub prim: u32,
    pub t: f32,
    pub b1: f32,
    pub b2: f32,
}

pub struct Accel {
    /// Meshes used by a single instance, baked into render space: one BVH
    /// with no instance overhead (as Cycles does for unshared meshes).
    baked: Blas,
    /// Baked slot id → (instance, triangle).
    baked_map: Vec<(u32, u32)>,
    /// BLAS per mesh for meshes shared by several instances (empty otherwise); shared
    /// with a render session that keeps them between renders.
    pub blas: Vec<Arc<Blas>>,
    pub instances: Vec<RenderInstance>,
    /// TLAS nodes (float 8-wide) whose leaf slots index `tlas_inst`.
    tlas: Vec<WideNode>,
    /// Power-of-two scale of the TLAS space (see `blas::traversal_scale`).
    tlas_scale: f32,
    /// TLAS slot → instance index.
    tlas_inst: Vec<u32>,
    pub bounds: Aabb,
    /// Zero-area or non-finite triangles left out.
    pub degenerate: usize,
}

fn transform_aabb(b: &Aabb, m: &Affine3A) -> Aabb {
    let mut out = Aabb::empty();
    for i in 0..8 {
        let p = Vec3A::new(
            if i & 1 == 0 { b.min.x } else { b.max.x },
            if i & 2 == 0 { b.min.y } else { b.max.y },
            if i & 4 == 0 { b.min.z } else { b.max.z },
        );
        out.extend(m.transform_point3a(p));
    }
    // padded like the BLAS boxes (obvhs's slab test is not conservative)
    let pad = out.min.abs().max(out.max.abs()).max_element() * 4.0e-7 + 1e-30;
    Aabb::new(out.min - Vec3A::splat(pad), out.max + Vec3A::splat(pad))
}

/// An instance's render-space box: the union of its BLAS's top-level child
/// boxes, each transformed (tighter than the transformed root box when the
/// instance is rotated: fewer rays enter instances they do not hit).
fn instance_box(b: &Blas, m: &Affine3A) -> Aabb {
    let mut out = Aabb::empty();
    for c in b.top_boxes() {
        out = out.union(&transform_aabb(&c, m));
    }
    out
}

/// Meshes with at least this many triangles are placed into render space in
/// parallel (smaller ones are not worth a parallel job each).
const PARALLEL_PLACING: usize = 16384;

/// Estimated seconds of a BVH build over `tris`, from a build over the first
/// [`build::PROBE`] (outside every traversal; only for builds a time budget must check).
fn probe_secs(tris: &[Triangle]) -> f64 {
    time_probe(tris[..tris.len().min(build::PROBE)].to_vec(), tris.len())
}

/// [`probe_secs`] for a shared mesh's BVH (its first triangles, in its own space).
fn probe_mesh_secs(m: &Mesh) -> f64 {
    let p = |i: u32| Vec3A::from(m.positions[i as usize]);
    let tris = m.indices[..m.indices.len().min(build::PROBE)]
        .iter()
        .map(|t| Triangle {
            v0: p(t[0]),
            v1: p(t[1]),
            v2: p(t[2]),
        })
        .collect();
    time_probe(tris, m.indices.len())
}

fn time_probe(probe: Vec<Triangle>, total: usize) -> f64 {
    let t = std::time::Instant::now();
    let ids = (0..probe.len() as u32).collect();
    drop(Blas::from_triangles(probe, ids, 0));
    build::scale_probe(t.elapsed().as_secs_f64(), total)
}

/// Bytes a triangle costs at the peak of the render scene's build (its triangle, id, node
/// share and the BVH builder's scratch): measured 498 B per triangle between grids of 320k
/// and 1.28M triangles (memory_peak_bytes; the mesh itself, ~20 B, included).
pub const BYTES_PER_TRIANGLE: u64 = 480;

impl Accel {
    /// Estimated bytes of the acceleration structure over these instances of `meshes`
    /// (single-use meshes are baked per instance, shared ones stored once).
    pub fn estimate_bytes(meshes: &[Mesh], instance_meshes: impl Iterator<Item = usize>) -> u64 {
        let mut uses = vec![0u64; meshes.len()];
        for m in instance_meshes {
            uses[m] += 1;
        }
        let tris: u64 = meshes
            .iter()
            .zip(&uses)
            .map(|(m, &u)| if u > 0 { m.indices.len() as u64 } else { 0 })
            .sum();
        tris.saturating_mul(BYTES_PER_TRIANGLE)
            .saturating_add(uses.iter().sum::<u64>() * 256)
    }

    pub fn new(meshes: &[Mesh], instances: Vec<RenderInstance>) -> Accel {
        match Self::new_checked(meshes, instances, &NoCheck) {
            Ok(a) => a,
            Err(e) => unreachable!("an unchecked build does not fail: {e}"),
        }
    }

    /// [`Self::new`] asking `check` between its pieces (each baked instance, each shared
    /// mesh's BVH) and before each BVH build (see [`crate::budget::build`]).
    pub fn new_checked(
        meshes: &[Mesh],
        instances: Vec<RenderInstance>,
        check: &dyn BuildCheck,
    ) -> Result<Accel> {
        let mut uses = vec![0usize; meshes.len()];
        for i in &instances {
            uses[i.mesh] += 1;
        }
        // bake single-use meshes
        let mut tris = Vec::new();
        let mut baked_map = Vec::new();
        let mut degenerate = 0;
        for (ii, inst) in instances.iter().enumerate() {
            if uses[inst.mesh] != 1 {
                continue;
            }
            let mesh = &meshes[inst.mesh];
            check.between(&format!("placing {} triangles", tris.len()))?;
            let before = tris.len();
            let place = |(t, idx): (usize, &[u32; 3])| {
                let v = idx.map(|i| {
                    inst.to_render
                        .transform_point3a(Vec3A::from(mesh.positions[i as usize]))
                });
                non_degenerate(v).map(|tri| (tri, (ii as u32, t as u32)))
            };
            if mesh.indices.len() >= PARALLEL_PLACING {
                let (t, m): (Vec<_>, Vec<_>) = mesh
                    .indices
                    .par_iter()
                    .enumerate()
                    .filter_map(place)
                    .unzip();
                tris.extend(t);
                baked_map.extend(m);
            } else {
                for (t, m) in mesh.indices.iter().enumerate().filter_map(place) {
                    tris.push(t);
                    baked_map.push(m);
                }
            }
            degenerate += mesh.indices.len() - (tris.len() - before);
        }
        let largest = (meshes.iter().zip(&uses))
            .filter(|(_, u)| **u == 1)
            .max_by_key(|(m, _)| m.indices.len());
        let what = match largest {
            Some((m, _)) => format!("the unshared meshes (largest: mesh '{}')", m.name),
            None => "the unshared meshes".to_string(),
        };
        let what = format!("the BVH of {what} ({} triangles)", tris.len());
        check.before_build(&what, tris.len(), &|| probe_secs(&tris))?;
        let ids = (0..tris.len() as u32).collect();
        let baked = Blas::from_triangles(tris, ids, 0);
        let blas: Vec<Arc<Blas>> = meshes
            .par_iter()
            .zip(&uses)
            .map(|(m, &u)| {
                Ok(Arc::new(if u >= 2 {
                    let what = format!(
                        "the BVH of mesh '{}' ({} triangles)",
                        m.name,
                        m.indices.len()
                    );
                    check.before_build(&what, m.indices.len(), &|| probe_mesh_secs(m))?;
                    Blas::build(m)
                } else {
                    Blas::empty()
                }))
            })
            .collect::<Result<_>>()?;
        check.between("the meshes' BVHs")?;
        for (m, &u) in blas.iter().zip(&uses) {
            if u >= 2 {
                degenerate += m.degenerate * u;
            }
        }
        Ok(Self::with_tlas(
            baked,
            baked_map,
            blas,
            instances,
            degenerate,
            |i| uses[i.mesh] >= 2,
        ))
    }

    /// Every instance in the TLAS over the given per-mesh BLAS (built before and kept):
    /// nothing baked, so moving an instance or the camera rebuilds only the TLAS over the
    /// instance boxes. What a render session uses.
    pub fn two_level(blas: &[Arc<Blas>], instances: Vec<RenderInstance>) -> Accel {
        let degenerate = instances.iter().map(|i| blas[i.mesh].degenerate).sum();
        Self::with_tlas(
            Blas::empty(),
            Vec::new(),
            blas.to_vec(),
            instances,
            degenerate,
            |_| true,
        )
    }

    /// The TLAS over the instances `in_tlas` accepts (with a non-empty BLAS).
    fn with_tlas(
        baked: Blas,
        baked_map: Vec<(u32, u32)>,
        blas: Vec<Arc<Blas>>,
        instances: Vec<RenderInstance>,
        degenerate: usize,
        in_tlas: impl Fn(&RenderInstance) -> bool,
    ) -> Accel {
        let mut boxes = Vec::new();
        let mut ids = Vec::new();
        let mut bounds = baked.bounds;
        for (i, inst) in instances.iter().enumerate() {
            let b = &blas[inst.mesh];
            if !in_tlas(inst) || b.is_empty() {
                continue;
            }
            let wb = instance_box(b, &inst.to_render);
            bounds = bounds.union(&wb);
            boxes.push(wb);
            ids.push(i as u32);
        }
        let mut tlas_bounds = Aabb::empty();
        for b in &boxes {
            tlas_bounds = tlas_bounds.union(b);
        }
        let tlas_scale = super::blas::traversal_scale(&tlas_bounds);
        let boxes: Vec<Aabb> = boxes
            .iter()
            .map(|b| Aabb::new(b.min * tlas_scale, b.max * tlas_scale))
            .collect();
        let (tlas, slots) = wide_build::build(&boxes, BvhBuildParams::fast_build());
        let tlas_inst = slots.iter().map(|&p| ids[p as usize]).collect();
        Accel {
            baked,
            baked_map,
            blas,
            instances,
            tlas,
            tlas_scale,
            tlas_inst,
            bounds,
            degenerate,
        }
    }

    /// Instances of shared meshes (in the TLAS; 0 = no two-level traversal at all).
    pub fn shared_instances(&self) -> usize {
        self.tlas_inst.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tlas_inst.is_empty() && self.baked.is_empty()
    }

    /// Same BVHs node for node and slot for slot (for determinism tests: the
    /// build must not depend on the thread count).
    pub fn same_layout(&self, other: &Accel) -> bool {
        self.baked.same_layout(&other.baked)
            && self.baked_map == other.baked_map
            && self.blas.len() == other.blas.len()
            && self
                .blas
                .iter()
                .zip(&other.blas)
                .all(|(a, b)| a.same_layout(b))
            && self.tlas == other.tlas
            && self.tlas_inst == other.tlas_inst
    }

    pub fn bytes(&self) -> usize {
        self.blas.iter().map(|b| b.bytes()).sum::<usize>()
            + self.baked.bytes()
            + self.baked_map.len() * 8
            + self.instances.len() * std::mem::size_of::<RenderInstance>()
            + self.tlas.len() * std::mem::size_of::<WideNode>()
    }

    /// Closest hit with t in (0, tmax). `dir` need not be normalised.
    pub fn intersect(&self, org: Vec3, dir: Vec3, tmax: f32) -> Option<Hit> {
        self.intersect_filtered(org, dir, tmax, |_, _, _, _| true)
    }

    /// Closest hit with t in (0, tmax) that `keep(instance, prim, b1, b2)` accepts.
    pub fn intersect_filtered(
        &self,
        org: Vec3,
        dir: Vec3,
        tmax: f32,
        keep: impl Fn(u32, u32, f32, f32) -> bool,
    ) -> Option<Hit> {
        let (o, d) = (Vec3A::from(org), positive_zeros(Vec3A::from(dir)));
        let baked_keep = |p: u32, b1, b2| {
            let (i, pr) = self.baked_map[p as usize];
            keep(i, pr, b1, b2)
        };
        let best: Option<Hit> = self
            .baked
            .closest_filtered(o, d, 0.0, tmax, baked_keep)
            .map(|h| {
                let (instance, prim) = self.baked_map[h.prim as usize];
                Hit {
                    instance,
                    prim,
                    t: h.hit.t,
                    b1: h.hit.b1,
                    b2: h.hit.b2,
                }
            });
        if self.tlas_inst.is_empty() {
            return best;
        }
        let k = self.tlas_scale;
        let mut leaves = TlasClosest {
            accel: self,
            o,
            d,
            k,
            inv_k: 1.0 / k,
            keep,
            best,
        };
        let tm = best.map_or(tmax, |h| h.t) * k;
        traverse(&self.tlas, &NodeRay::new(o * k, d, 0.0), tm, &mut leaves);
        leaves.best
    }

    /// Whether the segment org + t·dir, t in (0, tmax), hits anything.
    pub fn occluded(&self, org: Vec3, dir: Vec3, tmax: f32) -> bool {
        self.occluded_filtered(org, dir, tmax, |_, _, _, _| true)
    }

    /// Whether the segment hits anything `keep(instance, prim, b1, b2)` accepts.
    pub fn occluded_filtered(
        &self,
        org: Vec3,
        dir: Vec3,
        tmax: f32,
        keep: impl Fn(u32, u32, f32, f32) -> bool,
    ) -> bool {
        let (o, d) = (Vec3A::from(org), positive_zeros(Vec3A::from(dir)));
        let baked_keep = |p: u32, b1, b2| {
            let (i, pr) = self.baked_map[p as usize];
            keep(i, pr, b1, b2)
        };
        if self.baked.any_filtered(o, d, 0.0, tmax, baked_keep) {
            return true;
        }
        if self.tlas_inst.is_empty() {
            return false;
        }
        let k = self.tlas_scale;
        let mut leaves = TlasAny {
            accel: self,
            o,
            d,
            inv_k: 1.0 / k,
            keep,
        };
        traverse(
            &self.tlas,
            &NodeRay::new(o * k, d, 0.0),
            tmax * k,
            &mut leaves,
        )
    }

    /// The instance in TLAS slot `slot` and the ray in its mesh's space.
    #[inline(always)]
    fn instance_ray(&self, slot: u32, o: Vec3A, d: Vec3A) -> (u32, &Blas, Vec3A, Vec3A) {
        let ii = self.tlas_inst[slot as usize];
        let inst = &self.instances[ii as usize];
        let lo = inst.to_local.transform_point3a(o);
        let ld = inst.to_local.transform_vector3a(d);
        (ii, &self.blas[inst.mesh], lo, ld)
    }
}

/// TLAS leaves for closest hits: each instance's BLAS up to the current best.
struct TlasClosest<'a, K> {
    accel: &'a Accel,
    o: Vec3A,
    d: Vec3A,
    k: f32,
    /// 1 / k: exact, k is a power of two.
    inv_k: f32,
    keep: K,
    best: Option<Hit>,
}

impl<K: Fn(u32, u32, f32, f32) -> bool> Leaves for TlasClosest<'_, K> {
    #[inline(always)]
    fn visit(&mut self, base: u32, mut bits: u32, tmax: &mut f32) -> bool {
        while bits != 0 {
            let i = bits.trailing_zeros();
            bits &= bits - 1;
            let (ii, blas, lo, ld) = self.accel.instance_ray(base + i, self.o, self.d);
            let keep = &self.keep;
            if let Some(h) = blas.closest_filtered(lo, ld, 0.0, *tmax * self.inv_k, |p, b1, b2| {
                keep(ii, p, b1, b2)
            }) {
                self.best = Some(Hit {
                    instance: ii,
                    prim: h.prim,
                    t: h.hit.t,
                    b1: h.hit.b1,
                    b2: h.hit.b2,
                });
                *tmax = h.hit.t * self.k;
            }
        }
        false
    }
}

/// TLAS leaves for occlusion: stop at the first instance that blocks.
struct TlasAny<'a, K> {
    accel: &'a Accel,
    o: Vec3A,
    d: Vec3A,
    /// 1 / the TLAS scale: exact, the scale is a power of two.
    inv_k: f32,
    keep: K,
}

impl<K: Fn(u32, u32, f32, f32) -> bool> Leaves for TlasAny<'_, K> {
    #[inline(always)]
    fn visit(&mut self, base: u32, mut bits: u32, tmax: &mut f32) -> bool {
        while bits != 0 {
            let i = bits.trailing_zeros();
            bits &= bits - 1;
            let (ii, blas, lo, ld) = self.accel.instance_ray(base + i, self.o, self.d);
            let keep = &self.keep;
            if blas.any_filtered(lo, ld, 0.0, *tmax * self.inv_k, |p, b1, b2| {
                keep(ii, p, b1, b2)
            }) {
                return true;
            }
        }
        false
    }
}
