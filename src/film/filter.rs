//! Pixel filters by filter importance sampling: a camera sample's film position is drawn
//! from the filter around the pixel centre, so every sample has the same weight and the
//! film stays a plain average (splatting methods keep the box pixel of their own).

use crate::scene::PixelFilter;
use glam::Vec2;
use std::sync::OnceLock;

/// Table size of the 1-D inverse CDF.
const N: usize = 512;

/// Offset from the pixel centre (pixels) of the sample `u` ∈ [0, 1)² drawn from `filter` of
/// width `width` (separable: x and y drawn alike). The box spans `width`; the
/// Blackman–Harris window spans 2 × `width`, so that its spread matches a Gaussian of that
/// width (as Blender's Filter Size means it: 1.5 px by default).
#[inline]
pub fn filter_offset(filter: PixelFilter, width: f32, u: Vec2) -> Vec2 {
    match filter {
        PixelFilter::Box => (u - Vec2::splat(0.5)) * width,
        PixelFilter::BlackmanHarris => {
            let t = blackman_harris_table();
            Vec2::new(invert(t, u.x), invert(t, u.y)) * (2.0 * width)
        }
    }
}

/// The Blackman–Harris window on t ∈ [0, 1] (peak 1 at t = ½).
#[inline]
fn blackman_harris(t: f32) -> f32 {
    let a = std::f32::consts::TAU * t;
    0.35875 - 0.48829 * a.cos() + 0.14128 * (2.0 * a).cos() - 0.01168 * (3.0 * a).cos()
}

/// The CDF of the window at N + 1 evenly spaced t (0 … 1), normalised to end at 1.
fn blackman_harris_table() -> &'static [f32] {
    static T: OnceLock<Vec<f32>> = OnceLock::new();
    T.get_or_init(|| {
        let mut cdf = vec![0.0f64; N + 1];
        for i in 0..N {
            // midpoint rule per cell
            let t = (i as f32 + 0.5) / N as f32;
            cdf[i + 1] = cdf[i] + blackman_harris(t).max(0.0) as f64;
        }
        let total = cdf[N];
        cdf.iter().map(|c| (c / total) as f32).collect()
    })
}

/// Position in [−½, ½] where the tabulated CDF reaches `u` (linear within a cell).
#[inline]
fn invert(cdf: &[f32], u: f32) -> f32 {
    let i = cdf.partition_point(|&c| c <= u).clamp(1, N) - 1;
    let (c0, c1) = (cdf[i], cdf[i + 1]);
    let f = if c1 > c0 { (u - c0) / (c1 - c0) } else { 0.5 };
    (i as f32 + f.clamp(0.0, 1.0)) / N as f32 - 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blackman_harris_samples_follow_the_window() {
        // histogram of the warped stratified samples against the window's integral per bin
        let bins = 16;
        let n = 64_000;
        let mut h = vec![0usize; bins];
        for k in 0..n {
            let u = (k as f32 + 0.5) / n as f32;
            let x = filter_offset(PixelFilter::BlackmanHarris, 0.5, Vec2::splat(u)).x + 0.5;
            h[((x * bins as f32) as usize).min(bins - 1)] += 1;
        }
        let total: f64 = (0..4096)
            .map(|i| blackman_harris((i as f32 + 0.5) / 4096.0) as f64)
            .sum();
        for (b, &count) in h.iter().enumerate() {
            let want: f64 = (0..256)
                .map(|i| {
                    blackman_harris((b as f32 + (i as f32 + 0.5) / 256.0) / bins as f32) as f64
                })
                .sum::<f64>()
                / total;
            let got = count as f64 / n as f64;
            assert!((got - want).abs() < 2e-3, "bin {b}: {got} vs {want}");
        }
        let w = filter_offset(PixelFilter::BlackmanHarris, 1.5, Vec2::new(0.0, 0.999_999));
        assert!(w.x >= -1.5 && w.y <= 1.5);
        assert_eq!(
            filter_offset(PixelFilter::Box, 1.0, Vec2::splat(0.5)),
            Vec2::ZERO
        );
    }
}
