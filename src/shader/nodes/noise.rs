//! Noise Texture (fBM type, Blender's default): distortion, fractal Perlin noise, and the
//! colour output from two more noises at fixed seed offsets (Cycles `noisetex.h`).

use super::hash::{float_to_float, float2_to_float};
use super::perlin::{Snoise, fbm};
use glam::{Vec2, Vec3, Vec4};

pub struct NoiseParams {
    pub detail: f32,
    pub roughness: f32,
    pub lacunarity: f32,
    pub distortion: f32,
    pub normalize: bool,
}

fn offset1(seed: f32) -> f32 {
    OFFSETS.get_or_init(offsets).0[seed as usize]
}

/// Cycles' `random_float_offset(seed, i)` = 100 + 100 · hash(seed, i), for the seeds and
/// axes the Noise Texture uses (0–5, 0–3), hashed once instead of per evaluation.
fn offset(seed: f32, i: f32) -> f32 {
    OFFSETS.get_or_init(offsets).1[seed as usize][i as usize]
}

/// (1D offsets, nD offsets) for seeds 0–5.
type Offsets = ([f32; 6], [[f32; 4]; 6]);
static OFFSETS: std::sync::OnceLock<Offsets> = std::sync::OnceLock::new();

fn offsets() -> Offsets {
    let one = std::array::from_fn(|s| 100.0 + float_to_float(s as f32) * 100.0);
    let n = std::array::from_fn(|s| {
        std::array::from_fn(|i| 100.0 + float2_to_float(s as f32, i as f32) * 100.0)
    });
    (one, n)
}

fn value<P: Snoise>(p: P, n: &NoiseParams) -> f32 {
    fbm(p, n.detail, n.roughness, n.lacunarity, n.normalize)
}

/// (fac, colour) in `dims` dimensions (1 uses `w`, 4 uses (p, w)); `color` says whether the
/// colour output is used (two more fBM evaluations).
pub fn noise_texture(dims: u8, p: Vec3, w: f32, n: &NoiseParams, color: bool) -> (f32, Vec3) {
    let d = n.distortion;
    match dims {
        1 => {
            let mut q = w;
            if d != 0.0 {
                q += (q + offset1(0.0)).snoise() * d;
            }
            let v = value(q, n);
            let c =
                color.then(|| Vec3::new(v, value(q + offset1(1.0), n), value(q + offset1(2.0), n)));
            (v, c.unwrap_or(Vec3::splat(v)))
        }
        2 => {
            let o = |s: f32| Vec2::new(offset(s, 0.0), offset(s, 1.0));
            let mut q = p.truncate();
            if d != 0.0 {
                q += Vec2::new((q + o(0.0)).snoise() * d, (q + o(1.0)).snoise() * d);
            }
            let v = value(q, n);
            let c = color.then(|| Vec3::new(v, value(q + o(2.0), n), value(q + o(3.0), n)));
            (v, c.unwrap_or(Vec3::splat(v)))
        }
        4 => {
            let o = |s: f32| {
                Vec4::new(
                    offset(s, 0.0),
                    offset(s, 1.0),
                    offset(s, 2.0),
                    offset(s, 3.0),
                )
            };
            let mut q = p.extend(w);
            if d != 0.0 {
                q += Vec4::new(
                    (q + o(0.0)).snoise(),
                    (q + o(1.0)).snoise(),
                    (q + o(2.0)).snoise(),
                    (q + o(3.0)).snoise(),
                ) * d;
            }
            let v = value(q, n);
            let c = color.then(|| Vec3::new(v, value(q + o(4.0), n), value(q + o(5.0), n)));
            (v, c.unwrap_or(Vec3::splat(v)))
        }
        _ => {
            let o = |s: f32| Vec3::new(offset(s, 0.0), offset(s, 1.0), offset(s, 2.0));
            let mut q = p;
            if d != 0.0 {
                q += Vec3::new(
                    (q + o(0.0)).snoise(),
                    (q + o(1.0)).snoise(),
                    (q + o(2.0)).snoise(),
                ) * d;
            }
            let v = value(q, n);
            let c = color.then(|| Vec3::new(v, value(q + o(3.0), n), value(q + o(4.0), n)));
            (v, c.unwrap_or(Vec3::splat(v)))
        }
    }
}
