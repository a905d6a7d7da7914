//! Adaptive ray counts per record: a record shoots passes of its M×N grid
//! (the same cells, fresh jitter each pass) until the noise of its estimate is
//! small next to the light at the record, or a cap is reached.
//!
//! - The noise of one pass, by collapsed strata: in each row the cells of azimuth
//!   sectors 2k and 2k+1 are paired, and Var(E) ≈ (π/MN)² Σ_pairs (L_a − L_b)²
//!   (luminance). With one sample per stratum this overestimates only by the light's
//!   change from one cell to its neighbour.
//! - After P passes the variance of their mean is (mean pass variance) / P. Passes go on
//!   while its square root exceeds τ·(E + E_d): τ the setting `record_noise`, E the
//!   mean so far, E_d the record's direct irradiance (which the image adds without the
//!   cache: beside it the cache's noise shows less).
//! - The passes' cells are averaged (radiance, and the inverse distance, so that the
//!   harmonic mean over all rays is kept) and the estimate with its gradients is
//!   made once from the averaged grid ([`super::hemisphere::estimate`]).
//!
//! One pass (`max_passes` 1) returns the first pass's samples unchanged.

use super::hemisphere::{Grid, RaySample};
use super::record::LUMINANCE;
use crate::Rgb;
use std::f32::consts::PI;

/// When a record stops shooting passes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rule {
    /// Most passes (≥ 1).
    pub max_passes: u32,
    /// τ: the standard deviation of E aimed at, relative to E + E_d.
    pub noise: f32,
}

impl Rule {
    /// A fixed count: one pass.
    pub const ONE: Rule = Rule {
        max_passes: 1,
        noise: 0.0,
    };

    /// Shoot one pass more, after the passes in `acc`, at a record whose direct
    /// irradiance (luminance) is `e_direct`?
    pub fn more(&self, acc: &Passes, e_direct: f32) -> bool {
        if acc.count == 0 {
            return true;
        }
        if acc.count >= self.max_passes {
            return false;
        }
        let target = self.noise * (acc.mean_luminance() + e_direct.max(0.0));
        acc.variance_of_mean() > (target as f64) * (target as f64)
    }
}

/// Var(E) of one pass in luminance (collapsed strata of sector pairs).
pub fn pass_variance(grid: Grid, s: &[RaySample]) -> f64 {
    let (m, n) = (grid.m as usize, grid.n as usize);
    let pairs = n / 2;
    if pairs == 0 {
        return 0.0;
    }
    let lum = |r: &RaySample| r.l.dot(LUMINANCE) as f64;
    let mut sum = 0.0f64;
    for j in 0..m {
        for p in 0..pairs {
            let d = lum(&s[j * n + 2 * p]) - lum(&s[j * n + 2 * p + 1]);
            sum += d * d;
        }
    }
    let c = PI as f64 / (m * n) as f64;
    // an odd N leaves one sector per row unpaired: scale up to all N
    c * c * sum * n as f64 / (2 * pairs) as f64
}

/// The passes of one record so far.
pub struct Passes {
    grid: Grid,
    count: u32,
    var_sum: f64,
    /// The first pass as shot (returned as it is when there is no other).
    first: Vec<RaySample>,
    /// From the second pass on: Σ L and Σ 1/dist per cell.
    l: Vec<Rgb>,
    inv: Vec<f32>,
}

fn inverse(d: f32) -> f32 {
    if d > 0.0 && d.is_finite() {
        1.0 / d
    } else {
        0.0
    }
}

impl Passes {
    pub fn new(grid: Grid) -> Passes {
        Passes {
            grid,
            count: 0,
            var_sum: 0.0,
            first: Vec::new(),
            l: Vec::new(),
            inv: Vec::new(),
        }
    }

    pub fn count(&self) -> u32 {
        self.count
    }

    /// Add one pass (one sample per cell, index j·N + k).
    pub fn add(&mut self, s: Vec<RaySample>) {
        assert_eq!(s.len(), self.grid.len(), "one sample per cell");
        self.var_sum += pass_variance(self.grid, &s);
        if self.count == 0 {
            self.first = s;
        } else {
            if self.count == 1 {
                self.l = self.first.iter().map(|r| r.l).collect();
                self.inv = self.first.iter().map(|r| inverse(r.dist)).collect();
            }
            for (i, r) in s.iter().enumerate() {
                self.l[i] += r.l;
                self.inv[i] += inverse(r.dist);
            }
        }
        self.count += 1;
    }

    /// The mean E so far (luminance).
    pub fn mean_luminance(&self) -> f32 {
        let sum: Rgb = if self.count <= 1 {
            self.first.iter().map(|r| r.l).sum()
        } else {
            self.l.iter().copied().sum()
        };
        sum.dot(LUMINANCE) * PI / (self.grid.len() as f32 * self.count.max(1) as f32)
    }

    /// The variance of the passes' mean E (luminance).
    pub fn variance_of_mean(&self) -> f64 {
        let p = self.count.max(1) as f64;
        self.var_sum / (p * p)
    }

    /// One sample per cell: the passes' mean radiance, and the distance whose inverse is
    /// the mean inverse distance (∞ when every pass escaped there).
    pub fn finish(self) -> Vec<RaySample> {
        if self.count <= 1 {
            return self.first;
        }
        let k = self.count as f32;
        self.l
            .iter()
            .zip(&self.inv)
            .map(|(&l, &inv)| RaySample {
                l: l / k,
                dist: if inv > 0.0 { k / inv } else { f32::INFINITY },
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::hash::mix64;

    fn unit(i: u64) -> f32 {
        (mix64(i) >> 40) as f32 / (1u64 << 24) as f32
    }

    /// One pass of a grid whose cells have radiance `mean` plus uniform noise of
    /// half-width `a` (variance a²/3).
    fn noisy_pass(grid: Grid, mean: f32, a: f32, seed: u64) -> Vec<RaySample> {
        (0..grid.len())
            .map(|i| RaySample {
                l: Rgb::splat(mean + a * (2.0 * unit(seed * 7919 + i as u64) - 1.0)),
                dist: 1.0 + unit(seed ^ ((i as u64) << 20)),
            })
            .collect()
    }

    #[test]
    fn pass_variance_estimates_the_variance_of_e() {
        // iid noise per cell: Var(E) = (π/MN)² · MN · σ²
        let grid = Grid::for_rays(1024);
        let (mean, a) = (2.0f32, 1.5f32);
        let truth = (PI as f64).powi(2) / grid.len() as f64 * (a as f64).powi(2) / 3.0;
        let est: f64 = (0..40)
            .map(|s| pass_variance(grid, &noisy_pass(grid, mean, a, s)))
            .sum::<f64>()
            / 40.0;
        assert!((est / truth - 1.0).abs() < 0.05, "{est} vs {truth}");
        // smooth light (constant): no noise
        assert_eq!(pass_variance(grid, &noisy_pass(grid, mean, 0.0, 1)), 0.0);
    }

    #[test]
    fn passes_average_cells_and_keep_one_pass_unchanged() {
        let grid = Grid::for_rays(64);
        let a = noisy_pass(grid, 1.0, 0.5, 1);
        let b = noisy_pass(grid, 1.0, 0.5, 2);
        let mut one = Passes::new(grid);
        one.add(a.clone());
        let kept = one.finish();
        assert!(
            kept.iter()
                .zip(&a)
                .all(|(x, y)| x.l == y.l && x.dist == y.dist)
        );
        let mut two = Passes::new(grid);
        two.add(a.clone());
        two.add(b.clone());
        assert_eq!(two.count(), 2);
        let m = two.finish();
        for i in 0..grid.len() {
            assert!((m[i].l - (a[i].l + b[i].l) * 0.5).abs().max_element() < 1e-6);
            let inv = (1.0 / a[i].dist + 1.0 / b[i].dist) * 0.5;
            assert!((1.0 / m[i].dist - inv).abs() < 1e-5);
        }
    }

    #[test]
    fn the_rule_shoots_more_passes_only_where_the_record_is_noisy() {
        let grid = Grid::for_rays(256);
        let rule = Rule {
            max_passes: 6,
            noise: 0.02,
        };
        let run = |a: f32, e_direct: f32| {
            let mut p = Passes::new(grid);
            let mut s = 0;
            while rule.more(&p, e_direct) {
                p.add(noisy_pass(grid, 1.0, a, s));
                s += 1;
            }
            p.count()
        };
        // σ_rel of one pass = π·a/√(3·MN)/π = a/√(3·256) ≈ 0.036 a
        assert_eq!(run(0.1, 0.0), 1, "smooth record");
        assert_eq!(run(3.0, 0.0), 6, "noisy record: the cap");
        let mid = run(0.9, 0.0);
        assert!((2..6).contains(&mid), "{mid}");
        // the same noise beside strong direct light needs no more passes
        assert_eq!(run(3.0, 20.0), 1);
        assert_eq!(Rule::ONE.max_passes, 1);
    }
}
