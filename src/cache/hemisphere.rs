//! SampleHemisphere: M×N stratified cosine-weighted directions, and the
//! estimate of E with its rotation and translation gradients from the same
//! rays (Ward & Heckbert 1992, in Křivánek's notation).
//!
//! Cell (j, k): θ from sin²θ ∈ [j/M, (j+1)/M), φ ∈ [2πk/N, 2π(k+1)/N);
//! direction (θ, φ) = (arccos √(1 − (j+ζ₁)/M), 2π (k+ζ₂)/N).
//! In the local frame (+Z = n), u_k = (cos φ_k, sin φ_k, 0) at the cell's
//! centre azimuth and v_k = n × u_k (toward increasing φ); v_{k−} is v at
//! the cell's lower edge φ = 2πk/N.
//!
//! - E ≈ π/(MN) Σ L_jk.
//! - ∇ᵣE ≈ π/(MN) Σ_k v_k Σ_j tan θ_j L_jk. This is the lecture's formula
//!   with v_k = n × u_k; the lecture writes −tan θ_j with v_k = u_k × n,
//!   the same vector. The sign matches E_i(p) = E_i + (n_i × n)·∇ᵣE_i
//!   (the gradient tests check it against central differences).
//! - ∇ₜE ≈ Σ_k [u_k (2π/N) Σ_{j≥1} cos²θ_{j−} sin θ_{j−} / min(r_jk, r_{j−1,k}) (L_jk − L_{j−1,k})
//!   + v_{k−} Σ_j cos θ_j (cos θ_{j−} − cos θ_{j+}) / (sin θ_j min(r_jk, r_{j,k−1})) (L_jk − L_{j,k−1})].
//!
//! With `shrink`, each gradient is shrunk by its own noise (a Wiener-style factor
//! max(0, 1 − σ²/‖∇E‖²) in luminance): σ² ≈ ‖∇E_even − ∇E_odd‖², the sums
//! over even and odd azimuth sectors being two independent halves. A
//! gradient estimated from noisy rays (the `path` secondary, few rays)
//! then extrapolates less. (A clean gradient concentrated in a few sectors —
//! a small bright source — also differs between the halves: no shrinking
//! for the low-noise `direct` secondary.)
//!
//! θ_j in tan θ_j, cos θ_j and sin θ_j is the cell's centre (sin²θ_j =
//! (j + ½)/M), not the jittered sample's: with the sample's own θ the
//! 1/cos θ of the horizon row and the 1/sin θ of the zenith row give
//! estimators of infinite variance.

use crate::Rgb;
use crate::bsdf::Frame;
use crate::sampling::sampler::SamplerKind;
use crate::sampling::{PixelSampler, Sampler, warp};
use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

/// The M×N stratification of a hemisphere with about `rays` cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Grid {
    pub m: u32,
    pub n: u32,
}

impl Grid {
    /// N ≈ π M (cells of similar solid angle near the horizon, as Ward);
    /// M ≥ 2, N ≥ 3.
    pub fn for_rays(rays: u32) -> Grid {
        let m = ((rays as f32 / PI).sqrt().round() as u32).max(2);
        let n = ((rays as f32 / m as f32).round() as u32).max(3);
        Grid { m, n }
    }

    pub fn len(&self) -> usize {
        (self.m * self.n) as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Ray index i = j·N + k → (j, k).
    #[inline]
    pub fn cell(&self, i: usize) -> (u32, u32) {
        (i as u32 / self.n, i as u32 % self.n)
    }

    /// The local direction of cell (j, k) with jitter ζ.
    #[inline]
    /// Ray `i` of a record around `frame`: its sampler (sample `i` of the stream `key`,
    /// positioned after the cell jitter) and its world direction, or None when that points
    /// below the geometric surface `ng` (occluded by the surface itself).
    pub fn ray(
        &self,
        frame: &Frame,
        ng: Vec3,
        i: usize,
        stream: (SamplerKind, u64, u64),
    ) -> (PixelSampler, Option<Vec3>) {
        self.ray_of_pass(frame, ng, (i, 0), stream)
    }

    /// [`Self::ray`] of cell `i` in pass `pass` of the grid (adaptive ray counts): sample
    /// `i + pass·MN` of the stream, so each pass jitters the cells afresh.
    pub fn ray_of_pass(
        &self,
        frame: &Frame,
        ng: Vec3,
        (i, pass): (usize, u32),
        (kind, key, seed): (SamplerKind, u64, u64),
    ) -> (PixelSampler, Option<Vec3>) {
        let (j, k) = self.cell(i);
        let index = i as u32 + pass * self.len() as u32;
        let mut sampler = PixelSampler::new(kind, key, index, seed);
        let w = frame.to_world(self.direction(j, k, sampler.next_2d()));
        (sampler, (w.dot(ng) > 0.0).then_some(w))
    }

    pub fn direction(&self, j: u32, k: u32, zeta: Vec2) -> Vec3 {
        warp::stratified_cosine(j, k, self.m, self.n, zeta)
    }
}

/// What one hemisphere ray brought back.
#[derive(Clone, Copy, Debug, Default)]
pub struct RaySample {
    /// Incident radiance L_jk (or visibility for AO).
    pub l: Rgb,
    /// Distance to the first hit (∞ if the ray escaped or was not traced).
    pub dist: f32,
}

/// E, its gradients (world space) and the harmonic-mean distance.
#[derive(Clone, Copy, Debug)]
pub struct Estimate {
    pub e: Rgb,
    pub grad_r: [Vec3; 3],
    pub grad_t: [Vec3; 3],
    /// MN / Σ 1/r_jk (∞ if every ray escaped).
    pub harmonic: f32,
    /// min r_jk.
    pub min_dist: f32,
}

/// Combine the ray samples of a grid (index j·N + k) around `frame`'s normal;
/// `shrink`: shrink the gradients by their noise (for noisy ray radiance).
pub fn estimate(grid: Grid, frame: &Frame, s: &[RaySample], shrink: bool) -> Estimate {
    let (m, n) = (grid.m as usize, grid.n as usize);
    assert_eq!(s.len(), m * n, "one sample per cell");
    let mf = m as f32;
    let nf = n as f32;
    let at = |j: usize, k: usize| &s[j * n + k];
    let mut e = Rgb::ZERO;
    let mut inv_sum = 0.0f64;
    let mut min_dist = f32::INFINITY;
    for r in s {
        e += r.l;
        if r.dist > 0.0 && r.dist.is_finite() {
            inv_sum += 1.0 / r.dist as f64;
        }
        min_dist = min_dist.min(r.dist);
    }
    let e = e * (PI / (mf * nf));
    let harmonic = if inv_sum > 0.0 {
        ((m * n) as f64 / inv_sum) as f32
    } else {
        f32::INFINITY
    };
    // per-row constants
    let sin2 = |x: f32| (x / mf).clamp(0.0, 1.0);
    let cos_edge = |j: usize| (1.0 - sin2(j as f32)).sqrt(); // cos θ_{j−}
    let sin_edge = |j: usize| sin2(j as f32).sqrt();
    // [even, odd] azimuth sectors
    let mut gr = [[Vec3::ZERO; 3]; 2];
    let mut gt = [[Vec3::ZERO; 3]; 2];
    let inv_min = |a: f32, b: f32| {
        let r = a.min(b);
        if r > 0.0 && r.is_finite() {
            1.0 / r
        } else {
            0.0
        }
    };
    for k in 0..n {
        let phi_c = TAU * (k as f32 + 0.5) / nf;
        let uk = Vec3::new(phi_c.cos(), phi_c.sin(), 0.0);
        let vk = Vec3::new(-phi_c.sin(), phi_c.cos(), 0.0);
        let phi_e = TAU * k as f32 / nf;
        let vkm = Vec3::new(-phi_e.sin(), phi_e.cos(), 0.0);
        let km1 = (k + n - 1) % n;
        let mut rot = Rgb::ZERO;
        let mut tu = Rgb::ZERO;
        let mut tv = Rgb::ZERO;
        for j in 0..m {
            let s2c = sin2(j as f32 + 0.5);
            let (sin_c, cos_c) = (s2c.sqrt(), (1.0 - s2c).sqrt());
            let c = at(j, k);
            rot += c.l * (sin_c / cos_c);
            if j >= 1 {
                let (ce, se) = (cos_edge(j), sin_edge(j));
                let prev = at(j - 1, k);
                tu += (c.l - prev.l) * (ce * ce * se * inv_min(c.dist, prev.dist));
            }
            let left = at(j, km1);
            tv += (c.l - left.l)
                * (cos_c * (cos_edge(j) - cos_edge(j + 1)) / sin_c * inv_min(c.dist, left.dist));
        }
        let tu = tu * (TAU / nf);
        let h = k % 2;
        for ch in 0..3 {
            gr[h][ch] += vk * rot[ch];
            gt[h][ch] += uk * tu[ch] + vkm * tv[ch];
        }
    }
    let to_world = |g: [[Vec3; 3]; 2], scale: f32| {
        let s = if shrink { shrinkage(&g) } else { 1.0 };
        [0, 1, 2].map(|ch| frame.to_world((g[0][ch] + g[1][ch]) * (scale * s)))
    };
    Estimate {
        e,
        grad_r: to_world(gr, PI / (mf * nf)),
        grad_t: to_world(gt, 1.0),
        harmonic,
        min_dist,
    }
}

/// max(0, 1 − σ²/‖g‖²) for the luminance gradient g = g_even + g_odd, with
/// σ² ≈ ‖g_even − g_odd‖² (1 when the halves agree exactly).
fn shrinkage(g: &[[Vec3; 3]; 2]) -> f32 {
    let lum = crate::cache::record::LUMINANCE;
    let l = |h: usize| g[h][0] * lum.x + g[h][1] * lum.y + g[h][2] * lum.z;
    let (a, b) = (l(0), l(1));
    let total = (a + b).length_squared();
    if !(total > 0.0) {
        return 0.0;
    }
    (1.0 - (a - b).length_squared() / total).clamp(0.0, 1.0)
}
