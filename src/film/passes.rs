//! Light passes on the film: per pixel, the sum of each pass's contributions and of the
//! three surface colours (diffuse, glossy, transmission) Blender's Direct / Indirect passes
//! are divided by. Written as AOVs named by their pass.

use crate::Rgb;

/// One camera sample's contributions to the passes (`values[k]` for pass k) and the colours
/// of its first surface.
#[derive(Clone, Debug, Default)]
pub struct PassSample {
    pub values: Vec<Rgb>,
    pub colors: [Rgb; 3],
    /// The pass values of the sample's splats (one per pass, in the order of its splats).
    pub splat_values: Vec<Rgb>,
}

impl PassSample {
    pub fn new(passes: usize) -> Self {
        PassSample {
            values: vec![Rgb::ZERO; passes],
            colors: [Rgb::ZERO; 3],
            splat_values: Vec::new(),
        }
    }

    pub fn clear(&mut self) {
        self.values.iter_mut().for_each(|v| *v = Rgb::ZERO);
        self.colors = [Rgb::ZERO; 3];
        self.splat_values.clear();
    }

    pub fn is_finite(&self) -> bool {
        self.values.iter().all(|v| v.is_finite()) && self.colors.iter().all(|c| c.is_finite())
    }
}

/// What the film writes for the passes: each pass's name and the colour (0 diffuse,
/// 1 glossy, 2 transmission) it is divided by, and the names of the colour passes (empty:
/// none written).
#[derive(Clone, Debug, Default)]
pub struct PassLayout {
    pub names: Vec<String>,
    pub divide_by: Vec<Option<usize>>,
    pub color_names: Vec<String>,
}

/// Per-pixel sums of the passes (`k` per pixel) and of the colours (3 per pixel), and of
/// the passes' splats (light paths joined to the lens: `k` per pixel, empty until one comes).
#[derive(Clone, Debug, Default)]
pub struct PassBuffer {
    pub k: usize,
    pub sums: Vec<[f64; 3]>,
    pub colors: Vec<[f64; 3]>,
    pub splats: Vec<[f64; 3]>,
}

impl PassBuffer {
    pub fn new(k: usize, pixels: usize) -> Self {
        if k == 0 {
            return PassBuffer::default();
        }
        PassBuffer {
            k,
            sums: vec![[0.0; 3]; k * pixels],
            colors: vec![[0.0; 3]; 3 * pixels],
            splats: Vec::new(),
        }
    }

    /// Add a splat's pass values (`values[j]` for pass j) to pixel `i`.
    pub fn add_splat(&mut self, i: usize, values: &[Rgb]) {
        if self.k == 0 {
            return;
        }
        if self.splats.is_empty() {
            self.splats = vec![[0.0; 3]; self.sums.len()];
        }
        for (j, v) in values.iter().enumerate().take(self.k) {
            let d = &mut self.splats[i * self.k + j];
            for c in 0..3 {
                d[c] += v[c] as f64;
            }
        }
    }

    /// Add sample `s` to pixel `i`.
    pub fn add(&mut self, i: usize, s: &PassSample) {
        for (j, v) in s.values.iter().enumerate().take(self.k) {
            let d = &mut self.sums[i * self.k + j];
            for c in 0..3 {
                d[c] += v[c] as f64;
            }
        }
        for (j, v) in s.colors.iter().enumerate() {
            let d = &mut self.colors[i * 3 + j];
            for c in 0..3 {
                d[c] += v[c] as f64;
            }
        }
    }

    /// Pixel `dst` += pixel `src` of `other`.
    pub fn merge_pixel(&mut self, dst: usize, other: &PassBuffer, src: usize) {
        for j in 0..self.k {
            for c in 0..3 {
                self.sums[dst * self.k + j][c] += other.sums[src * self.k + j][c];
            }
        }
        for j in 0..3 {
            for c in 0..3 {
                self.colors[dst * 3 + j][c] += other.colors[src * 3 + j][c];
            }
        }
    }

    /// The AOVs (name, 3, crop-sized data) for pixels with `count[i]` samples and splats
    /// scaled by `splat_scale` (as the film's image). A pass with a colour is its mean light
    /// ÷ the colour's mean per channel (Blender's convention: the compositor multiplies it
    /// back), so (Dir + Ind) × Col + … = Combined exactly; where a colour's mean is 0 but
    /// light arrived (no camera sample saw the surface: a light tracer's pixels), the colour
    /// pass reads 1 and the light pass the plain mean, so that identity still holds.
    pub fn aovs(
        &self,
        layout: &PassLayout,
        count: &[u32],
        splat_scale: f64,
    ) -> Vec<(String, usize, Vec<f32>)> {
        if self.k == 0 {
            return Vec::new();
        }
        let n = count.len();
        let mean = |i: usize, j: usize, c: usize| {
            let camera = if count[i] > 0 {
                self.sums[i * self.k + j][c] / count[i] as f64
            } else {
                0.0
            };
            let splat = if self.splats.is_empty() {
                0.0
            } else {
                splat_scale * self.splats[i * self.k + j][c]
            };
            camera + splat
        };
        let color = |i: usize, col: usize, c: usize| {
            if count[i] > 0 {
                self.colors[i * 3 + col][c] / count[i] as f64
            } else {
                0.0
            }
        };
        // a colour counts as missing in a pixel+channel where it is 0 but some pass
        // divided by it got light
        let missing = |i: usize, col: usize, c: usize| {
            color(i, col, c) <= 0.0
                && (0..self.k).any(|j| layout.divide_by[j] == Some(col) && mean(i, j, c) != 0.0)
        };
        let mut out = Vec::new();
        for (j, name) in layout.names.iter().enumerate() {
            let mut v = vec![0.0f32; 3 * n];
            for i in 0..n {
                for c in 0..3 {
                    let m = mean(i, j, c);
                    v[3 * i + c] = match layout.divide_by[j] {
                        // camera samples only: Σ light / Σ colour
                        Some(col) if color(i, col, c) > 0.0 && self.splats.is_empty() => {
                            (self.sums[i * self.k + j][c] / self.colors[i * 3 + col][c]) as f32
                        }
                        Some(col) if color(i, col, c) > 0.0 => (m / color(i, col, c)) as f32,
                        _ => m as f32,
                    };
                }
            }
            out.push((name.clone(), 3, v));
        }
        for (col, name) in layout.color_names.iter().enumerate() {
            let mut v = vec![0.0f32; 3 * n];
            for i in 0..n {
                for c in 0..3 {
                    v[3 * i + c] = if missing(i, col, c) {
                        1.0
                    } else {
                        color(i, col, c) as f32
                    };
                }
            }
            out.push((name.clone(), 3, v));
        }
        out
    }
}
