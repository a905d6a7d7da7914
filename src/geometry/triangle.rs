//! Watertight ray/triangle intersection (Woop, Benthin and Wald, JCGT 2013),
//! written from the paper: shear the triangle into ray space and test the
//! three 2D edge functions; exact zeros are re-evaluated in f64 so that rays
//! through shared edges and vertices hit exactly one of the triangles.

use glam::Vec3A;

/// Per-ray data reused for every triangle the ray is tested against.
#[derive(Clone, Copy, Debug)]
pub struct ShearedRay {
    pub org: Vec3A,
    pub(crate) kx: usize,
    pub(crate) ky: usize,
    pub(crate) kz: usize,
    pub(crate) sx: f32,
    pub(crate) sy: f32,
    pub(crate) sz: f32,
}

impl ShearedRay {
    #[inline]
    pub fn new(org: Vec3A, dir: Vec3A) -> Self {
        let a = dir.abs();
        let kz = if a.x > a.y {
            if a.x > a.z { 0 } else { 2 }
        } else if a.y > a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let sz = 1.0 / dir[kz];
        ShearedRay {
            org,
            kx,
            ky,
            kz,
            sx: dir[kx] * sz,
            sy: dir[ky] * sz,
            sz,
        }
    }
}

/// Barycentric hit: `t` along the ray (in units of the ray direction), and the
/// weights of v1 and v2 (v0's weight is 1 − b1 − b2).
#[derive(Clone, Copy, Debug)]
pub struct TriHit {
    pub t: f32,
    pub b1: f32,
    pub b2: f32,
}

#[inline]
pub fn intersect(
    r: &ShearedRay,
    v0: Vec3A,
    v1: Vec3A,
    v2: Vec3A,
    tmin: f32,
    tmax: f32,
) -> Option<TriHit> {
    let a = v0 - r.org;
    let b = v1 - r.org;
    let c = v2 - r.org;
    let (kx, ky, kz) = (r.kx, r.ky, r.kz);
    let ax = a[kx] - r.sx * a[kz];
    let ay = a[ky] - r.sy * a[kz];
    let bx = b[kx] - r.sx * b[kz];
    let by = b[ky] - r.sy * b[kz];
    let cx = c[kx] - r.sx * c[kz];
    let cy = c[ky] - r.sy * c[kz];
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        let (ax, ay, bx, by, cx, cy) = (
            ax as f64, ay as f64, bx as f64, by as f64, cx as f64, cy as f64,
        );
        u = (cx * by - cy * bx) as f32;
        v = (ax * cy - ay * cx) as f32;
        w = (bx * ay - by * ax) as f32;
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let az = r.sz * a[kz];
    let bz = r.sz * b[kz];
    let cz = r.sz * c[kz];
    let tt = u * az + v * bz + w * cz;
    let inv = 1.0 / det;
    let t = tt * inv;
    if !(t > tmin && t < tmax) {
        return None;
    }
    Some(TriHit {
        t,
        b1: v * inv,
        b2: w * inv,
    })
}
