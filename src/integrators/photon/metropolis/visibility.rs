//! The visibility function of Metropolis photon tracing (Hachisuka & Jensen 2011): V(u) = 1
//! when the photon path u stores at least one photon that a visible point of the current
//! pass gathers — within that point's radius, and counted there by the photon map's own
//! test ([`photon_contribution`]: facing surfaces, the viewer's side or through a BTDF) —
//! else 0. So V is exactly the support of what the pass's gathers see (the radius widened
//! by 1e-5 against rounding): a photon outside every visible path could not contribute.

use crate::bsdf::Frame;
use crate::photon_map::estimate::{SurfacePoint, photon_contribution};
use crate::photon_map::trace::Photon;
use glam::Vec3;
use std::collections::HashMap;

/// Radii are widened by this factor (float rounding may never make V narrower than a gather).
const SLACK: f32 = 1.0 + 1e-5;

/// One visible point of the pass, as a gather sees it.
#[derive(Clone, Copy, Debug)]
pub struct VisPoint<'a> {
    pub x: SurfacePoint<'a>,
    /// Its gather radius.
    pub r: f32,
}

/// The visible points of a pass in a uniform grid (Hachisuka & Jensen's and pbrt-v4's SPPM
/// structure, here a hash of cells): each point is listed in every cell its gather sphere
/// overlaps, so a photon reads the one cell it lies in.
pub struct VisiblePoints<'a> {
    /// Each point with its shading frame, ωo in that frame, and its radius (with the slack).
    points: Vec<(SurfacePoint<'a>, Frame, Vec3, f32)>,
    /// cell → range of `list`.
    cells: HashMap<[i32; 3], (u32, u32)>,
    list: Vec<u32>,
    inv_cell: f32,
}

/// Cells per point sphere along an axis at most (larger spheres make the cells larger).
const MAX_SPAN: f32 = 8.0;

impl<'a> VisiblePoints<'a> {
    /// Points with a positive, finite radius (others gather nothing).
    pub fn new(points: Vec<VisPoint<'a>>) -> Self {
        let points: Vec<(SurfacePoint<'a>, Frame, Vec3, f32)> = points
            .into_iter()
            .filter(|v| v.r > 0.0 && v.r.is_finite() && v.x.p.is_finite())
            .map(|v| {
                let frame = Frame::from_normal(v.x.ns);
                (v.x, frame, frame.to_local(v.x.wo), v.r * SLACK)
            })
            .collect();
        // cell edge: twice the median radius, but no sphere spans more than MAX_SPAN cells
        let mut radii: Vec<f32> = points.iter().map(|p| p.3).collect();
        radii.sort_by(f32::total_cmp);
        let (median, r_max) = match (radii.get(radii.len() / 2), radii.last()) {
            (Some(&m), Some(&x)) => (m, x),
            _ => (1.0, 1.0),
        };
        let cell = (2.0 * median).max(2.0 * r_max / MAX_SPAN);
        let inv_cell = 1.0 / cell;
        let mut pairs: Vec<([i32; 3], u32)> = Vec::new();
        for (i, (x, _, _, r)) in points.iter().enumerate() {
            let lo = cell_of(x.p - Vec3::splat(*r), inv_cell);
            let hi = cell_of(x.p + Vec3::splat(*r), inv_cell);
            for cx in lo[0]..=hi[0] {
                for cy in lo[1]..=hi[1] {
                    for cz in lo[2]..=hi[2] {
                        pairs.push(([cx, cy, cz], i as u32));
                    }
                }
            }
        }
        pairs.sort_unstable();
        let mut cells = HashMap::new();
        let mut list = Vec::with_capacity(pairs.len());
        let mut k = 0;
        while k < pairs.len() {
            let key = pairs[k].0;
            let begin = list.len() as u32;
            while k < pairs.len() && pairs[k].0 == key {
                list.push(pairs[k].1);
                k += 1;
            }
            cells.insert(key, (begin, list.len() as u32));
        }
        VisiblePoints {
            points,
            cells,
            list,
            inv_cell,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Does a visible point gather `ph`?
    pub fn sees(&self, ph: &Photon) -> bool {
        let Some(&(a, b)) = self.cells.get(&cell_of(ph.p, self.inv_cell)) else {
            return false;
        };
        self.list[a as usize..b as usize].iter().any(|&i| {
            let (x, frame, wo, r) = &self.points[i as usize];
            (ph.p - x.p).length_squared() <= r * r
                && photon_contribution(x, frame, *wo, ph).is_some()
        })
    }

    /// V(u) of a path that stored `photons`.
    pub fn visible(&self, photons: &[Photon]) -> bool {
        photons.iter().any(|ph| self.sees(ph))
    }
}

/// The grid cell of `p` (clamped far outside any scene).
#[inline]
fn cell_of(p: Vec3, inv_cell: f32) -> [i32; 3] {
    let c = (p * inv_cell)
        .floor()
        .clamp(Vec3::splat(-1e9), Vec3::splat(1e9));
    [c.x as i32, c.y as i32, c.z as i32]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rgb;
    use crate::bsdf::Bsdf;
    use crate::lpe::Symbols;

    /// A photon at `p` that arrived from the side `n` faces.
    fn photon(p: Vec3, n: Vec3) -> Photon {
        Photon {
            p,
            wi: n,
            n,
            power: Rgb::ONE,
            bounces: 1,
            specular_chain: false,
            history: Symbols::new(false),
        }
    }

    #[test]
    fn within_own_radius_on_the_viewed_side_only() {
        let bsdf = Bsdf::Lambert {
            albedo: Rgb::splat(0.5),
        };
        // a floor seen from above (+z) at the origin, r 0.1; another at x = 5, r 1
        let at = |p: Vec3, r: f32| VisPoint {
            x: SurfacePoint {
                p,
                ng: Vec3::Z,
                ns: Vec3::Z,
                wo: Vec3::Z,
                bsdf: &bsdf,
            },
            r,
        };
        let v = VisiblePoints::new(vec![at(Vec3::ZERO, 0.1), at(Vec3::new(5.0, 0.0, 0.0), 1.0)]);
        assert!(v.sees(&photon(Vec3::new(0.09, 0.0, 0.0), Vec3::Z)));
        // below the floor (the back of a thin wall): a reflecting surface does not gather it
        assert!(!v.sees(&photon(Vec3::new(0.09, 0.0, 0.0), -Vec3::Z)));
        // inside the large radius's query range, outside the small point's own radius
        assert!(!v.sees(&photon(Vec3::new(0.2, 0.0, 0.0), Vec3::Z)));
        // a surface at right angles
        assert!(!v.sees(&photon(Vec3::new(0.05, 0.0, 0.0), Vec3::X)));
        assert!(v.sees(&photon(Vec3::new(5.9, 0.0, 0.0), Vec3::Z)));
        let none = VisiblePoints::new(vec![]);
        assert!(!none.visible(&[photon(Vec3::ZERO, Vec3::Z)]));
    }
}
