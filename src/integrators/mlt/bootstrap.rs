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
    /// Samples per state kind.
    pub per_kind: usize,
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

    /// `per_kind` samples of each kind; None when the render was cancelled or ran out of
    /// time meanwhile (an incomplete bootstrap would bias b). The caller checks the memory
    /// first ([`Self::bytes`]).
    pub fn run(
        ctx: &Context,
        frame: &Frame,
        kinds: Vec<StateKind>,
        per_kind: usize,
        tuning: Tuning,
        stats: &mut Stats,
    ) -> Result<Option<Bootstrap>> {
        let total = per_kind * kinds.len();
        let chunks = total.div_ceil(CHUNK);
        let watch = ctx.watch("mlt: bootstrap");
        let done = std::sync::atomic::AtomicU64::new(0);
        let results: Vec<Option<(Vec<f32>, Stats)>> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                if watch.stop() {
                    return None;
                }
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                watch.tick(d, chunks as u64);
                let mut st = Stats::default();
                let mut out = Contribution::default();
                let (begin, end) = (c * CHUNK, ((c + 1) * CHUNK).min(total));
                let w = (begin..end)
                    .map(|i| {
                        let mut s = sample_sampler(ctx.seed, i as u64, tuning);
                        evaluate(
                            ctx.scene,
                            frame,
                            kinds[i / per_kind],
                            &mut s,
                            &mut out,
                            &mut st,
                        );
                        out.f
                    })
                    .collect();
                Some((w, st))
            })
            .collect();
        if results.iter().any(|r| r.is_none()) {
            return Ok(None);
        }
        let what = "mlt: the bootstrap";
        let mut weights = try_vec(total, what)?;
        // the distribution's cdf and pmf: refused here rather than aborting there
        drop(try_vec::<u8>(12 * (total + 1), what)?);
        for (w, st) in results.iter().flatten() {
            weights.extend_from_slice(w);
            stats.add(st);
        }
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
        Some((i as u64, i / self.per_kind))
    }
}
