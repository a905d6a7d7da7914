//! Blender's signed Perlin noise (Cycles `kernel/svm/noise.h`, after Open Shading Language):
//! gradient noise over the lookup3 hash of the lattice cell, quintic fade, scaled to about
//! [-1, 1]; repeats every 100000 on each axis (float precision).

use super::hash::{hash_uint, hash_uint2, hash_uint3, hash_uint4};
use glam::{Vec2, Vec3, Vec4};

#[inline]
pub(super) fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

#[inline]
pub(super) fn negate_if(v: f32, c: u32) -> f32 {
    if c != 0 { -v } else { v }
}

#[inline]
fn floorfrac(x: f32) -> (i32, f32) {
    let f = x.floor();
    (f as i32, x - f)
}

#[inline]
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + t * (b - a)
}

fn grad1(h: u32, x: f32) -> f32 {
    let h = h & 15;
    let g = 1.0 + (h & 7) as f32;
    negate_if(g, h & 8) * x
}

fn grad2(h: u32, x: f32, y: f32) -> f32 {
    let h = h & 7;
    let u = if h < 4 { x } else { y };
    let v = 2.0 * if h < 4 { y } else { x };
    negate_if(u, h & 1) + negate_if(v, h & 2)
}

fn grad3(h: u32, x: f32, y: f32, z: f32) -> f32 {
    let h = h & 15;
    let u = if h < 8 { x } else { y };
    let vt = if h == 12 || h == 14 { x } else { z };
    let v = if h < 4 { y } else { vt };
    negate_if(u, h & 1) + negate_if(v, h & 2)
}

fn grad4(h: u32, x: f32, y: f32, z: f32, w: f32) -> f32 {
    let h = h & 31;
    let u = if h < 24 { x } else { y };
    let v = if h < 16 { y } else { z };
    let s = if h < 8 { z } else { w };
    negate_if(u, h & 1) + negate_if(v, h & 2) + negate_if(s, h & 4)
}

fn perlin_1d(x: f32) -> f32 {
    let (xi, fx) = floorfrac(x);
    let u = fade(fx);
    lerp(
        grad1(hash_uint(xi as u32), fx),
        grad1(hash_uint(xi.wrapping_add(1) as u32), fx - 1.0),
        u,
    )
}

fn perlin_2d(x: f32, y: f32) -> f32 {
    let (xi, fx) = floorfrac(x);
    let (yi, fy) = floorfrac(y);
    let (u, v) = (fade(fx), fade(fy));
    let h = |dx: i32, dy: i32| hash_uint2(xi.wrapping_add(dx) as u32, yi.wrapping_add(dy) as u32);
    let v0 = grad2(h(0, 0), fx, fy);
    let v1 = grad2(h(1, 0), fx - 1.0, fy);
    let v2 = grad2(h(0, 1), fx, fy - 1.0);
    let v3 = grad2(h(1, 1), fx - 1.0, fy - 1.0);
    let x1 = 1.0 - u;
    (1.0 - v) * (v0 * x1 + v1 * u) + v * (v2 * x1 + v3 * u)
}

fn perlin_3d(x: f32, y: f32, z: f32) -> f32 {
    let (xi, fx) = floorfrac(x);
    let (yi, fy) = floorfrac(y);
    let (zi, fz) = floorfrac(z);
    let (u, v, w) = (fade(fx), fade(fy), fade(fz));
    let g = |dx: i32, dy: i32, dz: i32| {
        grad3(
            hash_uint3(
                xi.wrapping_add(dx) as u32,
                yi.wrapping_add(dy) as u32,
                zi.wrapping_add(dz) as u32,
            ),
            fx - dx as f32,
            fy - dy as f32,
            fz - dz as f32,
        )
    };
    let (x1, y1, z1) = (1.0 - u, 1.0 - v, 1.0 - w);
    z1 * (y1 * (g(0, 0, 0) * x1 + g(1, 0, 0) * u) + v * (g(0, 1, 0) * x1 + g(1, 1, 0) * u))
        + w * (y1 * (g(0, 0, 1) * x1 + g(1, 0, 1) * u) + v * (g(0, 1, 1) * x1 + g(1, 1, 1) * u))
}

fn perlin_4d(x: f32, y: f32, z: f32, w: f32) -> f32 {
    let (xi, fx) = floorfrac(x);
    let (yi, fy) = floorfrac(y);
    let (zi, fz) = floorfrac(z);
    let (wi, fw) = floorfrac(w);
    let (u, v, t, s) = (fade(fx), fade(fy), fade(fz), fade(fw));
    let g = |dx: i32, dy: i32, dz: i32, dw: i32| {
        grad4(
            hash_uint4(
                xi.wrapping_add(dx) as u32,
                yi.wrapping_add(dy) as u32,
                zi.wrapping_add(dz) as u32,
                wi.wrapping_add(dw) as u32,
            ),
            fx - dx as f32,
            fy - dy as f32,
            fz - dz as f32,
            fw - dw as f32,
        )
    };
    let tri = |dw: i32| {
        let (x1, y1, z1) = (1.0 - u, 1.0 - v, 1.0 - t);
        z1 * (y1 * (g(0, 0, 0, dw) * x1 + g(1, 0, 0, dw) * u)
            + v * (g(0, 1, 0, dw) * x1 + g(1, 1, 0, dw) * u))
            + t * (y1 * (g(0, 0, 1, dw) * x1 + g(1, 0, 1, dw) * u)
                + v * (g(0, 1, 1, dw) * x1 + g(1, 1, 1, dw) * u))
    };
    lerp(tri(0), tri(1), s)
}

/// Cycles' `ensure_finite(fmodf(p, 100000)) + correction`: the remainder is `p` itself
/// below 100000 (fmod is exact), so the library call is made only above.
#[inline]
fn wrap(p: f32) -> f32 {
    if p.abs() < 100_000.0 {
        return p;
    }
    let correction = if p.abs() >= 1_000_000.0 { 0.5 } else { 0.0 };
    p % 100_000.0 + correction
}

/// Signed noise, about [-1, 1], in 1 to 4 dimensions.
pub trait Snoise:
    Copy + std::ops::Mul<f32, Output = Self> + std::ops::Add<Self, Output = Self>
{
    fn snoise(self) -> f32;
}

impl Snoise for f32 {
    fn snoise(self) -> f32 {
        0.25 * perlin_1d(wrap(self))
    }
}

impl Snoise for Vec2 {
    fn snoise(self) -> f32 {
        0.6616 * perlin_2d(wrap(self.x), wrap(self.y))
    }
}

impl Snoise for Vec3 {
    fn snoise(self) -> f32 {
        0.9820 * perlin_3d(wrap(self.x), wrap(self.y), wrap(self.z))
    }
}

impl Snoise for Vec4 {
    fn snoise(self) -> f32 {
        0.8344 * perlin_4d(wrap(self.x), wrap(self.y), wrap(self.z), wrap(self.w))
    }
}

/// Fractal Brownian motion as Blender's Noise Texture (fBM type): octaves 0..=detail with
/// a fractional last one; `normalize` maps to about [0, 1].
pub fn fbm<P: Snoise>(p: P, detail: f32, roughness: f32, lacunarity: f32, normalize: bool) -> f32 {
    let mut fscale = 1.0;
    let mut amp = 1.0;
    let mut maxamp = 0.0;
    let mut sum = 0.0;
    for _ in 0..=(detail as i32) {
        sum += (p * fscale).snoise() * amp;
        maxamp += amp;
        amp *= roughness;
        fscale *= lacunarity;
    }
    let rmd = detail - detail.floor();
    if rmd != 0.0 {
        let t = (p * fscale).snoise();
        let sum2 = sum + t * amp;
        return if normalize {
            lerp(
                0.5 * sum / maxamp + 0.5,
                0.5 * sum2 / (maxamp + amp) + 0.5,
                rmd,
            )
        } else {
            lerp(sum, sum2, rmd)
        };
    }
    if normalize {
        0.5 * sum / maxamp + 0.5
    } else {
        sum
    }
}
