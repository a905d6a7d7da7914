//! Tiles: the unit of parallel work and of streaming to the caller.

use super::passes::{PassBuffer, PassSample};
use super::{Film, PixelSample, Rect, Splat};
use crate::Rgb;

pub type Tile = Rect;

/// Samples of one tile for one pass, merged into the film in tile order.
pub struct TileBuffer {
    pub tile: Tile,
    pub sum: Vec<[f64; 3]>,
    pub count: Vec<u32>,
    pub albedo: Vec<[f64; 3]>,
    pub normal: Vec<[f64; 3]>,
    pub depth: Vec<f64>,
    pub depth_count: Vec<u32>,
    pub transparency: Vec<f64>,
    /// Splats landing in the crop: (crop pixel index, value), in sample order.
    pub splats: Vec<(u32, [f32; 3])>,
    /// The error estimate's halves: samples with even index in `[0]`, odd in `[1]`.
    pub half_sum: [Vec<[f64; 3]>; 2],
    pub half_count: [Vec<u32>; 2],
    /// Parity of the camera sample each entry of `splats` came from.
    pub splat_half: Vec<u8>,
    /// The light passes' sums (empty without passes).
    pub passes: PassBuffer,
    /// The pass values of the entries of `splats` (one per pass each; empty without passes).
    pub splat_passes: Vec<Rgb>,
}

impl TileBuffer {
    pub fn new(tile: Tile) -> Self {
        Self::with_passes(tile, 0)
    }

    /// A tile buffer that also sums `passes` light passes.
    pub fn with_passes(tile: Tile, passes: usize) -> Self {
        let n = tile.area();
        TileBuffer {
            tile,
            sum: vec![[0.0; 3]; n],
            count: vec![0; n],
            albedo: vec![[0.0; 3]; n],
            normal: vec![[0.0; 3]; n],
            depth: vec![0.0; n],
            depth_count: vec![0; n],
            transparency: vec![0.0; n],
            splats: Vec::new(),
            half_sum: [vec![[0.0; 3]; n], vec![[0.0; 3]; n]],
            half_count: [vec![0; n], vec![0; n]],
            splat_half: Vec::new(),
            passes: PassBuffer::new(passes, n),
            splat_passes: Vec::new(),
        }
    }

    /// Add sample `s`'s light passes at tile-relative pixel (x, y).
    #[inline]
    pub fn add_passes(&mut self, x: u32, y: u32, s: &PassSample) {
        let i = (y * self.tile.w + x) as usize;
        self.passes.add(i, s);
    }

    /// Keep a splat of camera sample `index` if it lands inside the film's crop.
    pub fn add_splat(&mut self, film: &Film, s: Splat, index: u32) {
        self.add_splat_with(film, s, index, &[]);
    }

    /// [`Self::add_splat`] with the splat's light-pass values (one per pass; empty without
    /// passes).
    pub fn add_splat_with(&mut self, film: &Film, s: Splat, index: u32, passes: &[Rgb]) {
        if let Some(i) = film.crop_index(s.film) {
            self.splats.push((i, s.value.to_array()));
            self.splat_half.push((index & 1) as u8);
            let k = self.passes.k;
            if k > 0 && passes.len() == k {
                self.splat_passes.extend_from_slice(passes);
            } else if k > 0 {
                // no values for it (kept aligned with `splats`)
                self.splat_passes.extend(std::iter::repeat_n(Rgb::ZERO, k));
            }
        }
    }

    /// Add sample number `index` at tile-relative pixel (x, y).
    #[inline]
    pub fn add(&mut self, x: u32, y: u32, s: &PixelSample, index: u32) {
        let i = (y * self.tile.w + x) as usize;
        let h = (index & 1) as usize;
        self.half_count[h][i] += 1;
        for c in 0..3 {
            self.half_sum[h][i][c] += s.radiance[c] as f64;
            self.sum[i][c] += s.radiance[c] as f64;
            self.albedo[i][c] += s.albedo[c] as f64;
            self.normal[i][c] += s.normal[c] as f64;
        }
        self.count[i] += 1;
        self.transparency[i] += s.transparency as f64;
        if let Some(d) = s.depth {
            self.depth[i] += d as f64;
            self.depth_count[i] += 1;
        }
    }
}

/// Split `area` (crop-relative) into tiles of `size`, row by row.
pub fn make_tiles(w: u32, h: u32, size: u32) -> Vec<Tile> {
    let mut v = Vec::new();
    let mut y = 0;
    while y < h {
        let th = size.min(h - y);
        let mut x = 0;
        while x < w {
            let tw = size.min(w - x);
            v.push(Rect { x, y, w: tw, h: th });
            x += tw;
        }
        y += th;
    }
    v
}
