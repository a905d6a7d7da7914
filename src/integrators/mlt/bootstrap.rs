//! The bootstrap: independent primary samples (large steps) of every state kind give the
//! normalisation b = Σ_kinds E[f] — the image's integral of the chains' scalar — with its
//! standard error, and the distribution the chains' first states are drawn from (by
//! importance, so the chains start in the stationary distribution and need no burn-in).
//! Sample i is made by the sampler seeded by (seed, i) alone: a chain remakes its first
//! state from the index, no state is stored.

use super::contribution::{Contribution, Frame, StateKind, evaluate};
use crate::Result;
use crate::budget::memory::try_vec;
use crate::integrators::Context;
use crate::sampling::Distribution1D;
use crate::sampling::hash::{Pcg32, mix64};
use crate::sampling::pss::PssSampler;
use crate::transport::Stats;
use rayon::prelude::*;

/// Bootstrap samples per unit of parallel work (and between cancellation checks).
const CHUNK: usize = 4096;

/// The sampler tuning shared by the bootstrap and the chains.
#[derive(Clone, Copy, Debug)]
pub struct Tuning {
    pub sigma: f32,
    pub large_step_probability: f32,
}

/// Count, sum and sum of squares of independent uniform samples' scalar f.
#[derive(Clone, Copy, Debug, Default)]
pub struct Moments {
    pub n: u64,
    pub sum: f64,
    pub sum_sq: f64,
}

impl Moments {
    pub fn push(&mut self, f: f64) {
        self.n += 1;
        self.sum += f;
        self.sum_sq += f * f;
    }
    pub fn add(&mut self, o: &Moments) {
        self.n += o.n;
        self.sum += o.sum;
        self.sum_sq += o.sum_sq;
    }
}

pub struct Bootstrap {
    /// Samples per state kind (fewer than asked when the deadline cut the bootstrap: the
    /// same number of every kind, the first of each, so b stays unbiased).
    pub per_kind: usize,
    /// Samples per kind asked for: sample j of kind k is sample `k * stride + j`.
    stride: usize,
    pub kinds: Vec<StateKind>,
    /// Each kind's bootstrap samples.
    pub moments: Vec<Moments>,
    pub b: f64,
    pub std_error: f64,
    dist: Distribution1D,
}

/// b = Σ_k mean_k and its standard error √(Σ_k var_k / n_k) from each kind's samples.
pub fn normalisation(per_kind: &[Moments]) -> (f64, f64) {
    let (mut b, mut var) = (0.0f64, 0.0f64);
    for m in per_kind {
        if m.n == 0 {
            continue;
        }
        let n = m.n as f64;
        let mean = m.sum / n;
        b += mean;
        if m.n > 1 {
            let v = ((m.sum_sq - n * mean * mean) / (n - 1.0)).max(0.0);
            var += v / n;
        }
    }
    (b, var.sqrt())
}

pub use crate::sampling::hash::rng_for;

/// The random stream of bootstrap sample `i`.
pub fn sample_rng(seed: u64, i: u64) -> Pcg32 {
    rng_for(mix64(seed ^ 0x6d6c_745f_626f_6f74), i)
}

/// The sampler holding bootstrap sample `i` (once evaluated).
pub fn sample_sampler(seed: u64, i: u64, tuning: Tuning) -> PssSampler {
    PssSampler::new(
        sample_rng(seed, i),
        tuning.sigma,
        tuning.large_step_probability,
    )
}

impl Bootstrap {
    /// Bytes `total` bootstrap samples hold at the peak (the chunks' weights, their
    /// concatenation and the distribution over them).
    pub fn bytes(total: u64) -> u64 {
        total.saturating_mul(4 + 4 + 8 + 4)
    }

    /// `per_kind` samples of each kind; None when the render was cancelled, or when the
    /// deadline came before the first wave. A bootstrap cut by the deadline keeps the first
    /// n samples of every kind alike (unequal counts would bias b). The caller checks the
    /// memory first ([`Self::bytes`]).
    pub fn run(
        ctx: &Context,
        frame: &Frame,
        kinds: Vec<StateKind>,
        per_kind: usize,
        tuning: Tuning,
        stats: &mut Stats,
    ) -> Result<Option<Bootstrap>> {
        let nk = kinds.len();
        // waves: every kind's next samples at once, so a deadline between waves leaves the
        // same number of every kind; a wave is a few chunks per thread
        let subs = (8 * rayon::current_num_threads())
            .div_ceil(nk.max(1))
            .max(1);
        let wave = subs * CHUNK;
        let waves = per_kind.div_ceil(wave);
        // half the time left at most: the chains need the rest
        let watch = ctx.watch("mlt: bootstrap").share(0.5);
        let mut by_kind: Vec<Vec<f32>> = vec![Vec::new(); nk];
        let mut n = 0usize;
        for w in 0..waves {
            if watch.stop() {
                break;
            }
            watch.tick(w as u64, waves as u64);
            let (lo, hi) = (w * wave, ((w + 1) * wave).min(per_kind));
            let jobs: Vec<(usize, usize)> = (0..nk)
                .flat_map(|k| (lo..hi).step_by(CHUNK).map(move |b| (k, b)))
                .collect();
            let parts: Vec<(Vec<f32>, Stats)> = jobs
                .par_iter()
                .map(|&(k, b)| {
                    let mut st = Stats::default();
                    let mut out = Contribution::default();
                    let w = (b..(b + CHUNK).min(hi))
                        .map(|j| {
                            let i = k * per_kind + j;
                            let mut s = sample_sampler(ctx.seed, i as u64, tuning);
                            evaluate(ctx.scene, frame, kinds[k], &mut s, &mut out, &mut st);
                            out.f
                        })
                        .collect();
                    (w, st)
                })
                .collect();
            for (&(k, _), (w, st)) in jobs.iter().zip(parts) {
                by_kind[k].extend_from_slice(&w);
                stats.add(&st);
            }
            n = hi;
        }
        if ctx.cancelled() || n == 0 {
            return Ok(None);
        }
        let what = "mlt: the bootstrap";
        let mut weights = try_vec(n * nk, what)?;
        // the distribution's cdf and pmf: refused here rather than aborting there
        drop(try_vec::<u8>(12 * (n * nk + 1), what)?);
        for w in &by_kind {
            weights.extend_from_slice(w);
        }
        drop(by_kind);
        let stride = per_kind;
        let per_kind = n;
        // the kinds are sampled independently: b = Σ_k mean_k, var(b) = Σ_k var_k / n
        let moments: Vec<Moments> = weights
            .chunks(per_kind.max(1))
            .map(|k| {
                let mut m = Moments::default();
                for &w in k {
                    m.push(w as f64);
                }
                m
            })
            .collect();
        let (b, std_error) = normalisation(&moments);
        Ok(Some(Bootstrap {
            per_kind,
            stride,
            kinds,
            moments,
            b,
            std_error,
            dist: Distribution1D::new(&weights),
        }))
    }

    /// The bootstrap sample a chain starts from and its kind's index, for the chain's uniform `u` (None when
    /// every sample was 0: the image is black).
    pub fn pick(&self, u: f32) -> Option<(u64, usize)> {
        let (i, _) = self.dist.sample(u)?;
        let (k, j) = (i / self.per_kind, i % self.per_kind);
        Some(((k * self.stride + j) as u64, k))
    }
}
