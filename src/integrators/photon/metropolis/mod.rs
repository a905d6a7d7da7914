//! Metropolis photon tracing (Hachisuka & Jensen 2011, "Robust adaptive photon tracing using
//! photon path visibility") for the progressive photon passes: photon paths are proposed by
//! Markov chains in the primary sample space of the photon tracer ([`crate::sampling::pss`]
//! drives [`crate::photon_map::trace::trace_path`], the same tracer uniform passes use), whose
//! target is the visibility V(u) of the pass's visible points ([`visibility`]); each chain
//! swaps in visible uniform paths (replica exchange) and adapts its mutation size toward the
//! acceptance 0.234 ([`chain`]).
//!
//! Normalisation: a pass of K iterations (one uniform proposal each) estimates the visible
//! fraction V̂ = visible uniform paths / K; the M deposited chain states (each distributed as
//! V / V̄) estimate ∫ f = V̄ E_V[f] as V̂ / M Σ f. The pass's photons therefore carry power
//! × V̂ K / M and the pass counts K emitted paths, as a uniform pass of K paths would. No
//! visible uniform path (V̂ = 0): the pass adds no photons (black, never NaN).
//!
//! A pass cut by the deadline keeps its K' < K iterations done: every chain stops between
//! two iterations (its deposits so far written out), and the pass is normalised by them
//! (V̂ over the K' uniform proposals, power × V̂ K' / M, K' emitted paths) — a pass of K'
//! iterations, as a cut uniform pass counts the paths it traced. The stop depends on time,
//! never on the chains' values, so the estimate stays consistent.
//!
//! Work is split over `chains` chains by index (chain c takes its share of the K iterations,
//! has its own random stream, and the photons are concatenated in chain order): the photons
//! depend on the seed, never on the thread count.

pub mod chain;
pub mod visibility;

use crate::photon_map::trace::{PhotonBatch, TraceOptions};
use crate::sampling::hash::{mix64, rng_for};
use crate::world::RenderScene;
use chain::{Counts, PhotonChain};
use rayon::prelude::*;
use serde_json::{Map, Value, json};
use visibility::VisiblePoints;

/// The chains and their counters over the render.
pub struct MetropolisPhotons {
    chains: Vec<PhotonChain>,
    total: Counts,
    last: Counts,
    passes: u64,
}

/// Chain c's share of `n` iterations over `chains` chains.
fn share(n: u64, chains: u64, c: u64) -> u64 {
    n / chains + u64::from(c < n % chains)
}

impl MetropolisPhotons {
    pub fn new(chains: u32, seed: u64) -> Self {
        let key = mix64(seed ^ 0x6d65_7472_6f5f_7068);
        MetropolisPhotons {
            chains: (0..chains.max(1) as u64)
                .map(|c| PhotonChain::new(rng_for(key, c)))
                .collect(),
            total: Counts::default(),
            last: Counts::default(),
            passes: 0,
        }
    }

    /// One photon pass of `k` iterations for the visible points `vis`; when `stop` says so
    /// (asked every 256 iterations of each chain: cancel, deadline) the chains stop and the
    /// pass keeps the iterations done, normalised by them (`emitted` = those iterations).
    pub fn trace_pass(
        &mut self,
        scene: &RenderScene,
        vis: &VisiblePoints,
        k: u64,
        opts: &TraceOptions,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> PhotonBatch {
        let n = self.chains.len() as u64;
        let parts: Vec<(Vec<_>, Counts)> = self
            .chains
            .par_iter_mut()
            .enumerate()
            .map(|(c, ch)| {
                let mut out = Vec::new();
                let mut counts = Counts::default();
                ch.begin_pass();
                if vis.is_empty() {
                    counts.uniform = share(k, n, c as u64); // nothing can be visible
                } else {
                    ch.run(
                        scene,
                        vis,
                        opts,
                        share(k, n, c as u64),
                        &mut out,
                        &mut counts,
                        stop,
                    );
                }
                (out, counts)
            })
            .collect();
        let mut pass = Counts::default();
        let mut photons = Vec::new();
        for (out, counts) in parts {
            pass.add(&counts);
            photons.extend(out);
        }
        // the iterations done: one uniform proposal each (= k unless cut)
        let done = pass.uniform;
        // power × V̂ K' / M with V̂ = visible / uniform
        let scale = if pass.deposits > 0 && pass.uniform > 0 {
            (pass.visible as f64 / pass.uniform as f64) * done as f64 / pass.deposits as f64
        } else {
            0.0
        };
        if scale == 0.0 {
            photons.clear();
        }
        for ph in &mut photons {
            ph.power *= scale as f32;
        }
        self.total.add(&pass);
        self.last = pass;
        self.passes += 1;
        PhotonBatch {
            photons,
            emitted: done,
            rays: pass.rays,
            bad: pass.bad,
        }
    }

    /// Report fields (`method_stats.metropolis`).
    pub fn report(&self, out: &mut Map<String, Value>) {
        let ratio = |a: u64, b: u64| if b > 0 { a as f64 / b as f64 } else { 0.0 };
        let sigmas: Vec<f64> = self.chains.iter().map(|c| c.sigma()).collect();
        let mean_sigma = sigmas.iter().sum::<f64>() / sigmas.len().max(1) as f64;
        let (t, l) = (&self.total, &self.last);
        out.insert(
            "metropolis".into(),
            json!({
                "chains": self.chains.len(),
                "passes": self.passes,
                "acceptance": ratio(t.accepted, t.proposed),
                "acceptance_last_pass": ratio(l.accepted, l.proposed),
                "target_acceptance": chain::TARGET_ACCEPTANCE,
                "mutation_size": mean_sigma,
                "mutation_size_range": [
                    sigmas.iter().cloned().fold(f64::INFINITY, f64::min),
                    sigmas.iter().cloned().fold(0.0, f64::max),
                ],
                "visible_fraction": ratio(t.visible, t.uniform),
                "visible_fraction_last_pass": ratio(l.visible, l.uniform),
                "uniform_photons": t.uniform,
                "visible_uniform_photons": t.visible,
                "metropolis_photons": t.deposits,
                "mutations": t.proposed,
                "accepted_mutations": t.accepted,
            }),
        );
    }
}
