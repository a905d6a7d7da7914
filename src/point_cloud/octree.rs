//! The octree of clusters over the surfels (Christensen's point-based colour
//! bleeding): each node has a bounding sphere, a normal cone, and the sums
//! of its surfels' projected area and power (radiance × projected area) as
//! order-2 spherical harmonics ([`super::sh`]). Below the root, one subtree
//! per normal bin ([`normal_bin`]), then octants. Surfels are reordered so
//! every node covers a contiguous range; children follow their parent in
//! the node array, so power is updated bottom-up in one reverse sweep.

use super::sh;
use super::surfel::Surfel;
use glam::Vec3;

/// Most surfels in a leaf.
pub const LEAF_SIZE: usize = 8;
/// Deepest level (coincident points stop splitting here).
pub const MAX_LEVEL: u8 = 24;

#[derive(Clone, Debug)]
pub struct Node {
    pub center: Vec3,
    pub radius: f32,
    /// Normal cone: unit axis and cos of its half angle (−1: every direction).
    pub cone_axis: Vec3,
    pub cone_cos: f32,
    /// Largest |(x − center)·cone_axis| over its surfels (the slab they lie in).
    pub thickness: f32,
    /// Σ A·max(0, n·ω) and Σ L·A·max(0, n·ω) projected on SH.
    pub area_sh: [f32; sh::N],
    pub power_sh: [Vec3; sh::N],
    /// Children [first, first + count) in the node array, or surfels [first, first + count)
    /// for a leaf.
    pub first: u32,
    pub count: u32,
    pub leaf: bool,
    pub level: u8,
}

pub struct Octree {
    pub nodes: Vec<Node>,
}

impl Node {
    /// True if `p` lies behind (or in) the plane of every surfel of the node: with the
    /// normals within the cone and the positions within the slab and the sphere, the
    /// height h = (p − x)·n of `p` over a surfel is at most
    /// |p − c|·cos(max(β − α, 0)) + thickness + r·sin α (β: the angle from the cone's axis
    /// to p − c, α the cone's half angle).
    pub fn faces_away_from(&self, p: Vec3) -> bool {
        if self.cone_cos <= 0.0 {
            return false;
        }
        let v = p - self.center;
        let d = v.length();
        if d <= 0.0 {
            return false;
        }
        let beta = (self.cone_axis.dot(v) / d).clamp(-1.0, 1.0).acos();
        let alpha = self.cone_cos.clamp(-1.0, 1.0).acos();
        let h = d * (beta - alpha).max(0.0).cos() + self.thickness + self.radius * alpha.sin();
        h <= 1e-6 * d
    }
}

impl Octree {
    /// Build over `surfels`, reordering them.
    pub fn build(surfels: &mut Vec<Surfel>) -> Octree {
        let mut t = Octree { nodes: Vec::new() };
        if surfels.is_empty() {
            return t;
        }
        let mut idx: Vec<u32> = (0..surfels.len() as u32).collect();
        // the root's children: one subtree per normal bin
        idx.sort_by_key(|&i| normal_bin(surfels[i as usize].n));
        let mut bounds = [0usize; 7];
        for &i in &idx {
            bounds[normal_bin(surfels[i as usize].n) + 1] += 1;
        }
        for k in 0..6 {
            bounds[k + 1] += bounds[k];
        }
        let bins: Vec<(usize, usize)> = (0..6)
            .filter(|&k| bounds[k + 1] > bounds[k])
            .map(|k| (bounds[k], bounds[k + 1]))
            .collect();
        t.nodes.push(empty_node(0));
        for _ in &bins {
            t.nodes.push(empty_node(1));
        }
        let root = &mut t.nodes[0];
        (root.first, root.count, root.leaf) = (1, bins.len() as u32, false);
        for (bi, (a, b)) in bins.into_iter().enumerate() {
            t.split(1 + bi, surfels, &mut idx[a..b], a as u32, 1);
        }
        let reordered: Vec<Surfel> = idx.iter().map(|&i| surfels[i as usize]).collect();
        *surfels = reordered;
        t.update_geometry(surfels);
        t.update_power(surfels);
        t
    }

    /// Node `ni` over idx[start..start+len] (len = all of `idx` here).
    fn split(&mut self, ni: usize, s: &[Surfel], idx: &mut [u32], start: u32, level: u8) {
        let (lo, hi) = idx
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &i| {
                let p = s[i as usize].p;
                (lo.min(p), hi.max(p))
            });
        let len = idx.len();
        if len <= LEAF_SIZE || level >= MAX_LEVEL || (hi - lo).max_element() <= 0.0 {
            let n = &mut self.nodes[ni];
            (n.first, n.count, n.leaf) = (start, len as u32, true);
            return;
        }
        let c = 0.5 * (lo + hi);
        let oct = |p: Vec3| {
            (p.x > c.x) as usize | ((p.y > c.y) as usize) << 1 | ((p.z > c.z) as usize) << 2
        };
        idx.sort_by_key(|&i| oct(s[i as usize].p));
        let mut bounds = [0usize; 9];
        for &i in idx.iter() {
            bounds[oct(s[i as usize].p) + 1] += 1;
        }
        for k in 0..8 {
            bounds[k + 1] += bounds[k];
        }
        let children: Vec<(usize, usize)> = (0..8)
            .filter(|&k| bounds[k + 1] > bounds[k])
            .map(|k| (bounds[k], bounds[k + 1]))
            .collect();
        let first = self.nodes.len();
        for _ in &children {
            self.nodes.push(empty_node(level + 1));
        }
        let n = &mut self.nodes[ni];
        (n.first, n.count, n.leaf) = (first as u32, children.len() as u32, false);
        for (ci, (a, b)) in children.into_iter().enumerate() {
            self.split(first + ci, s, &mut idx[a..b], start + a as u32, level + 1);
        }
    }

    /// Bounding spheres, normal cones and area SH, bottom-up.
    fn update_geometry(&mut self, s: &[Surfel]) {
        for ni in (0..self.nodes.len()).rev() {
            let (first, count, leaf) = {
                let n = &self.nodes[ni];
                (n.first as usize, n.count as usize, n.leaf)
            };
            let mut area_sh = [0.0f32; sh::N];
            let mut lo = Vec3::INFINITY;
            let mut hi = Vec3::NEG_INFINITY;
            let mut axis = Vec3::ZERO;
            let mut normals: Vec<(Vec3, f32)> = Vec::new();
            if leaf {
                for x in &s[first..first + count] {
                    lo = lo.min(x.p - Vec3::splat(x.r));
                    hi = hi.max(x.p + Vec3::splat(x.r));
                    let a = sh::disk_area(x.n, x.area);
                    for k in 0..sh::N {
                        area_sh[k] += a[k];
                    }
                    axis += x.n * x.area;
                    normals.push((x.n, 1.0));
                }
            } else {
                for c in &self.nodes[first..first + count] {
                    lo = lo.min(c.center - Vec3::splat(c.radius));
                    hi = hi.max(c.center + Vec3::splat(c.radius));
                    for (a, b) in area_sh.iter_mut().zip(c.area_sh) {
                        *a += b;
                    }
                    axis += c.cone_axis * c.area_sh[0];
                    normals.push((c.cone_axis, c.cone_cos));
                }
            }
            let center = 0.5 * (lo + hi);
            let radius = if leaf {
                s[first..first + count]
                    .iter()
                    .map(|x| (x.p - center).length() + x.r)
                    .fold(0.0f32, f32::max)
            } else {
                self.nodes[first..first + count]
                    .iter()
                    .map(|c| (c.center - center).length() + c.radius)
                    .fold(0.0f32, f32::max)
            };
            let axis = axis.normalize_or_zero();
            // the cone around `axis` holding every child cone (cos of the summed angles)
            let cone_cos = if axis == Vec3::ZERO {
                -1.0
            } else {
                normals
                    .iter()
                    .map(|&(n, c)| {
                        let a = n.dot(axis).clamp(-1.0, 1.0).acos() + c.clamp(-1.0, 1.0).acos();
                        if a >= std::f32::consts::PI {
                            -1.0
                        } else {
                            a.cos()
                        }
                    })
                    .fold(1.0f32, f32::min)
            };
            let thickness = if leaf {
                s[first..first + count]
                    .iter()
                    .map(|x| (x.p - center).dot(axis).abs())
                    .fold(0.0f32, f32::max)
            } else {
                self.nodes[first..first + count]
                    .iter()
                    .map(|c| (c.center - center).dot(axis).abs() + c.thickness.min(c.radius))
                    .fold(0.0f32, f32::max)
            };
            let n = &mut self.nodes[ni];
            n.thickness = thickness;
            n.center = center;
            n.radius = radius;
            n.cone_axis = axis;
            n.cone_cos = cone_cos;
            n.area_sh = area_sh;
        }
    }

    /// Power SH from the surfels' current radiance, bottom-up.
    pub fn update_power(&mut self, s: &[Surfel]) {
        for ni in (0..self.nodes.len()).rev() {
            let (first, count, leaf) = {
                let n = &self.nodes[ni];
                (n.first as usize, n.count as usize, n.leaf)
            };
            let mut p = [Vec3::ZERO; sh::N];
            if leaf {
                for x in &s[first..first + count] {
                    let a = sh::disk_area(x.n, x.area);
                    for k in 0..sh::N {
                        p[k] += x.radiance * a[k];
                    }
                }
            } else {
                for c in &self.nodes[first..first + count] {
                    for (a, b) in p.iter_mut().zip(c.power_sh) {
                        *a += b;
                    }
                }
            }
            self.nodes[ni].power_sh = p;
        }
    }

    pub fn depth(&self) -> u8 {
        self.nodes.iter().map(|n| n.level).max().unwrap_or(0)
    }

    pub fn bytes(&self) -> usize {
        self.nodes.len() * std::mem::size_of::<Node>()
    }
}

/// Which of the six bins (±x, ±y, ±z, the normal's dominant axis) a normal falls in:
/// clusters hold surfels facing within ~55° of one axis, so their normal cones are
/// narrow and the two sides of a thin wall never share a cluster (its SH would ring
/// the lit side's power through to the dark one).
pub fn normal_bin(n: Vec3) -> usize {
    let a = n.abs();
    let axis = if a.x >= a.y && a.x >= a.z {
        0
    } else if a.y >= a.z {
        1
    } else {
        2
    };
    2 * axis + (n[axis] < 0.0) as usize
}

fn empty_node(level: u8) -> Node {
    Node {
        center: Vec3::ZERO,
        radius: 0.0,
        cone_axis: Vec3::ZERO,
        cone_cos: -1.0,
        thickness: f32::INFINITY,
        area_sh: [0.0; sh::N],
        power_sh: [Vec3::ZERO; sh::N],
        first: 0,
        count: 0,
        leaf: true,
        level,
    }
}
