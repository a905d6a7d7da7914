//! The primary-sample-space sampler (Kelemen et al. 2002): the chain's state is a point
//! of the unit hypercube, one coordinate per dimension a path reads. A mutation is a
//! *large step* (every coordinate drawn afresh) or a *small step* (every coordinate moved
//! by a Gaussian of σ, wrapped onto [0, 1)). Coordinates are updated lazily: a coordinate
//! not read for n iterations is caught up, when it is next read, by one Gaussian of
//! σ·√n (the sum of n small steps), or redrawn if a large step happened meanwhile. A
//! rejected proposal restores the coordinates it changed.
//!
//! The engine's dimensions are sparse (each stream of a bidirectional sample starts at a
//! multiple of 2²⁰, [`dims`]); they are stored interleaved, coordinate `offset · STREAMS +
//! stream`, so the state stays as long as the path.

use crate::sampling::hash::Pcg32;
use crate::sampling::{Sampler, dims};

/// One coordinate of the state, with the iteration that last changed it.
#[derive(Clone, Copy, Debug, Default)]
struct Primary {
    value: f32,
    modified: i64,
    backup: f32,
    modified_backup: i64,
}

/// Which kind of proposal an iteration is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    Large,
    Small,
}

#[derive(Clone, Debug)]
pub struct PssSampler {
    rng: Pcg32,
    sigma: f32,
    large_step_probability: f32,
    x: Vec<Primary>,
    iteration: i64,
    large_step: bool,
    last_large: i64,
    dim: u32,
    /// Coordinates changed in this iteration (what a rejection restores).
    touched: Vec<usize>,
}

/// The coordinate of a dimension: the stream is `dim >> 20` (later streams share the last).
#[inline]
fn slot(dim: u32) -> usize {
    let stream = (dim >> 20).min(dims::STREAMS - 1);
    let offset = dim & ((1 << 20) - 1);
    offset as usize * dims::STREAMS as usize + stream as usize
}

impl PssSampler {
    /// A fresh state drawn from `rng` (iteration 0 is a large step: every coordinate read
    /// is uniform). The same `rng` gives the same state: the bootstrap's samples are
    /// remade this way to start the chains.
    pub fn new(rng: Pcg32, sigma: f32, large_step_probability: f32) -> Self {
        PssSampler {
            rng,
            sigma,
            large_step_probability,
            x: Vec::new(),
            iteration: 0,
            large_step: true,
            last_large: 0,
            dim: 0,
            touched: Vec::new(),
        }
    }

    /// Continue with another random stream (a chain restarted from a bootstrap sample
    /// takes its own, so two chains started from the same sample part at once).
    pub fn reseed(&mut self, rng: Pcg32) {
        self.rng = rng;
    }

    /// The chain's own uniform numbers (acceptance tests).
    pub fn uniform(&mut self) -> f32 {
        self.rng.next_f32()
    }

    /// Begin a proposal: a large step with the large-step probability, else a small step.
    pub fn start_iteration(&mut self) -> Step {
        let step = if self.rng.next_f32() < self.large_step_probability {
            Step::Large
        } else {
            Step::Small
        };
        self.start(step);
        step
    }

    /// Begin a proposal of the given kind (a caller that chooses the steps itself).
    pub fn start(&mut self, step: Step) {
        self.iteration += 1;
        self.large_step = step == Step::Large;
        self.dim = 0;
        self.touched.clear();
    }

    /// The small steps' σ from now on (adaptive mutation sizes).
    pub fn set_sigma(&mut self, sigma: f32) {
        self.sigma = sigma;
    }

    /// The proposal becomes the state.
    pub fn accept(&mut self) {
        if self.large_step {
            self.last_large = self.iteration;
        }
    }

    /// The proposal is discarded: the coordinates it changed get their old values back.
    pub fn reject(&mut self) {
        for &i in &self.touched {
            let p = &mut self.x[i];
            p.value = p.backup;
            p.modified = p.modified_backup;
        }
        self.touched.clear();
        self.iteration -= 1;
    }

    /// Bring coordinate `i` to the current iteration.
    fn ensure_ready(&mut self, i: usize) {
        if i >= self.x.len() {
            self.x.resize(i + 1, Primary::default());
        }
        let p = &mut self.x[i];
        if p.modified == self.iteration && self.iteration > 0 {
            return; // read before in this iteration: already mutated, backup kept
        }
        // a large step since it was last read replaced it (lazily: now)
        if p.modified < self.last_large {
            p.value = self.rng.next_f32();
            p.modified = self.last_large;
        }
        p.backup = p.value;
        p.modified_backup = p.modified;
        self.touched.push(i);
        if self.large_step {
            p.value = self.rng.next_f32();
        } else {
            let n = (self.iteration - p.modified) as f32;
            if n > 0.0 {
                let sigma = self.sigma * n.sqrt();
                p.value = wrap(p.value + sigma * normal(&mut self.rng));
            }
        }
        p.modified = self.iteration;
    }
}

/// x mod 1 in [0, 1) (rounding may give 1.0 for a tiny negative x: that is 0).
#[inline]
fn wrap(x: f32) -> f32 {
    let v = x - x.floor();
    if v < 1.0 { v } else { 0.0 }
}

/// A standard normal number (Box–Muller).
fn normal(rng: &mut Pcg32) -> f32 {
    let u1 = 1.0 - rng.next_f32(); // (0, 1]
    let u2 = rng.next_f32();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

impl Sampler for PssSampler {
    #[inline]
    fn set_dimension(&mut self, dim: u32) {
        self.dim = dim;
    }

    #[inline]
    fn dimension(&self) -> u32 {
        self.dim
    }

    fn next_1d(&mut self) -> f32 {
        let i = slot(self.dim);
        self.dim += 1;
        self.ensure_ready(i);
        self.x[i].value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &mut PssSampler, dims_: &[u32]) -> Vec<f32> {
        dims_
            .iter()
            .map(|&d| {
                s.set_dimension(d);
                s.next_1d()
            })
            .collect()
    }

    const D: [u32; 4] = [0, 5, dims::LIGHT_SUBPATH + 3, dims::MLT_CONTROL + 1];

    #[test]
    fn same_rng_same_state_and_values_in_unit_interval() {
        let mut a = PssSampler::new(Pcg32::new(7, 3), 0.01, 0.3);
        let mut b = PssSampler::new(Pcg32::new(7, 3), 0.01, 0.3);
        let va = read(&mut a, &D);
        assert_eq!(va, read(&mut b, &D));
        for _ in 0..2000 {
            a.start_iteration();
            for v in read(&mut a, &D) {
                assert!((0.0..1.0).contains(&v), "{v}");
            }
            if a.uniform() < 0.5 {
                a.accept()
            } else {
                a.reject()
            }
        }
    }

    #[test]
    fn reject_restores_the_state() {
        let mut s = PssSampler::new(Pcg32::new(1, 2), 0.01, 0.3);
        let x0 = read(&mut s, &D);
        for _ in 0..50 {
            s.start_iteration();
            let y = read(&mut s, &D);
            assert_ne!(x0, y);
            s.reject();
            // reading the state again in a fresh iteration that is then rejected
            // shows the old values were restored: a small step moves by ~σ only
        }
        // after rejections the state is x0: a zero-σ small step reads it unchanged
        let mut t = s.clone();
        t.sigma = 0.0;
        t.large_step_probability = 0.0;
        t.start_iteration();
        assert_eq!(read(&mut t, &D), x0);
    }

    #[test]
    fn small_steps_move_by_sigma_and_catch_up_lazily() {
        let mut s = PssSampler::new(Pcg32::new(9, 1), 0.01, 0.0);
        let x0 = read(&mut s, &[0])[0];
        // 100 accepted small steps without reading dimension 0, then one read: one
        // Gaussian of σ·√101 (≈ 0.1) instead of 101 of σ
        let mut moved = Vec::new();
        for k in 0..400 {
            let mut c = PssSampler::new(Pcg32::new(9, 1), 0.01, 0.0);
            read(&mut c, &[0]);
            c.reseed(Pcg32::new(100 + k, 5));
            for _ in 0..100 {
                c.start_iteration();
                c.accept();
            }
            c.start_iteration();
            let v = read(&mut c, &[0])[0];
            let mut d = v - x0;
            d -= d.round();
            moved.push(d as f64);
        }
        let var = moved.iter().map(|d| d * d).sum::<f64>() / moved.len() as f64;
        let want = 0.01f64 * 0.01 * 101.0;
        assert!((var / want - 1.0).abs() < 0.2, "var {var} want {want}");
    }

    #[test]
    fn large_step_redraws_unread_coordinates_lazily() {
        let mut s = PssSampler::new(Pcg32::new(3, 3), 0.0, 1.0);
        let x0 = read(&mut s, &[0, 1]);
        s.start_iteration();
        read(&mut s, &[0]); // dimension 1 not read in the large step
        s.accept();
        s.large_step_probability = 0.0;
        s.start_iteration();
        let y = read(&mut s, &[1])[0];
        assert_ne!(y, x0[1], "a large step replaces every coordinate");
    }
}
