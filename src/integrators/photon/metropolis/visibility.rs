//! The visibility function of Metropolis photon tracing (Hachisuka & Jensen 2011): V(u) = 1
//! when the photon path u stores at least one photon that a visible point of the current
//! pass would gather — within that point's radius and on a surface facing its way (the
//! photon map's own test, |n_photon · n_point| ≥ 0.5) — else 0. V is never narrower than
//! what a gather counts, so every photon that could contribute lies in a visible path.

use crate::photon_map::KdTree;
use crate::photon_map::kdtree::Positioned;
use crate::photon_map::trace::Photon;
use glam::Vec3;

/// Minimum |n_photon · n_point| (the photon map's gather test).
const NORMAL_COS: f32 = 0.5;
/// Radii are widened by this factor (float rounding may never make V narrower than a gather).
const SLACK: f32 = 1.0 + 1e-5;

/// One visible point of the pass: where, its geometric normal, its gather radius.
#[derive(Clone, Copy, Debug)]
pub struct VisPoint {
    pub p: Vec3,
    pub n: Vec3,
    pub r: f32,
}

impl Positioned for VisPoint {
    #[inline]
    fn position(&self) -> Vec3 {
        self.p
    }
}

/// The visible points of a pass in a kd-tree, queried with the largest radius.
pub struct VisiblePoints {
    tree: KdTree<VisPoint>,
    r_max: f32,
}

impl VisiblePoints {
    /// Points with a positive, finite radius (others gather nothing).
    pub fn new(points: Vec<VisPoint>) -> Self {
        let points: Vec<VisPoint> = points
            .into_iter()
            .filter(|v| v.r > 0.0 && v.r.is_finite() && v.p.is_finite())
            .map(|v| VisPoint {
                r: v.r * SLACK,
                ..v
            })
            .collect();
        let r_max = points.iter().fold(0.0f32, |m, v| m.max(v.r));
        VisiblePoints {
            tree: KdTree::build(points),
            r_max,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.tree.is_empty()
    }

    /// Does a visible point gather `ph`?
    pub fn sees(&self, ph: &Photon) -> bool {
        if self.tree.is_empty() {
            return false;
        }
        let mut hit = false;
        let items = self.tree.items();
        self.tree.for_each_within(ph.p, self.r_max, |i, d2| {
            let v = &items[i as usize];
            if !hit && d2 <= v.r * v.r && ph.n.dot(v.n).abs() >= NORMAL_COS {
                hit = true;
            }
        });
        hit
    }

    /// V(u) of a path that stored `photons`.
    pub fn visible(&self, photons: &[Photon]) -> bool {
        photons.iter().any(|ph| self.sees(ph))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rgb;
    use crate::lpe::Symbols;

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
    fn within_own_radius_and_facing_only() {
        let v = VisiblePoints::new(vec![
            VisPoint {
                p: Vec3::ZERO,
                n: Vec3::Z,
                r: 0.1,
            },
            VisPoint {
                p: Vec3::new(5.0, 0.0, 0.0),
                n: Vec3::Z,
                r: 1.0,
            },
        ]);
        assert!(v.sees(&photon(Vec3::new(0.09, 0.0, 0.0), Vec3::Z)));
        assert!(v.sees(&photon(Vec3::new(0.09, 0.0, 0.0), -Vec3::Z)));
        // inside the large radius's query range, outside the small point's own radius
        assert!(!v.sees(&photon(Vec3::new(0.2, 0.0, 0.0), Vec3::Z)));
        assert!(!v.sees(&photon(Vec3::new(0.05, 0.0, 0.0), Vec3::X)));
        assert!(v.sees(&photon(Vec3::new(5.9, 0.0, 0.0), Vec3::Z)));
        let none = VisiblePoints::new(vec![]);
        assert!(!none.visible(&[photon(Vec3::ZERO, Vec3::Z)]));
    }
}
