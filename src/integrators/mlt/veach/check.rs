//! Checks of the mutations' densities for the tests (tests/mlt.rs): detailed balance on
//! proposed pairs, the strategy densities against the walks' own (connect's unweighted
//! contribution = f / p_{s,t}), and the large step's density against b.

use super::chain::{acceptance, propose};
use super::moves::{Kind, Move, Proposal, Sizes};
use super::path::PathState;
use super::regenerate::gap_density;
use crate::film::Rect;
use crate::integrators::mlt::bootstrap::{Tuning, rng_for, sample_sampler};
use crate::integrators::mlt::contribution::{Frame, multiplexed_path};
use crate::scene::Scene;
use crate::transport::Stats;
use crate::world::RenderScene;

/// Per mutation type: pairs (x, y) checked, the largest relative difference of
/// T(x→y)·a(x→y)·f(x) and T(y→x)·a(y→x)·f(y), proposals whose reverse has density 0, and
/// proposals that did not apply / failed.
#[derive(Clone, Debug, Default)]
pub struct Balance {
    pub kind: &'static str,
    pub pairs: usize,
    pub max_rel_error: f64,
    pub no_reverse: usize,
    pub not_applicable: usize,
    pub failed: usize,
}

/// Sizes as the renderer sets them for a `size`² image.
pub fn sizes(size: u32, max_depth: usize) -> Sizes {
    Sizes {
        max_depth,
        lens_radius: (0.1, 0.1 * size as f32),
        angle: (1e-4, 0.1),
        frame_pixels: size as f64 * size as f64,
    }
}

fn start_paths(
    rs: &RenderScene,
    frame: &Frame,
    max_depth: usize,
    n: usize,
    seed: u64,
) -> Vec<(PathState, usize, f32)> {
    let tuning = Tuning {
        sigma: 0.01,
        large_step_probability: 0.3,
    };
    let mut stats = Stats::default();
    let mut out = Vec::new();
    for i in 0..(n as u64 * 20) {
        if out.len() >= n {
            break;
        }
        let length = 1 + (i as usize % max_depth);
        let mut s = sample_sampler(seed, i, tuning);
        let Some((z, st, c)) = multiplexed_path(rs, frame, length, &mut s, &mut stats) else {
            continue;
        };
        // connect's unweighted contribution, in the chains' units
        let unweighted = if c.weight > 0.0 {
            let k = if st.t == 1 { frame.splat_factor() } else { 1.0 };
            c.value.dot(crate::cache::record::LUMINANCE) / c.weight * k
        } else {
            0.0
        };
        let x = PathState::new(rs, frame, z);
        if x.c.f > 0.0 || unweighted > 0.0 {
            out.push((x, st.s, unweighted));
        }
    }
    out
}

fn frame_of(size: u32) -> Frame<'static> {
    Frame {
        full: (size, size),
        crop: Rect {
            x: 0,
            y: 0,
            w: size,
            h: size,
        },
        passes: None,
    }
}

/// For up to `n` bootstrap-like paths: how many were compared, the largest and the mean
/// relative difference between connect's unweighted contribution and f / p_{s,t} from
/// the path's densities.
pub fn strategy_densities(
    scene: &Scene,
    size: u32,
    max_depth: usize,
    n: usize,
    seed: u64,
) -> (usize, f64, f64) {
    let rs = RenderScene::build(scene, size, size);
    let frame = frame_of(size);
    let (mut worst, mut sum) = (0.0f64, 0.0f64);
    let paths = start_paths(&rs, &frame, max_depth, n, seed);
    for (x, s, unweighted) in &paths {
        let k = x.segments();
        let p = gap_density(&rs, &x.z, &x.dens, (-1, k + 1), *s);
        let mine = if p > 0.0 { x.c.f as f64 / p } else { 0.0 };
        let e = (mine - *unweighted as f64).abs() / mine.abs().max(*unweighted as f64).max(1e-30);
        worst = worst.max(e);
        sum += e;
    }
    (paths.len(), worst, sum / paths.len().max(1) as f64)
}

/// Detailed balance of every mutation type on pairs proposed from `n` start paths.
pub fn detailed_balance(
    scene: &Scene,
    size: u32,
    max_depth: usize,
    n: usize,
    seed: u64,
) -> Vec<Balance> {
    let rs = RenderScene::build(scene, size, size);
    let frame = frame_of(size);
    let sz = sizes(size, max_depth);
    let paths = start_paths(&rs, &frame, max_depth, n, seed);
    let mut stats = Stats::default();
    let mut out = Vec::new();
    for kind in Kind::ALL {
        let mut b = Balance {
            kind: kind.name(),
            ..Balance::default()
        };
        let mut rng = rng_for(seed ^ 0x6462, kind as u64);
        for (x, _, _) in paths.iter().filter(|p| p.0.c.f > 0.0) {
            for _ in 0..4 {
                let (y, mv): (PathState, Move) =
                    match propose(&rs, &frame, &sz, kind, x, &mut rng, &mut stats) {
                        Proposal::NotApplicable => {
                            b.not_applicable += 1;
                            continue;
                        }
                        Proposal::Failed => {
                            b.failed += 1;
                            continue;
                        }
                        Proposal::Moved { y, mv } => (y, mv),
                    };
                let t_xy = mv.density(&rs, &sz, x, &y);
                let t_yx = mv.reverse().density(&rs, &sz, &y, x);
                if !(t_yx > 0.0) {
                    // no way back (e.g. the reverse would join at a specular vertex):
                    // the chain rejects, and both sides of the balance are 0
                    b.no_reverse += 1;
                }
                let lhs = t_xy * acceptance(&rs, &sz, x, &y, mv) * x.c.f as f64;
                let rhs = t_yx * acceptance(&rs, &sz, &y, x, mv.reverse()) * y.c.f as f64;
                let e = if lhs == rhs {
                    0.0
                } else {
                    (lhs - rhs).abs() / lhs.max(rhs)
                };
                b.max_rel_error = b.max_rel_error.max(e);
                b.pairs += 1;
            }
        }
        out.push(b);
    }
    out
}

/// The large step's estimate of b: mean and standard error of f(y) / T(y) over `n` fresh
/// paths (failed ones count 0).
pub fn large_step_b(scene: &Scene, size: u32, max_depth: usize, n: usize, seed: u64) -> (f64, f64) {
    let rs = RenderScene::build(scene, size, size);
    let frame = frame_of(size);
    let sz = sizes(size, max_depth);
    let mut stats = Stats::default();
    let mut rng = rng_for(seed ^ 0x6c61, 0);
    let empty = PathState::default();
    let (mut sum, mut sum_sq) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let v = match propose(&rs, &frame, &sz, Kind::Large, &empty, &mut rng, &mut stats) {
            Proposal::Moved { y, mv } => {
                let q = mv.density(&rs, &sz, &empty, &y);
                if q > 0.0 { y.c.f as f64 / q } else { 0.0 }
            }
            _ => 0.0,
        };
        sum += v;
        sum_sq += v * v;
    }
    let nf = n as f64;
    let mean = sum / nf;
    let var = (sum_sq / nf - mean * mean).max(0.0) / (nf - 1.0).max(1.0);
    (mean, var.sqrt())
}
