//! The visibility function of Metropolis photon tracing (Hachisuka & Jensen 2011): V(u) = 1
//! when the photon path u stores at least one photon that a visible point of the current
//! pass gathers — within that point's radius, and counted there by the photon map's own
//! test ([`photon_contribution`]: facing surfaces, the viewer's side or through a BTDF) —
//! else 0. So V is exactly the support of what the pass's gathers see (the radius widened
//! by 1e-5 against rounding): a photon outside every visible path could not contribute.

use crate::bsdf::Frame;
use crate::photon_map::KdTree;
use crate::photon_map::estimate::{SurfacePoint, photon_contribution};
use crate::photon_map::kdtree::Positioned;
use crate::photon_map::trace::Photon;
use glam::Vec3;

/// Radii are widened by this factor (float rounding may never make V narrower than a gather).
const SLACK: f32 = 1.0 + 1e-5;

/// One visible point of the pass, as a gather sees it.
#[derive(Clone, Copy, Debug)]
pub struct VisPoint<'a> {
    pub x: SurfacePoint<'a>,
    /// Its gather radius.
    pub r: f32,
}

/// A visible point in the tree: its position, radius and index.
#[derive(Clone, Copy, Debug)]
struct Node {
    p: Vec3,
    r: f32,
    i: u32,
}

impl Positioned for Node {
    #[inline]
    fn position(&self) -> Vec3 {
        self.p
    }
}

/// The visible points of a pass in a kd-tree, queried with the largest radius.
pub struct VisiblePoints<'a> {
    tree: KdTree<Node>,
    /// Each point with its shading frame and ωo in it.
    points: Vec<(SurfacePoint<'a>, Frame, Vec3)>,
    r_max: f32,
}

impl<'a> VisiblePoints<'a> {
    /// Points with a positive, finite radius (others gather nothing).
    pub fn new(points: Vec<VisPoint<'a>>) -> Self {
        let points: Vec<VisPoint> = points
            .into_iter()
            .filter(|v| v.r > 0.0 && v.r.is_finite() && v.x.p.is_finite())
            .collect();
        let nodes: Vec<Node> = points
            .iter()
            .enumerate()
            .map(|(i, v)| Node {
                p: v.x.p,
                r: v.r * SLACK,
                i: i as u32,
            })
            .collect();
        let r_max = nodes.iter().fold(0.0f32, |m, v| m.max(v.r));
        VisiblePoints {
            tree: KdTree::build(nodes),
            points: points
                .iter()
                .map(|v| {
                    let frame = Frame::from_normal(v.x.ns);
                    (v.x, frame, frame.to_local(v.x.wo))
                })
                .collect(),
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
        let nodes = self.tree.items();
        self.tree.for_each_within(ph.p, self.r_max, |i, d2| {
            let v = &nodes[i as usize];
            if !hit && d2 <= v.r * v.r {
                let (x, frame, wo) = &self.points[v.i as usize];
                hit = photon_contribution(x, frame, *wo, ph).is_some();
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
