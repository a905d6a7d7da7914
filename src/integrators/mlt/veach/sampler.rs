//! Independent uniform numbers for the mutations' random walks: a chain's own generator
//! behind the engine's [`Sampler`] interface (dimensions are ignored: a walk made for a
//! mutation is never replayed).

use crate::sampling::Sampler;
use crate::sampling::hash::Pcg32;

pub struct RngSampler<'a> {
    pub rng: &'a mut Pcg32,
    dim: u32,
}

impl<'a> RngSampler<'a> {
    pub fn new(rng: &'a mut Pcg32) -> Self {
        RngSampler { rng, dim: 0 }
    }
}

impl Sampler for RngSampler<'_> {
    fn set_dimension(&mut self, dim: u32) {
        self.dim = dim;
    }
    fn dimension(&self) -> u32 {
        self.dim
    }
    fn next_1d(&mut self) -> f32 {
        self.dim += 1;
        self.rng.next_f32()
    }
}
