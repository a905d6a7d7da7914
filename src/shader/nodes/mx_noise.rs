//! MaterialX's colour / vector Perlin noise (`noise2d`, `noise3d`, `fractal3d` with color3 or
//! vector3 outputs, after OSL): the float noise's lattice hash (lookup3, as Blender's), but
//! each channel's gradient picked from its own 8 bits of that hash (bits 0–7, 8–15, 16–23),
//! so channel 0 equals the float noise. No coordinate wrap (MaterialX has none).

use super::hash::{hash_uint2, hash_uint3};
use super::perlin::{fade, negate_if};
use glam::Vec3;

/// MaterialX's floor: int(x) − 1 below zero (so −1.0 → −2, fraction 1).
#[inline]
fn floorfrac(x: f32) -> (i32, f32) {
    let i = if x < 0.0 { x as i32 - 1 } else { x as i32 };
    (i, x - i as f32)
}

fn grad2(h: u32, x: f32, y: f32) -> f32 {
    let h = h & 7;
    let (u, v) = if h < 4 { (x, 2.0 * y) } else { (y, 2.0 * x) };
    negate_if(u, h & 1) + negate_if(v, h & 2)
}

fn grad3(h: u32, x: f32, y: f32, z: f32) -> f32 {
    let h = h & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    negate_if(u, h & 1) + negate_if(v, h & 2)
}

#[inline]
fn channels(h: u32) -> [u32; 3] {
    [h & 0xff, (h >> 8) & 0xff, (h >> 16) & 0xff]
}

/// The 2D vector noise at (x, y).
pub fn perlin_vec3_2d(x: f32, y: f32) -> Vec3 {
    let (xi, fx) = floorfrac(x);
    let (yi, fy) = floorfrac(y);
    let (u, v) = (fade(fx), fade(fy));
    let g = |dx: i32, dy: i32| {
        let h = channels(hash_uint2(
            xi.wrapping_add(dx) as u32,
            yi.wrapping_add(dy) as u32,
        ));
        let (px, py) = (fx - dx as f32, fy - dy as f32);
        Vec3::new(
            grad2(h[0], px, py),
            grad2(h[1], px, py),
            grad2(h[2], px, py),
        )
    };
    let s1 = 1.0 - u;
    let r = (1.0 - v) * (g(0, 0) * s1 + g(1, 0) * u) + v * (g(0, 1) * s1 + g(1, 1) * u);
    0.6616 * r
}

/// The 3D vector noise at `p`.
pub fn perlin_vec3_3d(p: Vec3) -> Vec3 {
    let (xi, fx) = floorfrac(p.x);
    let (yi, fy) = floorfrac(p.y);
    let (zi, fz) = floorfrac(p.z);
    let (u, v, w) = (fade(fx), fade(fy), fade(fz));
    let g = |dx: i32, dy: i32, dz: i32| {
        let h = channels(hash_uint3(
            xi.wrapping_add(dx) as u32,
            yi.wrapping_add(dy) as u32,
            zi.wrapping_add(dz) as u32,
        ));
        let (px, py, pz) = (fx - dx as f32, fy - dy as f32, fz - dz as f32);
        Vec3::new(
            grad3(h[0], px, py, pz),
            grad3(h[1], px, py, pz),
            grad3(h[2], px, py, pz),
        )
    };
    let (s1, t1, r1) = (1.0 - u, 1.0 - v, 1.0 - w);
    let r = r1 * (t1 * (g(0, 0, 0) * s1 + g(1, 0, 0) * u) + v * (g(0, 1, 0) * s1 + g(1, 1, 0) * u))
        + w * (t1 * (g(0, 0, 1) * s1 + g(1, 0, 1) * u) + v * (g(0, 1, 1) * s1 + g(1, 1, 1) * u));
    0.982 * r
}

/// `fractal3d`: `octaves` octaves of the 3D vector noise, frequency × `lacunarity` and
/// amplitude × `diminish` per octave.
pub fn fractal_vec3(mut p: Vec3, octaves: u32, lacunarity: f32, diminish: f32) -> Vec3 {
    let mut sum = Vec3::ZERO;
    let mut amp = 1.0;
    for _ in 0..octaves {
        sum += amp * perlin_vec3_3d(p);
        amp *= diminish;
        p *= lacunarity;
    }
    sum
}
