//! Gathering at a shading point by micro-rasterisation (Christensen 2008;
//! Ritschel et al. 2009): the octree is traversed nearest child first; a
//! node that subtends less than `max_solid_angle` is drawn as one cluster
//! from its spherical harmonics (projected area and power toward the
//! point); otherwise it is opened. Leaf surfels are drawn as disks — those
//! within `NEAR_RADII` of their radius exactly, by casting the raster's
//! pixel rays against the disk (no gaps at contacts), the rest as splats.
//! Back faces are culled per surfel and per node (normal cone + bounding
//! sphere), nodes below the tangent plane are skipped.

use super::PointCloud;
use super::raster::{Depth, Layout, Raster, SPLAT_AREA};
use super::sh;
use crate::bsdf::Frame;
use glam::Vec3;

/// Surfels closer than this many of their radii are ray-cast exactly.
pub const NEAR_RADII: f32 = 4.0;

/// What is gathered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gathers {
    /// Radiance of the surfels (irradiance).
    Radiance,
    /// Coverage only (ambient occlusion).
    Occlusion,
}

#[derive(Clone, Copy, Debug)]
pub struct GatherOptions {
    pub max_solid_angle: f32,
    pub what: Gathers,
}

/// The result at one point.
#[derive(Clone, Copy, Debug, Default)]
pub struct Gathered {
    /// Irradiance E = Σ L cos ω over the raster.
    pub e: Vec3,
    /// Cosine-weighted coverage / π (1 = fully occluded).
    pub occlusion: f32,
    /// Elements drawn: clusters, splatted disks, exact disks; Σ of their octree levels.
    pub clusters: u32,
    pub disks: u32,
    pub exact: u32,
    pub level_sum: u64,
}

impl Gathered {
    /// Mean octree level of what was drawn.
    pub fn mean_level(&self) -> f32 {
        let n = self.clusters + self.disks + self.exact;
        if n == 0 {
            0.0
        } else {
            self.level_sum as f32 / n as f32
        }
    }
}

/// Gather at `p` over the hemisphere of unit normal `n` into `raster` (cleared here).
pub fn gather(
    cloud: &PointCloud,
    layout: &Layout,
    raster: &mut Raster,
    (p, n): (Vec3, Vec3),
    opts: GatherOptions,
) -> Gathered {
    raster.clear();
    let mut g = Gathered::default();
    if cloud.octree.nodes.is_empty() {
        return g;
    }
    let frame = Frame::from_normal(n);
    let radiance = opts.what == Gathers::Radiance;
    let mut stack: Vec<u32> = Vec::with_capacity(64);
    stack.push(0);
    let nodes = &cloud.octree.nodes;
    while let Some(ni) = stack.pop() {
        let node = &nodes[ni as usize];
        let v = node.center - p;
        let d2 = v.length_squared();
        let d = d2.sqrt();
        // wholly below the tangent plane
        if v.dot(n) < -node.radius {
            continue;
        }
        if node.faces_away_from(p) {
            continue;
        }
        if d > node.radius {
            let omega = std::f32::consts::PI * node.radius * node.radius / d2;
            if omega < opts.max_solid_angle {
                let w = v / d;
                let local = frame.to_local(w);
                if local.z > 0.0 {
                    let area = sh::eval(&node.area_sh, -w);
                    if area > 0.0 {
                        let l = if radiance {
                            (sh::eval_rgb(&node.power_sh, -w) / area).max(Vec3::ZERO)
                        } else {
                            Vec3::ZERO
                        };
                        let depth = Depth {
                            z: d,
                            x: v,
                            n: node.cone_axis,
                            thickness: node.thickness.min(node.radius) + 0.1 * node.radius,
                        };
                        raster.splat(layout, local, area / d2, l, depth);
                        g.clusters += 1;
                        g.level_sum += node.level as u64;
                    }
                }
                continue;
            }
        }
        if node.leaf {
            let (a, b) = (node.first as usize, (node.first + node.count) as usize);
            for s in &cloud.surfels[a..b] {
                let v = s.p - p;
                let d2 = v.length_squared();
                if d2 < 1e-12 {
                    continue;
                }
                let d = d2.sqrt();
                // the point must lie in front of the disk's plane
                let h = -s.n.dot(v);
                if h <= 1e-3 * s.r {
                    continue;
                }
                let w = v / d;
                let facing = h / d;
                let l = if radiance { s.radiance } else { Vec3::ZERO };
                let depth = Depth {
                    z: d,
                    x: v,
                    n: s.n,
                    thickness: 0.5 * s.r,
                };
                if d < NEAR_RADII * s.r {
                    let (c, nl) = (frame.to_local(v), frame.to_local(s.n));
                    // grown like the splats, so that the disks' union covers their surface
                    raster.disk_exact(layout, c, nl, s.r * SPLAT_AREA.sqrt(), l, depth);
                    g.exact += 1;
                } else {
                    let local = frame.to_local(w);
                    if local.z <= 0.0 {
                        continue;
                    }
                    raster.splat(layout, local, s.area * facing / d2, l, depth);
                    g.disks += 1;
                }
                g.level_sum += node.level as u64;
            }
            continue;
        }
        // children nearest first: push the farthest first
        let (a, b) = (node.first as usize, (node.first + node.count) as usize);
        let mut ch: [(f32, u32); 8] = [(0.0, 0); 8];
        for (k, ci) in (a..b).enumerate() {
            ch[k] = ((nodes[ci].center - p).length_squared(), ci as u32);
        }
        let ch = &mut ch[..b - a];
        ch.sort_by(|x, y| y.0.total_cmp(&x.0));
        stack.extend(ch.iter().map(|c| c.1));
    }
    let (e, occlusion) = raster.resolve(layout);
    g.e = e;
    g.occlusion = occlusion;
    g
}
