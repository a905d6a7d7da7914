//! A Markov chain over whole paths with Veach's mutations: each iteration picks a mutation
//! type by its selection weight, proposes, accepts with min(1, f(y) T(y → x) / (f(x)
//! T(x → y))) and splats both states by their expected values exactly as the primary
//! sample space chains do ([`splat`]: proposal a, current 1 − a, never clamped). A
//! mutation that does not apply to the current path is a null move (the chain stays; it
//! is not counted as a proposal). Chains start from bootstrap samples drawn by importance
//! (multiplexed states, whose paths are distributed ∝ f) and then use their own stream.

use super::bidir;
use super::caustic;
use super::lens;
use super::moves::{Kind, Proposal, Sizes};
use super::path::PathState;
use crate::integrators::mlt::bootstrap::{Bootstrap, Moments, Tuning, sample_sampler};
use crate::integrators::mlt::chain::{Acceptance, Splats, chain_rng, splat};
use crate::integrators::mlt::contribution::{Frame, StateKind, multiplexed_path};
use crate::sampling::hash::Pcg32;
use crate::transport::Stats;
use crate::world::RenderScene;

/// The mutation selection: cumulative probabilities over [`Kind::ALL`], and the sizes.
#[derive(Clone, Copy, Debug)]
pub struct Mix {
    pub cumulative: [f64; 5],
    pub sizes: Sizes,
}

impl Mix {
    /// From selection weights (any scale; at least one positive).
    pub fn new(weights: [f64; 5], sizes: Sizes) -> Mix {
        let total: f64 = weights.iter().sum();
        let mut cumulative = [0.0; 5];
        let mut acc = 0.0;
        for (c, w) in cumulative.iter_mut().zip(weights) {
            acc += w / total;
            *c = acc;
        }
        cumulative[4] = 1.0;
        Mix { cumulative, sizes }
    }

    fn pick(&self, u: f64) -> Kind {
        let i = self.cumulative.iter().position(|&c| u < c).unwrap_or(4);
        Kind::ALL[i]
    }
}

/// Propose a mutation of `kind` from `x`.
pub fn propose(
    scene: &RenderScene,
    frame: &Frame,
    sz: &Sizes,
    kind: Kind,
    x: &PathState,
    rng: &mut Pcg32,
    stats: &mut Stats,
) -> Proposal {
    match kind {
        Kind::Large => {
            let k = bidir::large_step_length(sz, rng);
            bidir::large_step(scene, frame, k, rng, stats)
        }
        Kind::Bidirectional => bidir::propose(scene, frame, sz, x, rng, stats),
        Kind::Lens => lens::propose(scene, frame, sz, x, false, rng, stats),
        Kind::MultiChain => lens::propose(scene, frame, sz, x, true, rng, stats),
        Kind::Caustic => caustic::propose(scene, frame, sz, x, rng, stats),
    }
}

/// Acceptance probability of moving from `x` to the proposal `y` made by `mv`.
pub fn acceptance(
    scene: &RenderScene,
    sz: &Sizes,
    x: &PathState,
    y: &PathState,
    mv: super::moves::Move,
) -> f64 {
    let (fx, fy) = (x.c.f as f64, y.c.f as f64);
    if !(fy > 0.0) {
        return 0.0;
    }
    if !(fx > 0.0) {
        return 1.0;
    }
    let t_xy = mv.density(scene, sz, x, y);
    let t_yx = mv.reverse().density(scene, sz, y, x);
    if !(t_xy > 0.0) || !t_yx.is_finite() {
        return 0.0;
    }
    let r = fy * t_yx / (fx * t_xy);
    if r.is_finite() { r.min(1.0) } else { 0.0 }
}

pub struct VeachChain {
    rng: Pcg32,
    mix: Mix,
    current: PathState,
    pending: f64,
    pub acceptance: Acceptance,
    /// Per path length: the large steps' f / T_k (T_k the density given the length; 0 for a
    /// failed one) — independent unbiased samples of b_k that refine the bootstrap's.
    pub large: Vec<Moments>,
}

impl VeachChain {
    /// Chain `c`: a bootstrap sample drawn by importance, its path remade from its index.
    pub fn start(
        scene: &RenderScene,
        frame: &Frame,
        boot: &Bootstrap,
        (seed, c): (u64, u64),
        (tuning, mix): (Tuning, Mix),
        stats: &mut Stats,
    ) -> Option<VeachChain> {
        let u = chain_rng(seed, c, 1).next_f32();
        let (i, kind_index) = boot.pick(u)?;
        let StateKind::Multiplexed { length } = boot.kinds[kind_index] else {
            return None;
        };
        let mut sampler = sample_sampler(seed, i, tuning);
        let current = match multiplexed_path(scene, frame, length, &mut sampler, stats) {
            Some((z, _, _)) => PathState::new(scene, frame, z),
            None => PathState::default(),
        };
        Some(VeachChain {
            rng: chain_rng(seed, c, 3),
            mix,
            current,
            pending: 0.0,
            acceptance: Acceptance::default(),
            large: vec![Moments::default(); mix.sizes.max_depth],
        })
    }

    pub fn run(
        &mut self,
        n: u64,
        scene: &RenderScene,
        frame: &Frame,
        out: &mut Splats,
        stats: &mut Stats,
    ) {
        let sz = self.mix.sizes;
        for _ in 0..n {
            let kind = self.mix.pick(self.rng.next_f64());
            let x = &self.current;
            let proposal = if kind == Kind::Large {
                let k = bidir::large_step_length(&sz, &mut self.rng);
                let p = bidir::large_step(scene, frame, k, &mut self.rng, stats);
                // given the length the density is max_depth × the mixture's
                let w = match &p {
                    Proposal::Moved { y, mv } => {
                        let q = mv.density(scene, &sz, x, y) * sz.max_depth as f64;
                        if q > 0.0 { y.c.f as f64 / q } else { 0.0 }
                    }
                    _ => 0.0,
                };
                self.large[k - 1].push(w);
                p
            } else if x.c.f > 0.0 {
                propose(scene, frame, &sz, kind, x, &mut self.rng, stats)
            } else {
                Proposal::NotApplicable
            };
            let ki = kind as usize;
            match proposal {
                Proposal::NotApplicable => self.pending += 1.0,
                Proposal::Failed => {
                    self.pending += 1.0;
                    self.acceptance.proposed[ki] += 1;
                }
                Proposal::Moved { y, mv } => {
                    self.acceptance.proposed[ki] += 1;
                    let a = acceptance(scene, &sz, x, &y, mv);
                    self.pending += 1.0 - a;
                    if a > 0.0 {
                        splat(&y.c, a, out);
                    }
                    if a > 0.0 && self.rng.next_f64() < a {
                        self.flush(out);
                        self.current = y;
                        self.acceptance.accepted[ki] += 1;
                    }
                }
            }
        }
        self.flush(out);
    }

    fn flush(&mut self, out: &mut Splats) {
        if self.pending > 0.0 {
            splat(&self.current.c, self.pending, out);
        }
        self.pending = 0.0;
    }
}
