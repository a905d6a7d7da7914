//! Integrators: one module per method family; each calls the transport
//! services ([`crate::transport`]) and the shared structures
//! ([`crate::cache`], [`crate::subpath`], [`crate::photon_map`]), never a
//! sibling method, and nothing here knows the render session. Every method implements
//! [`Integrator`] ("render this scene into this film under this budget");
//! per-pixel methods implement [`PixelIntegrator`] and reuse the tiled,
//! progressive driver in [`pixel`]; splatting methods add to the film's splat
//! buffer; multi-pass methods (photon passes, cache pre-passes) run their own
//! loop inside `render` and use the same events, budget and cancellation.

mod adaptive;
pub mod ao;
pub mod bdpt;
mod budget;
pub mod ic;
pub mod lt;
pub mod mlt;
pub mod pbgi;
pub mod photon;
pub mod pixel;
pub mod pt;
pub mod vpl;

pub use crate::transport::Stats;
pub use pixel::PixelIntegrator;

/// Samples per pixel when a render gives neither samples nor a time budget.
pub const DEFAULT_SPP: u32 = 64;

use crate::Result;
use crate::film::Film;
use crate::lpe::PassSet;
use crate::sampling::PixelSampler;
use crate::sampling::sampler::SamplerKind;
use crate::world::RenderScene;
use serde_json::Value;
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
    /// Each error-estimate half draws its own sequence ([`PixelSampler::for_half`]).
    pub split_halves: bool,
    /// Stop once the estimated rel_mse is at most this (checked after every pass).
    pub target_error: Option<f64>,
    /// Per-pixel adaptive sampling: (threshold on a pixel's estimated rel_mse, samples
    /// before a pixel may stop); None: every pixel takes every sample.
    pub adaptive: Option<(f64, u32)>,
    /// The light passes to classify camera paths into (None: no passes).
    pub passes: Option<&'a PassSet>,
    pub tile_size: u32,
    pub cancel: &'a AtomicBool,
    pub start: Instant,
    /// The memory budget (`max_memory`) long phases check before they allocate.
    pub memory: crate::budget::MemoryBudget,
    pub events: Sender<Event>,
    /// Caches kept by a render session between renders of an unchanged scene (None: a
    /// single render).
    pub kept: Option<&'a crate::cache::kept::KeptCaches>,
}

impl Context<'_> {
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
    pub fn send(&self, e: Event) {
        // The receiver only disappears when the caller is gone; nothing to do then.
        let _ = self.events.send(e);
    }
    /// Send the film's current image, tile by tile (after a pass of a method that renders
    /// the whole crop at once: splats, photon estimates, chains).
    pub fn send_tiles(&self, film: &Film, tiles: &[crate::film::tile::Tile]) {
        for t in tiles {
            let rgba = film.rgba_rect(*t, None);
            self.send(Event::Tile {
                x: film.crop.x + t.x,
                y: film.crop.y + t.y,
                w: t.w,
                h: t.h,
                rgba,
            });
        }
    }
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }
    /// The sampler of camera sample `index` of `pixel` (or light path `index` of a stream):
    /// its result goes to the error estimate's half `index & 1`.
    pub fn sample_sampler(&self, pixel: u64, index: u32) -> PixelSampler {
        PixelSampler::for_half(self.sampler, pixel, index, self.seed, self.split_halves)
    }
}

pub trait Integrator: Sync {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats>;
    /// The resolved parameters, for the report.
    fn settings(&self) -> Value;
    /// What the report's error estimate (the variance between two half-buffers) cannot see:
    /// the part of the image both halves share. None for unbiased methods, every sample of
    /// which goes to one half; Some(what is shared) makes the estimate "variance only".
    fn shared_by_halves(&self) -> Option<&'static str> {
        None
    }
    /// Whether the method fills light passes (camera paths classified by expressions).
    fn writes_passes(&self) -> bool {
        false
    }
}
