//! The film: per-pixel accumulation over the crop window, AOVs, and a splat
//! buffer for methods whose samples land on other pixels.
//!
//! Normalisation (written down once): a pixel's value is
//!   Σ samples / n_samples(pixel)  +  splat_scale · Σ splats(pixel)
//! where per-pixel methods add samples (one per camera sample) and splatting
//! methods (light tracing, BDPT's t = 1, MLT) add splats and set
//! `splat_scale` (for light tracing, W·H / N_light_paths times the splat's
//! own W_e-weighted value; crops keep full-frame normalisation because W, H
//! are the full frame's). Accumulators are f64 and summed in a fixed order,
//! so results do not depend on the thread count.

pub mod hdr;
pub mod output;
pub mod tile;

pub use tile::{Tile, TileBuffer};

use crate::Rgb;
use glam::Vec3;

/// A window of the full frame, in pixels, y from the top.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x: u32,
    pub y: u32,
    pub w: u32,
    pub h: u32,
}

impl Rect {
    pub fn area(&self) -> usize {
        self.w as usize * self.h as usize
    }
}

/// One camera sample's contribution to its pixel.
#[derive(Clone, Copy, Debug, Default)]
pub struct PixelSample {
    pub radiance: Rgb,
    pub albedo: Vec3,
    pub normal: Vec3,
    /// Distance along the camera ray to the first hit (None: the ray escaped).
    pub depth: Option<f32>,
}

pub struct Film {
    pub full_width: u32,
    pub full_height: u32,
    pub crop: Rect,
    sum: Vec<[f64; 3]>,
    count: Vec<u32>,
    albedo: Vec<[f64; 3]>,
    normal: Vec<[f64; 3]>,
    depth: Vec<f64>,
    depth_count: Vec<u32>,
    splat: Vec<[f64; 3]>,
    pub splat_scale: f64,
    /// Light paths per pixel traced by a splat-only method (light tracing).
    pub splat_spp: u32,
    /// Method-specific AOVs (name, channels, crop-sized data), written after
    /// the standard ones (e.g. irradiance caching's debug passes).
    pub extra_aovs: Vec<(String, usize, Vec<f32>)>,
}

impl Film {
    pub fn new(full_width: u32, full_height: u32, crop: Rect) -> Film {
        let n = crop.area();
        Film {
            full_width,
            full_height,
            crop,
            sum: vec![[0.0; 3]; n],
            count: vec![0; n],
            albedo: vec![[0.0; 3]; n],
            normal: vec![[0.0; 3]; n],
            depth: vec![0.0; n],
            depth_count: vec![0; n],
            splat: Vec::new(),
            splat_scale: 0.0,
            splat_spp: 0,
            extra_aovs: Vec::new(),
        }
    }

    pub fn bytes(&self) -> usize {
        self.sum.len() * (24 * 3 + 4 + 8 + 4) + self.splat.len() * 24
    }

    /// Add a finished tile's samples (film += tile).
    pub fn merge(&mut self, t: &TileBuffer) {
        for ty in 0..t.tile.h {
            for tx in 0..t.tile.w {
                let src = (ty * t.tile.w + tx) as usize;
                let dst = self.index(t.tile.x + tx, t.tile.y + ty);
                for c in 0..3 {
                    self.sum[dst][c] += t.sum[src][c];
                    self.albedo[dst][c] += t.albedo[src][c];
                    self.normal[dst][c] += t.normal[src][c];
                }
                self.count[dst] += t.count[src];
                self.depth[dst] += t.depth[src];
                self.depth_count[dst] += t.depth_count[src];
            }
        }
        self.add_splat_list(&t.splats);
    }

    /// Add splats (crop pixel index, value) in the given order.
    pub fn add_splat_list(&mut self, splats: &[(u32, [f32; 3])]) {
        if splats.is_empty() {
            return;
        }
        if self.splat.is_empty() {
            self.splat = vec![[0.0; 3]; self.crop.area()];
        }
        for (i, v) in splats {
            let d = &mut self.splat[*i as usize];
            for c in 0..3 {
                d[c] += v[c] as f64;
            }
        }
    }

    /// Crop pixel index of a full-frame film position, if inside the crop.
    pub fn crop_index(&self, film: glam::Vec2) -> Option<u32> {
        if !(film.x >= 0.0 && film.y >= 0.0) {
            return None;
        }
        let (x, y) = (film.x as u32, film.y as u32);
        if x < self.crop.x
            || y < self.crop.y
            || x >= self.crop.x + self.crop.w
            || y >= self.crop.y + self.crop.h
        {
            return None;
        }
        Some((y - self.crop.y) * self.crop.w + (x - self.crop.x))
    }

    /// Camera samples taken over the whole crop.
    pub fn total_samples(&self) -> u64 {
        self.count.iter().map(|&c| c as u64).sum()
    }

    /// Index of crop-relative pixel (x, y).
    #[inline]
    fn index(&self, x: u32, y: u32) -> usize {
        (y * self.crop.w + x) as usize
    }

    /// Add a buffer of splats covering the crop (Σ in the caller's fixed order).
    pub fn add_splats(&mut self, splats: &[[f64; 3]]) {
        if self.splat.is_empty() {
            self.splat = vec![[0.0; 3]; self.crop.area()];
        }
        for (d, s) in self.splat.iter_mut().zip(splats) {
            for c in 0..3 {
                d[c] += s[c];
            }
        }
    }

    /// Samples per pixel completed everywhere (the minimum over pixels).
    pub fn min_samples(&self) -> u32 {
        self.count.iter().copied().min().unwrap_or(0)
    }

    pub fn max_samples(&self) -> u32 {
        self.count.iter().copied().max().unwrap_or(0)
    }

    #[inline]
    pub fn pixel(&self, i: usize, extra: Option<([f64; 3], u32)>) -> [f32; 4] {
        let (mut s, mut n) = (self.sum[i], self.count[i]);
        if let Some((es, en)) = extra {
            for c in 0..3 {
                s[c] += es[c];
            }
            n += en;
        }
        let mut out = [0.0f32, 0.0, 0.0, 1.0];
        for c in 0..3 {
            let mut v = if n > 0 { s[c] / n as f64 } else { 0.0 };
            if !self.splat.is_empty() {
                v += self.splat_scale * self.splat[i][c];
            }
            out[c] = if v.is_finite() { v as f32 } else { 0.0 };
        }
        out
    }

    /// RGBA, rows top first, crop-sized.
    pub fn rgba(&self) -> Vec<f32> {
        (0..self.sum.len())
            .flat_map(|i| self.pixel(i, None))
            .collect()
    }

    /// The crop-relative rectangle `r` as RGBA, optionally with a tile's
    /// not-yet-merged samples on top.
    pub fn rgba_rect(&self, r: Rect, pending: Option<&TileBuffer>) -> Vec<f32> {
        let mut out = Vec::with_capacity(r.area() * 4);
        for y in 0..r.h {
            for x in 0..r.w {
                let i = self.index(r.x + x, r.y + y);
                let extra = pending.map(|t| {
                    let j = ((y + r.y - t.tile.y) * t.tile.w + (x + r.x - t.tile.x)) as usize;
                    (t.sum[j], t.count[j])
                });
                out.extend_from_slice(&self.pixel(i, extra));
            }
        }
        out
    }

    fn mean3(&self, v: &[[f64; 3]], counts: &[u32]) -> Vec<f32> {
        v.iter()
            .zip(counts)
            .flat_map(|(s, &n)| {
                let k = if n > 0 { 1.0 / n as f64 } else { 0.0 };
                s.map(|x| (x * k) as f32)
            })
            .collect()
    }

    /// Mean albedo of first hits (0 where rays escaped), 3 channels.
    pub fn albedo_aov(&self) -> Vec<f32> {
        self.mean3(&self.albedo, &self.count)
    }

    /// Mean world-space shading normal of first hits, 3 channels.
    pub fn normal_aov(&self) -> Vec<f32> {
        self.mean3(&self.normal, &self.count)
    }

    /// Mean distance to the first hit over samples that hit (0 if none did).
    pub fn depth_aov(&self) -> Vec<f32> {
        self.depth
            .iter()
            .zip(&self.depth_count)
            .map(|(&d, &n)| if n > 0 { (d / n as f64) as f32 } else { 0.0 })
            .collect()
    }
}

/// A contribution landing on a film position (full-frame pixels, y from the top).
#[derive(Clone, Copy, Debug)]
pub struct Splat {
    pub film: glam::Vec2,
    pub value: Rgb,
}
