//! One Markov chain (Metropolis–Hastings in primary sample space): propose (large or
//! small step), accept with a = min(1, f(y) / f(x)), and splat both states by their
//! expected values — the proposal with weight a, the current state with 1 − a (summed
//! while the chain stays, splatted when it moves) — each contribution divided by its
//! state's scalar f. Nothing is clamped. A chain owns its random stream, so its path
//! does not depend on which thread runs it or when.

use super::bootstrap::{Bootstrap, Moments, Tuning, rng_for, sample_sampler};
use super::contribution::{Contribution, Frame, StateKind, evaluate};
use crate::sampling::hash::{Pcg32, mix64};
use crate::sampling::pss::{PssSampler, Step};
use crate::transport::Stats;
use crate::world::RenderScene;

/// Proposals and acceptances per mutation type (primary sample space: large, small;
/// Veach's mutations: large, bidirectional, lens, caustic, multi-chain).
#[derive(Clone, Copy, Debug, Default)]
pub struct Acceptance {
    pub proposed: [u64; 5],
    pub accepted: [u64; 5],
}

impl Acceptance {
    pub fn add(&mut self, o: &Acceptance) {
        for i in 0..5 {
            self.proposed[i] += o.proposed[i];
            self.accepted[i] += o.accepted[i];
        }
    }

    /// Accepted / proposed of mutation type `i`; None before any.
    pub fn rate(&self, i: usize) -> Option<f64> {
        (self.proposed[i] > 0).then(|| self.accepted[i] as f64 / self.proposed[i] as f64)
    }
}

/// Splats of one chain: (crop pixel, value), in the order made, and their light-pass
/// values (one per pass each; empty without passes).
#[derive(Clone, Debug, Default)]
pub struct Splats {
    pub items: Vec<(u32, [f32; 3])>,
    pub passes: Vec<crate::Rgb>,
}

pub struct Chain {
    sampler: PssSampler,
    kind: StateKind,
    /// Index of the kind in the bootstrap's list.
    pub kind_index: usize,
    /// The large steps' proposals: independent uniform samples of the kind, which refine
    /// its share of b (Kelemen et al. 2002).
    pub large: Moments,
    current: Contribution,
    proposal: Contribution,
    /// The current state's expected-value weight not yet splatted.
    pending: f64,
    pub acceptance: Acceptance,
}

/// The random stream of chain `c`'s start choice and mutations.
pub fn chain_rng(seed: u64, c: u64, what: u64) -> Pcg32 {
    rng_for(mix64(seed ^ 0x6d6c_745f_6368_6e00 ^ what), c)
}

impl Chain {
    /// Chain `c`: its first state is a bootstrap sample drawn by importance, remade from
    /// its index; from there it takes a random stream of its own. None when the
    /// bootstrap found nothing (b = 0).
    pub fn start(
        scene: &RenderScene,
        frame: &Frame,
        boot: &Bootstrap,
        (seed, c): (u64, u64),
        tuning: Tuning,
        stats: &mut Stats,
    ) -> Option<Chain> {
        let u = chain_rng(seed, c, 1).next_f32();
        let (i, kind_index) = boot.pick(u)?;
        let kind = boot.kinds[kind_index];
        let mut sampler = sample_sampler(seed, i, tuning);
        let mut current = Contribution::default();
        evaluate(scene, frame, kind, &mut sampler, &mut current, stats);
        sampler.reseed(chain_rng(seed, c, 2));
        Some(Chain {
            sampler,
            kind,
            kind_index,
            large: Moments::default(),
            current,
            proposal: Contribution::default(),
            pending: 0.0,
            acceptance: Acceptance::default(),
        })
    }

    /// Run `n` mutations, appending splats to `out`; the current state's pending weight
    /// is splatted at the end too (so the image is complete after every pass).
    pub fn run(
        &mut self,
        n: u64,
        scene: &RenderScene,
        frame: &Frame,
        out: &mut Splats,
        stats: &mut Stats,
    ) {
        for _ in 0..n {
            let step = self.sampler.start_iteration();
            evaluate(
                scene,
                frame,
                self.kind,
                &mut self.sampler,
                &mut self.proposal,
                stats,
            );
            let (fx, fy) = (self.current.f, self.proposal.f);
            let a = if fx > 0.0 {
                (fy / fx).min(1.0)
            } else if fy > 0.0 {
                1.0
            } else {
                0.0
            };
            self.pending += 1.0 - a as f64;
            if a > 0.0 {
                splat(&self.proposal, a as f64, out);
            }
            let k = match step {
                Step::Large => {
                    self.large.push(fy as f64);
                    0
                }
                Step::Small => 1,
            };
            self.acceptance.proposed[k] += 1;
            if a > 0.0 && self.sampler.uniform() < a {
                self.flush(out);
                std::mem::swap(&mut self.current, &mut self.proposal);
                self.sampler.accept();
                self.acceptance.accepted[k] += 1;
            } else {
                self.sampler.reject();
            }
        }
        self.flush(out);
    }

    /// Splat the current state's pending weight.
    fn flush(&mut self, out: &mut Splats) {
        if self.pending > 0.0 {
            splat(&self.current, self.pending, out);
        }
        self.pending = 0.0;
    }
}

/// A state's contributions times `w / f`.
pub fn splat(c: &Contribution, w: f64, out: &mut Splats) {
    if !(c.f > 0.0) {
        return;
    }
    let k = (w / c.f as f64) as f32;
    for (i, v) in &c.items {
        out.items.push((*i, (*v * k).to_array()));
    }
    out.passes.extend(c.passes.iter().map(|v| *v * k));
}
