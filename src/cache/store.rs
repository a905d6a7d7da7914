//! The irradiance cache: records in an octree, InterpolateFromCache, and
//! insertion with neighbour clamping.

use super::octree::Octree;
use super::record::Record;
use super::weight::usable;
use crate::Rgb;
use glam::Vec3;

/// Result of InterpolateFromCache.
#[derive(Clone, Copy, Debug)]
pub struct Interpolated {
    pub e: Rgb,
    /// Records with w > 0 that passed the behind test.
    pub used: u32,
}

#[derive(Clone, Debug)]
pub struct Cache {
    pub records: Vec<Record>,
    octree: Octree,
    center: Vec3,
    half: f32,
    pub kappa: f32,
    pub gradients: bool,
    pub neighbour_clamping: bool,
}

impl Cache {
    /// An empty cache over the cube (center, half) (the scene's bounds).
    pub fn new(
        center: Vec3,
        half: f32,
        kappa: f32,
        gradients: bool,
        neighbour_clamping: bool,
    ) -> Cache {
        Cache {
            records: Vec::new(),
            octree: Octree::new(center, half),
            center,
            half,
            kappa,
            gradients,
            neighbour_clamping,
        }
    }

    pub fn bounds(&self) -> (Vec3, f32) {
        (self.center, self.half)
    }

    pub fn len(&self) -> usize {
        self.records.len()
    }

    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }

    pub fn octree_nodes(&self) -> usize {
        self.octree.node_count()
    }

    /// Indices of the usable records at (p, n), via the octree (sorted).
    pub fn usable_records(&self, p: Vec3, n: Vec3) -> Vec<u32> {
        let mut v = Vec::new();
        self.octree.candidates(p, |i| {
            if usable(&self.records[i as usize], p, n, self.kappa).is_some() {
                v.push(i);
            }
        });
        v.sort_unstable();
        v.dedup();
        v
    }

    /// The same by scanning every record (for testing the octree).
    pub fn usable_records_brute_force(&self, p: Vec3, n: Vec3) -> Vec<u32> {
        (0..self.records.len() as u32)
            .filter(|&i| usable(&self.records[i as usize], p, n, self.kappa).is_some())
            .collect()
    }

    /// InterpolateFromCache(p): Σ w_i E_i(p) / Σ w_i over the usable records;
    /// None when there is none (E invalid). A record stored in several
    /// octree nodes is met once per path (a path holds one node per level
    /// and a record lives on one level).
    pub fn interpolate(&self, p: Vec3, n: Vec3) -> Option<Interpolated> {
        let mut sum = Rgb::ZERO;
        let mut wsum = 0.0f32;
        let mut used = 0u32;
        self.octree.candidates(p, |i| {
            let r = &self.records[i as usize];
            if let Some(w) = usable(r, p, n, self.kappa) {
                sum += r.extrapolate(p, n, self.gradients) * w;
                wsum += w;
                used += 1;
            }
        });
        (wsum > 0.0).then(|| Interpolated {
            e: sum / wsum,
            used,
        })
    }

    /// Is (p, n) covered by some record?
    pub fn covered(&self, p: Vec3, n: Vec3) -> bool {
        let mut found = false;
        self.octree.candidates(p, |i| {
            if !found && usable(&self.records[i as usize], p, n, self.kappa).is_some() {
                found = true;
            }
        });
        found
    }

    /// InsertIntoCache. With neighbour clamping (Křivánek et al. 2006) the
    /// radii of the new record and of every record whose sphere contains
    /// its position obey R_i ≤ R_j + ‖p_i − p_j‖ both ways, so a record
    /// next to a small one cannot claim space across nearby geometry.
    /// Radii only shrink, so the records stay in valid octree nodes.
    pub fn insert(&mut self, mut rec: Record) -> u32 {
        if self.neighbour_clamping {
            let mut near = Vec::new();
            self.octree.candidates(rec.p, |i| near.push(i));
            near.sort_unstable();
            near.dedup();
            for i in near {
                let other = &mut self.records[i as usize];
                let d = (other.p - rec.p).length();
                if d >= other.reach(self.kappa) {
                    continue;
                }
                rec.r = rec.r.min(other.r + d).max(rec.r_min);
                other.r = other.r.min(rec.r + d).max(other.r_min);
            }
        }
        let id = self.records.len() as u32;
        let reach = rec.reach(self.kappa);
        self.octree.insert(id, rec.p, reach);
        self.records.push(rec);
        id
    }

    /// Insert without clamping or changing anything (loading a saved cache).
    pub fn insert_exact(&mut self, rec: Record) {
        let id = self.records.len() as u32;
        self.octree.insert(id, rec.p, rec.reach(self.kappa));
        self.records.push(rec);
    }
}
