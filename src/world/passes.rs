//! Transparent pass-throughs of a ray (Light Path's Transparent Depth): the cut-out
//! surfaces a closest-hit ray went through before the surface it stopped at. Counted only
//! in scenes where a material reads the path ([`super::RenderScene::counts_passes`]); the
//! traversal's filter records every surface it let through, and those in front of the
//! closest hit are the ones the ray passed (Cycles' transparent bounces, which restart the
//! ray there: Ray Length is measured from the last one).

use super::{Interaction, RenderScene};
use crate::scene::RayKind;
use glam::Vec3;
use std::cell::RefCell;

/// Most pass-throughs recorded per ray (more count as this many).
const MAX_PASSES: usize = 64;

impl RenderScene<'_> {
    /// [`Self::intersect`] counting the transparent surfaces passed.
    pub(super) fn intersect_counting(
        &self,
        o: Vec3,
        d: Vec3,
        tmax: f32,
        kind: RayKind,
    ) -> Option<Interaction> {
        // (instance, triangle, t) of each surface the filter let through
        let passed: RefCell<Vec<(u32, u32, f32)>> = RefCell::new(Vec::new());
        let hit = self.accel.intersect_filtered(o, d, tmax, |i, p, b1, b2| {
            if !self.sees(i, kind) {
                return false;
            }
            let stop = self.stops(o, d, kind, i, p, b1, b2);
            if !stop {
                let t = self.distance_to(o, d, i, p, b1, b2);
                let mut v = passed.borrow_mut();
                if v.len() < MAX_PASSES && !v.iter().any(|&(a, b, _)| a == i && b == p) {
                    v.push((i, p, t));
                }
            }
            stop
        });
        let t_hit = hit.map_or(tmax, |h| h.t);
        let v = passed.into_inner();
        let front = v.iter().filter(|x| x.2 < t_hit);
        let n = front.clone().count().min(u8::MAX as usize) as u8;
        let last = front.map(|x| x.2).fold(0.0f32, f32::max);
        self.intersect_after(o, d, tmax, kind, Some((hit, n, last)))
    }

    /// The transparent surfaces the segment from `o` to `target` passes, decided as the
    /// shadow ray [`Self::occluded_to`] along it decides them (a camera joined to a light
    /// path's vertex sees it through them); 0 unless counted.
    pub fn passes_between(&self, o: Vec3, target: Vec3) -> u8 {
        if !self.counts_passes {
            return 0;
        }
        let d = target - o;
        let passed: RefCell<Vec<(u32, u32)>> = RefCell::new(Vec::new());
        self.accel.intersect_filtered(o, d, 1.0, |i, p, b1, b2| {
            if self.sees(i, RayKind::Shadow) && !self.stops(o, d, RayKind::Shadow, i, p, b1, b2) {
                let mut v = passed.borrow_mut();
                if v.len() < MAX_PASSES && !v.contains(&(i, p)) {
                    v.push((i, p));
                }
            }
            false // every surface on the segment is looked at
        });
        passed.into_inner().len().min(u8::MAX as usize) as u8
    }

    /// Distance along (o, d) to barycentrics (b1, b2) of triangle `prim` of `instance`.
    fn distance_to(&self, o: Vec3, d: Vec3, instance: u32, prim: u32, b1: f32, b2: f32) -> f32 {
        let inst = &self.accel.instances[instance as usize];
        let mesh = &self.scene.meshes[inst.mesh];
        let [a, b, c] = mesh.indices[prim as usize].map(|i| mesh.positions[i as usize]);
        let local = a * (1.0 - b1 - b2) + b * b1 + c * b2;
        (inst.to_render.transform_point3(local) - o).dot(d)
    }
}
