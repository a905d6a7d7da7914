//! Precomputed irradiance at photon positions (Christensen 1999), the usual
//! speed-up of final gathering: irradiance E is estimated once at every
//! `every`-th photon of the global map (k nearest photons, same side), and a
//! gather ray landing on a Lambertian surface reads ρ/π · E from the nearest
//! such point facing the same way: one small lookup instead of a k-nearest
//! density estimate with a BSDF evaluation per photon. Other BSDFs use the
//! full estimate.

use super::estimate::PhotonMap;
use super::kdtree::{KdTree, KnnScratch, Positioned};
use super::kernel::Kernel;
use crate::Rgb;
use crate::budget::Watch;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

#[derive(Clone, Copy, Debug)]
pub struct IrradiancePoint {
    pub p: Vec3,
    /// Geometric normal on the lit side.
    pub n: Vec3,
    /// Irradiance (W/m²) on that side.
    pub e: Rgb,
}

impl Positioned for IrradiancePoint {
    fn position(&self) -> Vec3 {
        self.p
    }
}

pub struct IrradianceCache {
    tree: KdTree<IrradiancePoint>,
}

/// Candidates examined per lookup (the nearest facing the same way wins).
const LOOKUP_K: usize = 8;

impl IrradianceCache {
    /// Irradiance at every `every`-th photon of `map` from its `k` nearest
    /// photons (within `max_r`). Deterministic: each point depends only on the map.
    pub fn build(
        map: &PhotonMap,
        every: usize,
        k: usize,
        max_r: f32,
        kernel: Kernel,
    ) -> IrradianceCache {
        let never = AtomicBool::new(false);
        Self::build_watched(map, (every, k, max_r, kernel), &Watch::cancel_only(&never))
            .expect("an unwatched build is never stopped")
    }

    /// [`Self::build`] (`every`, `k`, `max_r`, `kernel`) in chunks of [`CHUNK`] points
    /// while `watch` allows; None when it stopped (final gathering then reads the map).
    pub fn build_watched(
        map: &PhotonMap,
        (every, k, max_r, kernel): (usize, usize, f32, Kernel),
        watch: &Watch,
    ) -> Option<IrradianceCache> {
        let photons = map.tree().items();
        let inv_n = 1.0 / map.emitted().max(1) as f32;
        let idx: Vec<usize> = (0..photons.len()).step_by(every.max(1)).collect();
        let chunks = idx.len().div_ceil(CHUNK) as u64;
        let done = AtomicU64::new(0);
        let parts: Vec<Option<Vec<IrradiancePoint>>> = idx
            .par_chunks(CHUNK)
            .map(|part| {
                if watch.stop() {
                    return None;
                }
                let mut scratch = KnnScratch::default();
                let points = part
                    .iter()
                    .map(|&i| point(map, i, (k, max_r, kernel), inv_n, &mut scratch))
                    .collect();
                watch.tick(done.fetch_add(1, Ordering::Relaxed) + 1, chunks);
                Some(points)
            })
            .collect();
        let mut points = Vec::with_capacity(idx.len());
        for p in parts {
            points.extend(p?);
        }
        Some(IrradianceCache {
            tree: KdTree::build(points),
        })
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

    /// Irradiance at `p` on the side `n` faces (None: no point nearby faces that way).
    pub fn lookup(&self, p: Vec3, n: Vec3, scratch: &mut KnnScratch) -> Option<Rgb> {
        self.tree.knn_hinted(
            p,
            LOOKUP_K,
            f32::INFINITY,
            &mut scratch.found,
            &mut scratch.hint,
        );
        let items = self.tree.items();
        scratch
            .found
            .iter()
            .map(|f| &items[f.index as usize])
            .find(|q| q.n.dot(n) >= 0.7)
            .map(|q| q.e)
    }
}

/// Points per unit of parallel work (and between the watch's checks).
const CHUNK: usize = 1024;

/// The irradiance point at photon `i`.
fn point(
    map: &PhotonMap,
    i: usize,
    (k, max_r, kernel): (usize, f32, Kernel),
    inv_n: f32,
    scratch: &mut KnnScratch,
) -> IrradiancePoint {
    let photons = map.tree().items();
    let ph = &photons[i];
    map.tree()
        .knn_hinted(ph.p, k, max_r, &mut scratch.found, &mut scratch.hint);
    let r2 = match scratch.found.last() {
        Some(l) if scratch.found.len() >= k || !max_r.is_finite() => l.d2,
        Some(_) => max_r * max_r,
        None => 0.0,
    };
    let mut e = Rgb::ZERO;
    for f in &scratch.found {
        let q = &photons[f.index as usize];
        if q.n.dot(ph.n) >= 0.5 {
            e += q.power * kernel.weight(f.d2, r2);
        }
    }
    IrradiancePoint {
        p: ph.p,
        n: ph.n,
        e: e * inv_n,
    }
}
