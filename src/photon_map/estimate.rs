//! A photon map (a kd-tree of photons with its emitted-path count) and the
//! radiance estimate L_r(x, ωo) ≈ Σ_p f(ωo, ωp) Φp K(|x − xp|, r) / N_emitted,
//! from the k nearest photons or a fixed radius.
//!
//! Each photon is weighted by |ωp·ns| / |ωp·ng| (its flux crossed the
//! geometric surface, the BSDF integrates against the shading cosine).
//!
//! A photon counts at a query point when it lies on a surface facing the same
//! way (|n_photon · n_query| ≥ 0.5, so no light bleeds round corners); the
//! BSDF then decides whether light from the photon's side reaches ωo (for a
//! reflecting surface, photons on the back of a thin wall give zero).

use super::kdtree::{KdTree, KnnScratch};
use super::kernel::Kernel;
use super::trace::{Photon, PhotonBatch};
use crate::Rgb;
use crate::bsdf::{Bsdf, Frame};
use crate::transport::VisiblePoint;
use glam::Vec3;

/// The surface point a radiance estimate is for.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint<'b> {
    pub p: Vec3,
    /// Geometric normal (either side).
    pub ng: Vec3,
    /// Shading normal (the BSDF's frame).
    pub ns: Vec3,
    /// Unit direction toward the viewer.
    pub wo: Vec3,
    pub bsdf: &'b Bsdf,
}

impl<'b> SurfacePoint<'b> {
    /// A camera path's visible point as a query.
    pub fn visible(vp: &'b VisiblePoint) -> Self {
        SurfacePoint {
            p: vp.si.p,
            ng: vp.si.ng,
            ns: vp.si.ns,
            wo: vp.wo,
            bsdf: &vp.bsdf,
        }
    }
}

pub struct PhotonMap {
    tree: KdTree<Photon>,
    emitted: u64,
}

/// Minimum |n_photon · n_query| for a photon to count.
const NORMAL_COS: f32 = 0.5;

impl PhotonMap {
    pub fn new(batch: PhotonBatch) -> PhotonMap {
        PhotonMap {
            emitted: batch.emitted,
            tree: KdTree::build(batch.photons),
        }
    }
    /// [`Self::new`] whose kd-tree build asks `stop` as it goes (None: stopped).
    pub fn new_checked(batch: PhotonBatch, stop: &(dyn Fn() -> bool + Sync)) -> Option<PhotonMap> {
        Some(PhotonMap {
            emitted: batch.emitted,
            tree: KdTree::build_checked(batch.photons, stop)?,
        })
    }
    /// Emitted paths this map is normalised by.
    pub fn emitted(&self) -> u64 {
        self.emitted
    }
    pub fn len(&self) -> usize {
        self.tree.len()
    }
    pub fn is_empty(&self) -> bool {
        self.tree.is_empty()
    }
    pub fn bytes(&self) -> usize {
        self.tree.bytes()
    }
    pub fn tree(&self) -> &KdTree<Photon> {
        &self.tree
    }

    /// f(ωo, ωp) · Φp for photon `i` at `x`, or None if it does not count.
    #[inline]
    fn contribution(&self, x: &SurfacePoint, frame: &Frame, wo: Vec3, i: u32) -> Option<Rgb> {
        photon_contribution(x, frame, wo, &self.tree.items()[i as usize])
    }

    /// Reflected radiance at `x` from the `k` nearest photons within
    /// `max_r` (∞ for none), the kernel's radius being the k-th distance
    /// (or `max_r` when fewer are found). `scratch` is reused between calls.
    pub fn radiance_knn(
        &self,
        x: &SurfacePoint,
        k: usize,
        max_r: f32,
        kernel: Kernel,
        scratch: &mut KnnScratch,
    ) -> Rgb {
        self.radiance_knn_each(x, (k, max_r, kernel), scratch, |_, _| {})
    }

    /// [`Self::radiance_knn`] with `(k, max_r, kernel)`, showing `visit` each photon that
    /// counts with its share of the estimate (f·Φ·K / N_emitted; the shares sum to it).
    pub fn radiance_knn_each(
        &self,
        x: &SurfacePoint,
        (k, max_r, kernel): (usize, f32, Kernel),
        scratch: &mut KnnScratch,
        mut visit: impl FnMut(&Photon, Rgb),
    ) -> Rgb {
        if self.emitted == 0 || self.tree.is_empty() {
            return Rgb::ZERO;
        }
        self.tree
            .knn_hinted(x.p, k, max_r, &mut scratch.found, &mut scratch.hint);
        let found = &scratch.found;
        let Some(last) = found.last() else {
            return Rgb::ZERO;
        };
        let r2 = if found.len() < k && max_r.is_finite() {
            max_r * max_r
        } else {
            last.d2
        };
        if !(r2 > 0.0) {
            return Rgb::ZERO;
        }
        let frame = Frame::from_normal(x.ns);
        let wo = frame.to_local(x.wo);
        let mut sum = Rgb::ZERO;
        let inv_n = 1.0 / self.emitted as f32;
        for f in found.iter() {
            if let Some(c) = self.contribution(x, &frame, wo, f.index) {
                let v = c * kernel.weight(f.d2, r2);
                sum += v;
                visit(&self.tree.items()[f.index as usize], v * inv_n);
            }
        }
        sum / self.emitted as f32
    }

    /// Reflected radiance at `x` from the photons within radius `r`.
    pub fn radiance_radius(&self, x: &SurfacePoint, r: f32, kernel: Kernel) -> Rgb {
        if self.emitted == 0 {
            return Rgb::ZERO;
        }
        let frame = Frame::from_normal(x.ns);
        let wo = frame.to_local(x.wo);
        let r2 = r * r;
        let mut sum = Rgb::ZERO;
        self.tree.for_each_within(x.p, r, |i, d2| {
            if let Some(c) = self.contribution(x, &frame, wo, i) {
                sum += c * kernel.weight(d2, r2);
            }
        });
        sum / self.emitted as f32
    }

    /// Progressive photon mapping's per-pass statistics at `x`: the number
    /// of photons M within `r` and Σ f·Φ over them (not divided by the area
    /// or the emitted count).
    pub fn gather(&self, x: &SurfacePoint, r: f32) -> (u32, Rgb) {
        self.gather_each(x, r, |_, _| {})
    }

    /// [`Self::gather`], showing `visit` each photon that counts with its f·Φ.
    pub fn gather_each(
        &self,
        x: &SurfacePoint,
        r: f32,
        mut visit: impl FnMut(&Photon, Rgb),
    ) -> (u32, Rgb) {
        let frame = Frame::from_normal(x.ns);
        let wo = frame.to_local(x.wo);
        let (mut m, mut sum) = (0u32, Rgb::ZERO);
        self.tree.for_each_within(x.p, r, |i, _| {
            if let Some(c) = self.contribution(x, &frame, wo, i) {
                m += 1;
                sum += c;
                visit(&self.tree.items()[i as usize], c);
            }
        });
        (m, sum)
    }
}

/// f(ωo, ωp) · Φp of photon `ph` at `x` (`frame` of x's shading normal, `wo` = x.wo in it),
/// or None if it does not count there (what every estimate, and Metropolis photon tracing's
/// visibility, decide by).
#[inline]
pub fn photon_contribution(x: &SurfacePoint, frame: &Frame, wo: Vec3, ph: &Photon) -> Option<Rgb> {
    let c = ph.n.dot(x.ng);
    if c.abs() < NORMAL_COS {
        return None;
    }
    let wi = frame.to_local(ph.wi);
    let f = x.bsdf.eval(wo, wi);
    // same side: always counted (even where f is 0); other side only through a BTDF
    let same_side = c * x.ng.dot(x.wo) >= 0.0;
    if !same_side && !(f.max_element() > 0.0) {
        return None;
    }
    // the photon's flux crossed the geometric surface; the BSDF weighs by the
    // shading normal's cosine: |ωp·ns| / |ωp·ng| (Veach's shading-normal
    // correction on the density estimate; 1 where ns = ng)
    let cg = ph.wi.dot(x.ng).abs();
    let corr = if cg > 0.0 {
        ph.wi.dot(x.ns).abs() / cg
    } else {
        0.0
    };
    Some(f * ph.power * corr)
}
