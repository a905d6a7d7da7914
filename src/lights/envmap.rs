//! Lat-long (equirectangular) environment maps, importance-sampled by
//! luminance × sin θ. Orientation as Cycles' Environment Texture: with Z up,
//! the image centre looks along +X, u grows toward −Y (φ = atan2(y, x) =
//! π (1 − 2u)), the top row is straight up (θ = π · row / H).

use crate::Rgb;
use crate::sampling::Distribution2D;
use crate::texture::Texture;
use glam::{Mat3, Vec2, Vec3};
use std::f32::consts::PI;
use std::sync::Arc;

#[derive(Debug)]
pub struct EnvMap {
    pub texture: Arc<Texture>,
    /// Environment → world rotation.
    pub to_world: Mat3,
    dist: Distribution2D,
    /// Mean radiance over the sphere (for light selection by power).
    pub mean: Rgb,
}

impl EnvMap {
    pub fn new(texture: Arc<Texture>, to_world: Mat3) -> EnvMap {
        let (w, h) = (texture.width, texture.height);
        let mut weights = Vec::with_capacity(w * h);
        let mut mean = Rgb::ZERO;
        let mut wsum = 0.0f32;
        for y in 0..h {
            let sin = (PI * (y as f32 + 0.5) / h as f32).sin();
            for x in 0..w {
                let c = texture.texel(x, y);
                let lum: f32 = 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
                weights.push(lum.max(0.0) * sin);
                mean += c * sin;
                wsum += sin;
            }
        }
        EnvMap {
            dist: Distribution2D::new(&weights, w, h),
            mean: mean / wsum.max(1e-12),
            texture,
            to_world,
        }
    }

    /// Estimated seconds of [`Self::new`] for `texture`: its first rows timed (weights and
    /// their distribution, as `new` does), scaled to all of them. For the time budget's check
    /// of huge maps before their table is built.
    pub fn probe_secs(texture: &Texture) -> f64 {
        let (w, h) = (texture.width, texture.height);
        // 1/32 of the rows (at least 16): enough that the probe's vectors leave the caches
        let rows = (h / 32).max(16).min(h).max(1);
        let t = std::time::Instant::now();
        let mut weights = Vec::with_capacity(w * rows);
        for y in 0..rows.min(h) {
            let sin = (PI * (y as f32 + 0.5) / h as f32).sin();
            for x in 0..w {
                let c = texture.texel(x, y);
                weights.push((0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z).max(0.0) * sin);
            }
        }
        drop(Distribution2D::new(&weights, w, rows.min(h)));
        // × 1.2: the full table's allocations (page faults, 16 B per texel) cost a little more
        1.2 * t.elapsed().as_secs_f64() * h as f64 / rows as f64
    }

    /// (u, row-v from the top) of a world direction.
    fn uv_of(&self, d_world: Vec3) -> Vec2 {
        let d = self.to_world.transpose() * d_world;
        let phi = d.y.atan2(d.x);
        let mut u = 0.5 - phi / (2.0 * PI);
        if u < 0.0 {
            u += 1.0;
        }
        if u >= 1.0 {
            u -= 1.0;
        }
        let v = d.z.clamp(-1.0, 1.0).acos() / PI;
        Vec2::new(u, v)
    }

    fn dir_of(&self, uv: Vec2) -> (Vec3, f32) {
        let theta = PI * uv.y;
        let phi = PI * (1.0 - 2.0 * uv.x);
        let s = theta.sin();
        (
            self.to_world * Vec3::new(s * phi.cos(), s * phi.sin(), theta.cos()),
            s,
        )
    }

    /// Radiance arriving from world direction `d` (toward the environment).
    pub fn eval(&self, d: Vec3) -> Rgb {
        let uv = self.uv_of(d);
        self.texture.eval(Vec2::new(uv.x, 1.0 - uv.y))
    }

    /// A direction toward the environment and its solid-angle density.
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        let (uv, pdf_uv) = self.dist.sample(u)?;
        let (d, s) = self.dir_of(uv);
        if s <= 0.0 || pdf_uv <= 0.0 {
            return None;
        }
        Some((d, pdf_uv / (2.0 * PI * PI * s)))
    }

    pub fn pdf(&self, d: Vec3) -> f32 {
        let uv = self.uv_of(d);
        let s = (PI * uv.y).sin();
        if s <= 0.0 {
            return 0.0;
        }
        self.dist.pdf(uv) / (2.0 * PI * PI * s)
    }
}
