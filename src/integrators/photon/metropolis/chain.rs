//! One Markov chain of Metropolis photon tracing over the primary sample space of a photon
//! path ([`PssSampler`]). Each iteration:
//!
//! 1. **replica exchange** with uniform photon tracing: a large step (a fresh uniform path,
//!    counted toward the visible fraction); when visible the chain swaps to it (the swap's
//!    acceptance is V(u_uniform) V(u) / (V(u) V(u_uniform)) reduced to V(u_uniform));
//! 2. otherwise a **mutation** (a Gaussian small step of size σ in every coordinate), accepted
//!    when the mutated path is visible (the target is V: MH acceptance V(u') / V(u));
//! 3. the chain's state deposits its photons (a repeated state adds its photons again; held as
//!    a count until the state changes).
//!
//! Since the uniform step's rejection probability (1 − V̄) does not depend on the state, the
//! iteration is a fixed mixture of two V-invariant kernels, itself V-invariant. σ is adapted
//! toward the acceptance 0.234 (Hachisuka & Jensen's adaptive MCMC): ln σ += γ_i (a_i − 0.234)
//! with the decaying step γ_i = (1 + i / 64)^(−0.6) over the chain's mutations i.
//!
//! Every pass has new visible points (a new V): a chain begins each pass without a state and
//! deposits nothing until a uniform proposal is visible; that proposal is an exact sample of
//! V, so the chain needs no burn-in and every deposit of the pass is distributed as V / V̄.
//! Only the mutation size carries over from pass to pass.

use super::visibility::VisiblePoints;
use crate::photon_map::trace::{Keep, Photon, PhotonBatch, TraceOptions, trace_path};
use crate::sampling::hash::Pcg32;
use crate::sampling::pss::{PssSampler, Step};
use crate::world::RenderScene;

/// The acceptance adaptive MCMC aims at (Roberts et al.; Hachisuka & Jensen 2011).
pub const TARGET_ACCEPTANCE: f64 = 0.234;
/// The mutation size a chain starts with.
const SIGMA0: f64 = 0.01;
/// Mutation sizes are kept within this range (σ ≥ 0.5 with wrapping is about uniform).
const SIGMA_RANGE: (f64, f64) = (1e-6, 0.5);

/// Counters of a chain over one pass.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counts {
    /// Uniform proposals (the visible fraction's denominator).
    pub uniform: u64,
    /// Uniform proposals that were visible.
    pub visible: u64,
    /// Mutations proposed and accepted.
    pub proposed: u64,
    pub accepted: u64,
    /// Iterations that deposited the chain's state (the Metropolis photon paths).
    pub deposits: u64,
    pub rays: u64,
    pub bad: u64,
}

impl Counts {
    pub fn add(&mut self, o: &Counts) {
        self.uniform += o.uniform;
        self.visible += o.visible;
        self.proposed += o.proposed;
        self.accepted += o.accepted;
        self.deposits += o.deposits;
        self.rays += o.rays;
        self.bad += o.bad;
    }
}

#[derive(Clone, Debug)]
pub struct PhotonChain {
    sampler: PssSampler,
    /// ln σ.
    log_sigma: f64,
    /// Mutations proposed over the chain's life (the adaptation's clock).
    mutations: u64,
    /// The state's stored photons (all of its path's: a later pass may see others), or
    /// None without a visible state.
    current: Option<Vec<Photon>>,
    /// Iterations the current state has deposited and not yet written out.
    repeats: u32,
}

impl PhotonChain {
    pub fn new(rng: Pcg32) -> Self {
        PhotonChain {
            sampler: PssSampler::new(rng, SIGMA0 as f32, 0.0),
            log_sigma: SIGMA0.ln(),
            mutations: 0,
            current: None,
            repeats: 0,
        }
    }

    pub fn sigma(&self) -> f64 {
        self.log_sigma.exp()
    }

    /// Start a pass: the chain starts afresh from its first visible uniform path. (Keeping
    /// last pass's state when the new visible points see it would start the pass from
    /// V_old · V_new instead of V_new; with the chains' few hundred iterations per pass that
    /// start bias showed: the pool's image mean 2.5 % low, z −2.45 over 10 seeds.)
    pub fn begin_pass(&mut self) {
        self.current = None;
        self.repeats = 0;
    }

    /// `n` iterations; photons written to `out` (power × repeats; only those `vis` sees).
    /// Returns false if `stop` said so before the end (checked every 256 iterations); the
    /// iterations done are then complete (counted in `counts`, their deposits written out),
    /// so a cut pass is a shorter pass.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &mut self,
        scene: &RenderScene,
        vis: &VisiblePoints,
        opts: &TraceOptions,
        n: u64,
        out: &mut Vec<Photon>,
        counts: &mut Counts,
        stop: &dyn Fn() -> bool,
    ) -> bool {
        let mut scratch = PhotonBatch::default();
        for it in 0..n {
            if it % 256 == 0 && stop() {
                self.flush(vis, out);
                return false;
            }
            // 1. replica exchange with a uniform path
            self.sampler.start(Step::Large);
            let ok = self.propose(scene, opts, &mut scratch, counts);
            counts.uniform += 1;
            if ok && vis.visible(&scratch.photons) {
                counts.visible += 1;
                self.sampler.accept();
                self.take(&mut scratch, vis, out);
            } else {
                self.sampler.reject();
                // 2. a mutation of the current state
                if self.current.is_some() {
                    self.sampler.set_sigma(self.sigma() as f32);
                    self.sampler.start(Step::Small);
                    let ok = self.propose(scene, opts, &mut scratch, counts);
                    let a = ok && vis.visible(&scratch.photons);
                    counts.proposed += 1;
                    if a {
                        counts.accepted += 1;
                        self.sampler.accept();
                        self.take(&mut scratch, vis, out);
                    } else {
                        self.sampler.reject();
                    }
                    self.adapt(a);
                }
            }
            // 3. the state deposits
            if self.current.is_some() {
                self.repeats += 1;
                counts.deposits += 1;
            }
        }
        self.flush(vis, out);
        true
    }

    /// Trace the sampler's proposal into `scratch` (false: the path was not finite).
    fn propose(
        &mut self,
        scene: &RenderScene,
        opts: &TraceOptions,
        scratch: &mut PhotonBatch,
        counts: &mut Counts,
    ) -> bool {
        scratch.photons.clear();
        scratch.rays = 0;
        scratch.bad = 0;
        trace_path(scene, &mut self.sampler, Keep::Indirect, opts, scratch);
        counts.rays += scratch.rays;
        counts.bad += scratch.bad;
        scratch.bad == 0
    }

    /// The proposal in `scratch` becomes the state.
    fn take(&mut self, scratch: &mut PhotonBatch, vis: &VisiblePoints, out: &mut Vec<Photon>) {
        self.flush(vis, out);
        let photons = std::mem::take(&mut scratch.photons);
        if let Some(old) = self.current.replace(photons) {
            scratch.photons = old; // reuse its allocation
        }
    }

    /// Write the state's photons out with their repeats.
    fn flush(&mut self, vis: &VisiblePoints, out: &mut Vec<Photon>) {
        if self.repeats == 0 {
            return;
        }
        if let Some(c) = &self.current {
            let k = self.repeats as f32;
            out.extend(c.iter().filter(|ph| vis.sees(ph)).map(|ph| Photon {
                power: ph.power * k,
                ..*ph
            }));
        }
        self.repeats = 0;
    }

    /// ln σ += γ_i (a − 0.234).
    fn adapt(&mut self, accepted: bool) {
        self.mutations += 1;
        let gamma = (1.0 + self.mutations as f64 / 64.0).powf(-0.6);
        let a = if accepted { 1.0 } else { 0.0 };
        self.log_sigma = (self.log_sigma + gamma * (a - TARGET_ACCEPTANCE))
            .clamp(SIGMA_RANGE.0.ln(), SIGMA_RANGE.1.ln());
    }
}
