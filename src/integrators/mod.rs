//! Integrators: one module per method family. Every method implements
//! [`Integrator`] ("render this scene into this film under this budget");
//! per-pixel methods implement [`PixelIntegrator`] and reuse the tiled,
//! progressive driver in [`pixel`]; splatting methods add to the film's splat
//! buffer; multi-pass methods (photon passes, cache pre-passes) run their own
//! loop inside `render` and use the same events, budget and cancellation.

pub mod ao;
pub mod bdpt;
pub mod ic;
pub mod lt;
pub mod path;
pub mod photon;
pub mod pixel;
pub mod pt;
pub mod registry;

pub use pixel::PixelIntegrator;
pub use registry::{MethodInfo, create, methods};

use crate::Result;
use crate::film::Film;
use crate::render::scene::RenderScene;
use crate::sampling::sampler::SamplerKind;
use serde_json::{Map, Value};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::time::Instant;

/// Sent from the workers to the calling thread.
#[derive(Debug)]
pub enum Event {
    /// A tile's current pixels: full-frame position (y from the top), RGBA rows top first.
    Tile {
        x: u32,
        y: u32,
        w: u32,
        h: u32,
        rgba: Vec<f32>,
    },
    Progress {
        fraction: f64,
        info: Value,
    },
}

/// Everything an integrator may look at while rendering.
pub struct Context<'a> {
    pub scene: &'a RenderScene<'a>,
    pub spp: Option<u32>,
    pub time: Option<f64>,
    pub seed: u64,
    pub sampler: SamplerKind,
    pub tile_size: u32,
    pub cancel: &'a AtomicBool,
    pub start: Instant,
    pub events: Sender<Event>,
}

impl Context<'_> {
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
    pub fn send(&self, e: Event) {
        // The receiver only disappears when the caller is gone; nothing to do then.
        let _ = self.events.send(e);
    }
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
}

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

pub trait Integrator: Sync {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats>;
    /// The resolved parameters, for the report.
    fn settings(&self) -> Value;
}
