//! The hashes Blender's procedural textures are built on (Jenkins lookup3 over float bits,
//! PCG over integer cells), so that the same coordinates give the same values as Cycles.

use glam::{IVec3, Vec3};

#[inline]
fn rot(x: u32, k: u32) -> u32 {
    x.rotate_left(k)
}

#[inline]
fn finalize(mut a: u32, mut b: u32, mut c: u32) -> u32 {
    c ^= b;
    c = c.wrapping_sub(rot(b, 14));
    a ^= c;
    a = a.wrapping_sub(rot(c, 11));
    b ^= a;
    b = b.wrapping_sub(rot(a, 25));
    c ^= b;
    c = c.wrapping_sub(rot(b, 16));
    a ^= c;
    a = a.wrapping_sub(rot(c, 4));
    b ^= a;
    b = b.wrapping_sub(rot(a, 14));
    c ^= b;
    c.wrapping_sub(rot(b, 24))
}

#[inline]
fn mix(mut a: u32, mut b: u32, mut c: u32) -> (u32, u32, u32) {
    a = a.wrapping_sub(c);
    a ^= rot(c, 4);
    c = c.wrapping_add(b);
    b = b.wrapping_sub(a);
    b ^= rot(a, 6);
    a = a.wrapping_add(c);
    c = c.wrapping_sub(b);
    c ^= rot(b, 8);
    b = b.wrapping_add(a);
    a = a.wrapping_sub(c);
    a ^= rot(c, 16);
    c = c.wrapping_add(b);
    b = b.wrapping_sub(a);
    b ^= rot(a, 19);
    a = a.wrapping_add(c);
    c = c.wrapping_sub(b);
    c ^= rot(b, 4);
    b = b.wrapping_add(a);
    (a, b, c)
}

const SEED: u32 = 0xdead_beef;

#[inline]
pub fn hash_uint(kx: u32) -> u32 {
    let s = SEED.wrapping_add((1 << 2) + 13);
    finalize(s.wrapping_add(kx), s, s)
}

#[inline]
pub fn hash_uint2(kx: u32, ky: u32) -> u32 {
    let s = SEED.wrapping_add((2 << 2) + 13);
    finalize(s.wrapping_add(kx), s.wrapping_add(ky), s)
}

#[inline]
pub fn hash_uint3(kx: u32, ky: u32, kz: u32) -> u32 {
    let s = SEED.wrapping_add((3 << 2) + 13);
    finalize(s.wrapping_add(kx), s.wrapping_add(ky), s.wrapping_add(kz))
}

#[inline]
pub fn hash_uint4(kx: u32, ky: u32, kz: u32, kw: u32) -> u32 {
    let s = SEED.wrapping_add((4 << 2) + 13);
    let (a, b, c) = mix(s.wrapping_add(kx), s.wrapping_add(ky), s.wrapping_add(kz));
    finalize(a.wrapping_add(kw), b, c)
}

/// [0, 2³²) → [0, 1] as Cycles' `uint_to_float_incl`.
#[inline]
fn to_unit(h: u32) -> f32 {
    h as f32 * (1.0 / u32::MAX as f32)
}

#[inline]
pub fn float_to_float(k: f32) -> f32 {
    to_unit(hash_uint(k.to_bits()))
}

#[inline]
pub fn float2_to_float(x: f32, y: f32) -> f32 {
    to_unit(hash_uint2(x.to_bits(), y.to_bits()))
}

#[inline]
pub fn float3_to_float(k: Vec3) -> f32 {
    to_unit(hash_uint3(k.x.to_bits(), k.y.to_bits(), k.z.to_bits()))
}

#[inline]
pub fn float4_to_float(x: f32, y: f32, z: f32, w: f32) -> f32 {
    to_unit(hash_uint4(
        x.to_bits(),
        y.to_bits(),
        z.to_bits(),
        w.to_bits(),
    ))
}

/// Cycles' `hash_float3_to_float3`.
#[inline]
pub fn float3_to_float3(k: Vec3) -> Vec3 {
    Vec3::new(
        float3_to_float(k),
        float4_to_float(k.x, k.y, k.z, 1.0),
        float4_to_float(k.x, k.y, k.z, 2.0),
    )
}

/// PCG 3D over signed integers (JCGT 2020), as Cycles' `hash_int3_to_float3`.
#[inline]
pub fn int3_to_float3(k: IVec3) -> Vec3 {
    let m = 1_664_525i32;
    let mut v = [k.x, k.y, k.z].map(|c| c.wrapping_mul(m).wrapping_add(1_013_904_223));
    let step = |v: &mut [i32; 3]| {
        v[0] = v[0].wrapping_add(v[1].wrapping_mul(v[2]));
        v[1] = v[1].wrapping_add(v[2].wrapping_mul(v[0]));
        v[2] = v[2].wrapping_add(v[0].wrapping_mul(v[1]));
    };
    step(&mut v);
    for c in v.iter_mut() {
        *c ^= *c >> 16;
    }
    step(&mut v);
    let s = 1.0 / 0x7FFF_FFFFu32 as f32;
    Vec3::new(
        (v[0] & 0x7FFF_FFFF) as f32 * s,
        (v[1] & 0x7FFF_FFFF) as f32 * s,
        (v[2] & 0x7FFF_FFFF) as f32 * s,
    )
}

/// PCG 2D over signed integers, as Cycles' `hash_int2_to_float2`.
#[inline]
pub fn int2_to_float2(x: i32, y: i32) -> glam::Vec2 {
    let m = 1_664_525i32;
    let mut v = [x, y].map(|c| c.wrapping_mul(m).wrapping_add(1_013_904_223));
    v[0] = v[0].wrapping_add(v[1].wrapping_mul(m));
    v[1] = v[1].wrapping_add(v[0].wrapping_mul(m));
    for c in v.iter_mut() {
        *c ^= *c >> 16;
    }
    v[0] = v[0].wrapping_add(v[1].wrapping_mul(m));
    v[1] = v[1].wrapping_add(v[0].wrapping_mul(m));
    let s = 1.0 / 0x7FFF_FFFFu32 as f32;
    glam::Vec2::new(
        (v[0] & 0x7FFF_FFFF) as f32 * s,
        (v[1] & 0x7FFF_FFFF) as f32 * s,
    )
}
