//! The bootstrap: independent primary samples (large steps) of every state kind give the
//! normalisation b = Σ_kinds E[f] — the image's integral of the chains' scalar — with its
//! standard error, and the distribution the chains' first states are drawn from (by
//! importance, so the chains start in the stationary distribution and need no burn-in).
//! Sample i is made by the sampler seeded by (seed, i) alone: a chain remakes its first
//! state from the index, no state is stored.

use super::contribution::{Contribution, Frame, StateKind, evaluate};
use super::pss_sampler::PssSampler;
use crate::integrators::Context;
use crate::sampling::Distribution1D;
use crate::sampling::hash::{Pcg32, mix64};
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

pub struct Bootstrap {
    /// Samples per state kind.
    pub per_kind: usize,
    pub kinds: Vec<StateKind>,
    pub b: f64,
    pub std_error: f64,
    dist: Distribution1D,
}

/// A generator for item `i` of a family `key`: the state is a hash of both (PCG streams
/// that share a state and differ only in the increment start almost alike: the first
/// numbers of neighbouring streams would be nearly equal).
pub fn rng_for(key: u64, i: u64) -> Pcg32 {
    Pcg32::new(mix64(key ^ mix64(i.wrapping_add(0x9e37_79b9_7f4a_7c15))), i)
}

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
    /// `per_kind` samples of each kind; None when the render was cancelled meanwhile.
    pub fn run(
        ctx: &Context,
        frame: &Frame,
        kinds: Vec<StateKind>,
        per_kind: usize,
        tuning: Tuning,
        stats: &mut Stats,
    ) -> Option<Bootstrap> {
        let total = per_kind * kinds.len();
        let chunks = total.div_ceil(CHUNK);
        let results: Vec<Option<(Vec<f32>, Stats)>> = (0..chunks)
            .into_par_iter()
            .map(|c| {
                if ctx.cancelled() {
                    return None;
                }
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
        let mut weights = Vec::with_capacity(total);
        for r in &results {
            let (w, st) = r.as_ref()?;
            weights.extend_from_slice(w);
            stats.add(st);
        }
        // b = Σ_k mean_k; var(b) = Σ_k var_k / n (the kinds are sampled independently)
        let (mut b, mut var) = (0.0f64, 0.0f64);
        for k in weights.chunks(per_kind.max(1)) {
            let n = k.len() as f64;
            let mean = k.iter().map(|&w| w as f64).sum::<f64>() / n;
            let m2 = k.iter().map(|&w| (w as f64 - mean).powi(2)).sum::<f64>();
            b += mean;
            if n > 1.0 {
                var += m2 / (n - 1.0) / n;
            }
        }
        Some(Bootstrap {
            per_kind,
            kinds,
            b,
            std_error: var.sqrt(),
            dist: Distribution1D::new(&weights),
        })
    }

    /// The bootstrap sample a chain starts from, for the chain's uniform `u` (None when
    /// every sample was 0: the image is black).
    pub fn pick(&self, u: f32) -> Option<(u64, StateKind)> {
        let (i, _) = self.dist.sample(u)?;
        Some((i as u64, self.kinds[i / self.per_kind]))
    }
}
