//! Counters a render's workers return.

use serde_json::{Map, Value};

/// Counters an integrator returns (summed in a fixed order: deterministic).
#[derive(Clone, Debug, Default)]
pub struct Stats {
    pub rays: u64,
    pub bad_samples: u64,
    pub passes: u32,
    pub method: Map<String, Value>,
}

impl Stats {
    pub fn add(&mut self, o: &Stats) {
        self.rays += o.rays;
        self.bad_samples += o.bad_samples;
    }
}
