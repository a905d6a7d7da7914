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

pub mod filter;
pub mod hdr;
pub mod output;
pub mod passes;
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
    /// How much of the sample is see-through (alpha = 1 − mean transparency): a camera ray
    /// that escaped on a transparent film, or that found a holdout object. 0 = opaque.
    pub transparency: f32,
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
    /// Sum of the samples' transparency (alpha).
    transparency: Vec<f64>,
    splat: Vec<[f64; 3]>,
    pub splat_scale: f64,
    /// Light paths per pixel traced by a splat-only method (light tracing).
    pub splat_spp: u32,
    /// The final image when a method composites it from its own buffers (the shadow
    /// catcher's matte and shadow): what [`Film::rgba`] returns.
    pub final_rgba: Option<Vec<f32>>,
    /// The error estimate's half buffers (see [`Film::error_estimate`]):
    /// per-pixel samples with even index in `[0]`, odd in `[1]`.
    half_sum: [Vec<[f64; 3]>; 2],
    half_count: [Vec<u32>; 2],
    /// Splats split the same way (by camera-sample or light-path index
    /// parity); empty when the method's splats are not split (then both
    /// halves share the whole splat buffer).
    half_splat: [Vec<[f64; 3]>; 2],
    /// Light paths behind each splat half (their splat scale is
    /// `splat_scale · (N₀ + N₁) / N_h`).
    pub half_paths: [u64; 2],
    /// (seconds since the render started, spp, estimated rel_mse) after each pass.
    pub error_curve: Vec<(f64, u32, Option<f64>)>,
    /// Method-specific AOVs (name, channels, crop-sized data), written after
    /// the standard ones (e.g. irradiance caching's debug passes).
    pub extra_aovs: Vec<(String, usize, Vec<f32>)>,
    /// The light passes (see [`Film::set_passes`]).
    pub passes: passes::PassBuffer,
    pub pass_layout: passes::PassLayout,
}

impl Film {
    /// Bytes a film of `pixels` pixels (the crop) holds with `passes` light passes, and the
    /// image and AOVs a render returns from it: the accumulation buffers (sums, counts,
    /// albedo, normal, depth, transparency, the halves and their splats: 224 B), the RGBA
    /// result (16 B), the four AOVs (40 B) and 3 × 8 B per pass and its AOV (12 B).
    pub fn estimate_bytes(pixels: u64, passes: u64) -> u64 {
        pixels.saturating_mul(224 + 16 + 40 + passes * (24 + 12))
    }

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
            transparency: vec![0.0; n],
            splat: Vec::new(),
            splat_scale: 0.0,
            splat_spp: 0,
            final_rgba: None,
            half_sum: [vec![[0.0; 3]; n], vec![[0.0; 3]; n]],
            half_count: [vec![0; n], vec![0; n]],
            half_splat: [Vec::new(), Vec::new()],
            half_paths: [0, 0],
            error_curve: Vec::new(),
            extra_aovs: Vec::new(),
            passes: passes::PassBuffer::default(),
            pass_layout: passes::PassLayout::default(),
        }
    }

    /// Sum light passes (names, the colour each is divided by, the colour passes' names).
    pub fn set_passes(&mut self, layout: passes::PassLayout) {
        self.passes = passes::PassBuffer::new(layout.names.len(), self.crop.area());
        self.pass_layout = layout;
    }

    /// The light passes as AOVs (empty without passes).
    pub fn pass_aovs(&self) -> Vec<(String, usize, Vec<f32>)> {
        self.passes
            .aovs(&self.pass_layout, &self.count, self.splat_scale)
    }

    pub fn bytes(&self) -> usize {
        self.sum.len() * (24 * 5 + 4 * 3 + 8 + 4 + 8)
            + (self.splat.len() + self.half_splat[0].len() + self.half_splat[1].len()) * 24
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
                for h in 0..2 {
                    for c in 0..3 {
                        self.half_sum[h][dst][c] += t.half_sum[h][src][c];
                    }
                    self.half_count[h][dst] += t.half_count[h][src];
                }
                self.depth[dst] += t.depth[src];
                self.depth_count[dst] += t.depth_count[src];
                self.transparency[dst] += t.transparency[src];
                if self.passes.k > 0 && t.passes.k == self.passes.k {
                    self.passes.merge_pixel(dst, &t.passes, src);
                }
            }
        }
        self.add_splat_list(&t.splats);
        self.add_half_splats(&t.splats, |k| t.splat_half[k]);
        let k = self.passes.k;
        if k > 0 && t.splat_passes.len() == k * t.splats.len() {
            for (j, (i, _)) in t.splats.iter().enumerate() {
                self.passes
                    .add_splat(*i as usize, &t.splat_passes[j * k..(j + 1) * k]);
            }
        }
    }

    /// Add splats to the error estimate's halves: entry `k` goes to half `half(k)` (0 or 1).
    pub fn add_half_splats(&mut self, splats: &[(u32, [f32; 3])], half: impl Fn(usize) -> u8) {
        if splats.is_empty() {
            return;
        }
        for h in 0..2 {
            if self.half_splat[h].is_empty() {
                self.half_splat[h] = vec![[0.0; 3]; self.crop.area()];
            }
        }
        for (k, (i, v)) in splats.iter().enumerate() {
            let d = &mut self.half_splat[(half(k) & 1) as usize][*i as usize];
            for c in 0..3 {
                d[c] += v[c] as f64;
            }
        }
    }

    /// Per-pixel samples taken over the crop in each half.
    pub fn half_samples(&self) -> [u64; 2] {
        [0, 1].map(|h| self.half_count[h].iter().map(|&c| c as u64).sum())
    }

    /// The estimated variance of each pixel's value, per channel, without a reference:
    /// the two halves A, B are independent renders, so E[(I − ref)²] ≈ (A − B)² · n_A n_B / n²
    /// (= (A − B)²/4 for equal halves). Sees variance only, never bias. Calls `f(pixel,
    /// [var; 3])` for every pixel where both halves hold samples; returns whether any did.
    fn for_each_pixel_variance(&self, mut f: impl FnMut(usize, [f64; 3])) -> bool {
        let split = !self.half_splat[0].is_empty();
        let np = self.half_paths[0] + self.half_paths[1];
        let path_w = if split && np > 0 {
            self.half_paths[0] as f64 * self.half_paths[1] as f64 / (np as f64 * np as f64)
        } else {
            0.0
        };
        let half_scale = |h: usize| {
            if self.half_paths[h] > 0 {
                self.splat_scale * np as f64 / self.half_paths[h] as f64
            } else {
                0.0
            }
        };
        let scale = [half_scale(0), half_scale(1)];
        let mut any = false;
        for i in 0..self.sum.len() {
            let (na, nb, n) = (self.half_count[0][i], self.half_count[1][i], self.count[i]);
            let w = if n > 0 {
                na as f64 * nb as f64 / (n as f64 * n as f64)
            } else {
                path_w
            };
            if w <= 0.0 {
                continue;
            }
            any = true;
            let mut var = [0.0f64; 3];
            for (c, v) in var.iter_mut().enumerate() {
                let mut ab = [0.0f64; 2];
                for (h, v) in ab.iter_mut().enumerate() {
                    let k = self.half_count[h][i];
                    if k > 0 {
                        *v = self.half_sum[h][i][c] / k as f64;
                    }
                    if split {
                        *v += scale[h] * self.half_splat[h][i][c];
                    }
                    // unsplit splats are shared by both halves: they cancel in A − B
                }
                let d = ab[0] - ab[1];
                *v = w * d * d;
            }
            f(i, var);
        }
        any
    }

    /// The estimated rel_mse of the image, without a reference: each pixel's estimated
    /// variance v ([`Film::variance_aov`]) over ref² + 0.01, averaged over pixels and
    /// channels as in `metrics::error_metrics`. ref² is estimated by max(I² − v, 0), which
    /// is unbiased (E[I²] = ref² + v; for equal halves it is A·B), averaged over the pixel's
    /// 3×3 neighbourhood in the crop so its own noise does not sit in a denominator. Dividing
    /// by I² hides every firefly behind its own brightness (0.45–0.8× the truth at 16–64
    /// spp on the sunlit room); by the pixel's own A·B, pixels that few light paths reach
    /// overshoot (1.2–1.9× for light tracing); the 3×3 mean is 0.78–1.02× on the test
    /// scenes. Sees variance only, never bias. None before both halves hold samples.
    pub fn error_estimate(&self) -> Option<f64> {
        let e = self.pixel_errors()?;
        let n = e.len();
        Some(e.into_iter().filter(|x| x.is_finite()).sum::<f64>() / n as f64)
    }

    /// Each pixel's term of [`Film::error_estimate`] (its estimated rel_mse, the mean over
    /// channels; NaN where a half has no sample yet); None before both halves hold samples.
    pub fn pixel_errors(&self) -> Option<Vec<f64>> {
        let n = self.sum.len();
        let mut var = vec![[f64::NAN; 3]; n];
        let any = self.for_each_pixel_variance(|i, v| var[i] = v);
        if !any {
            return None;
        }
        // per pixel and channel: the unbiased estimate of ref² (I² where no variance is known)
        let ref2: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let full = self.pixel(i, None);
                [0, 1, 2].map(|c| {
                    let x = full[c] as f64;
                    let v = if var[i][c].is_finite() {
                        var[i][c]
                    } else {
                        0.0
                    };
                    (x * x - v).max(0.0)
                })
            })
            .collect();
        let (w, h) = (self.crop.w as usize, self.crop.h as usize);
        let mut out = vec![f64::NAN; n];
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                if !var[i][0].is_finite() {
                    continue;
                }
                let mut den = [0.0f64; 3];
                let mut k = 0.0;
                for yy in y.saturating_sub(1)..(y + 2).min(h) {
                    for xx in x.saturating_sub(1)..(x + 2).min(w) {
                        let r = ref2[yy * w + xx];
                        for c in 0..3 {
                            den[c] += r[c];
                        }
                        k += 1.0;
                    }
                }
                let mut rel = 0.0;
                for c in 0..3 {
                    let e = var[i][c] / (den[c] / k + 0.01);
                    if e.is_finite() {
                        rel += e;
                    }
                }
                out[i] = rel / 3.0;
            }
        }
        Some(out)
    }

    /// The `variance` AOV: each pixel's estimated variance per channel (RGB, crop-sized;
    /// 0 where a half has no sample yet). Where it is high the image is still noisy.
    pub fn variance_aov(&self) -> Vec<f32> {
        let mut out = vec![0.0f32; 3 * self.sum.len()];
        self.for_each_pixel_variance(|i, var| {
            for c in 0..3 {
                out[3 * i + c] = if var[c].is_finite() {
                    (var[c] as f32).min(f32::MAX) // finite in f32 too
                } else {
                    0.0
                };
            }
        });
        out
    }

    /// Record a point of the error curve after a pass.
    pub fn push_error_point(&mut self, seconds: f64, spp: u32) {
        let e = self.error_estimate();
        self.error_curve.push((seconds, spp, e));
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
        if self.count[i] > 0 {
            out[3] = (1.0 - self.transparency[i] / self.count[i] as f64).clamp(0.0, 1.0) as f32;
        }
        out
    }

    /// RGBA, rows top first, crop-sized.
    pub fn rgba(&self) -> Vec<f32> {
        if let Some(v) = &self.final_rgba {
            return v.clone();
        }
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
