//! Four triangles tested against one ray at once: the watertight test of
//! `triangle.rs`, lane by lane with the same operations in the same order, so
//! every lane gives exactly the scalar result. Vertices are stored by
//! (vertex, axis, lane), so the ray's axis permutation is a choice of rows,
//! not a shuffle. A lane with an exact zero edge function is handed to the
//! scalar test (its f64 re-evaluation decides shared edges and vertices).

use super::simd4::F4;
use super::triangle::{ShearedRay, TriHit, intersect};
use glam::Vec3A;

/// Four triangles' vertices: `v[vertex][axis][lane]`. Unused lanes hold NaN.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(16))]
pub struct TriPacket {
    pub v: [[[f32; 4]; 3]; 3],
}

impl TriPacket {
    pub const EMPTY: TriPacket = TriPacket {
        v: [[[f32::NAN; 4]; 3]; 3],
    };

    pub fn set(&mut self, lane: usize, tri: [Vec3A; 3]) {
        for (vert, p) in tri.iter().enumerate() {
            for axis in 0..3 {
                self.v[vert][axis][lane] = p[axis];
            }
        }
    }

    #[inline(always)]
    pub fn vertex(&self, vert: usize, lane: usize) -> Vec3A {
        let v = &self.v[vert];
        Vec3A::new(v[0][lane], v[1][lane], v[2][lane])
    }
}

/// A sheared ray with its per-ray lane constants.
pub struct PacketRay {
    pub sr: ShearedRay,
    ox: F4,
    oy: F4,
    oz: F4,
    sx: F4,
    sy: F4,
    sz: F4,
}

impl PacketRay {
    #[inline(always)]
    pub fn new(org: Vec3A, dir: Vec3A) -> PacketRay {
        let sr = ShearedRay::new(org, dir);
        PacketRay {
            ox: F4::splat(org[sr.kx]),
            oy: F4::splat(org[sr.ky]),
            oz: F4::splat(org[sr.kz]),
            sx: F4::splat(sr.sx),
            sy: F4::splat(sr.sy),
            sz: F4::splat(sr.sz),
            sr,
        }
    }
}

/// Hits of one packet: lanes in `mask`, with their t and barycentrics
/// (written in place by [`intersect4`]: no copies of it per packet).
#[derive(Default)]
pub struct PacketHits {
    pub mask: u32,
    pub t: [f32; 4],
    pub b1: [f32; 4],
    pub b2: [f32; 4],
}

impl PacketHits {
    #[inline(always)]
    pub fn lane(&self, i: usize) -> TriHit {
        TriHit {
            t: self.t[i],
            b1: self.b1[i],
            b2: self.b2[i],
        }
    }
}

/// Test the `active` lanes (bit i = lane i) with t in (tmin, tmax), into `h`.
#[inline(always)]
pub fn intersect4(
    r: &PacketRay,
    p: &TriPacket,
    active: u32,
    tmin: f32,
    tmax: f32,
    h: &mut PacketHits,
) {
    let (kx, ky, kz) = (r.sr.kx, r.sr.ky, r.sr.kz);
    let rel = |vert: usize| {
        let v = &p.v[vert];
        let x = F4::load(&v[kx]) - r.ox;
        let y = F4::load(&v[ky]) - r.oy;
        let z = F4::load(&v[kz]) - r.oz;
        (x - r.sx * z, y - r.sy * z, z)
    };
    let (ax, ay, az) = rel(0);
    let (bx, by, bz) = rel(1);
    let (cx, cy, cz) = rel(2);
    let u = cx * by - cy * bx;
    let v = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    let zero = F4::splat(0.0);
    let exact_zero = u.eq(zero).or(v.eq(zero)).or(w.eq(zero)).bits() & active;
    // some edge function < 0 and some > 0 (a NaN one makes t NaN, rejected
    // below either way)
    let mixed = u.min(v).min(w).lt(zero).and(u.max(v).max(w).gt(zero));
    let det = u + v + w;
    let tt = u * (r.sz * az) + v * (r.sz * bz) + w * (r.sz * cz);
    let inv = F4::splat(1.0) / det;
    let t = tt * inv;
    let inside = t.gt(F4::splat(tmin)).and(t.lt(F4::splat(tmax)));
    let ok = inside.and_not(mixed).and_not(det.eq(zero));
    h.mask = ok.bits() & active & !exact_zero;
    t.store(&mut h.t);
    (v * inv).store(&mut h.b1);
    (w * inv).store(&mut h.b2);
    let mut z = exact_zero;
    while z != 0 {
        let i = z.trailing_zeros() as usize & 3;
        z &= z - 1;
        let tri = [p.vertex(0, i), p.vertex(1, i), p.vertex(2, i)];
        if let Some(s) = intersect(&r.sr, tri[0], tri[1], tri[2], tmin, tmax) {
            h.mask |= 1 << i;
            h.t[i] = s.t;
            h.b1[i] = s.b1;
            h.b2[i] = s.b2;
        }
    }
}
