//! The cache machinery of irradiance caching (Ward; Tabellion–Lamorlette;
//! Křivánek): what `ic` and AO caching share, apart from either method.
//!
//! - [`record`]: a record (position, normal, validity radius, value, gradients).
//! - [`weight`]: the Tabellion–Lamorlette weight and the behind test.
//! - [`octree`]: records by reach; lookup from the root down the child holding p.
//! - [`store`]: the cache (records + octree, neighbour clamping, interpolation).
//! - [`hemisphere`]: the M×N stratified hemisphere, its estimate and gradients.
//! - [`adaptive`]: a record's ray count from its own noise (passes of its grid).
//! - [`query`]: a lookup point with its gathering side and pixel footprint.
//! - [`fill`]: the deterministic coarse-to-fine parallel fill.
//! - [`file`]: records saved to and loaded from a cache file.
//! - [`kept`]: records a render session keeps in memory between renders.
//! - [`debug`]: per-pixel debug passes (records, used, computed).

pub mod adaptive;
pub mod debug;
pub mod file;
pub mod fill;
pub mod hemisphere;
pub mod kept;
pub mod octree;
pub mod query;
pub mod record;
pub mod store;
pub mod weight;

pub use query::Query;
pub use record::{RadiusRule, Record};
pub use store::Cache;

use crate::world::RenderScene;

/// The automatic R_max (setting 0), in pixel footprints, for images at least
/// [`R_MAX_FULL_WIDTH`] pixels wide.
pub const R_MAX_AUTO: f32 = 40.0;
/// Images at least this wide take [`R_MAX_AUTO`] as it is.
pub const R_MAX_FULL_WIDTH: u32 = 256;

/// R_max in pixel footprints for an image `width` pixels wide: the setting
/// `r_max` when positive; else [`R_MAX_AUTO`] scaled down with the width
/// below [`R_MAX_FULL_WIDTH`], so a small render (a 64² test, a preview)
/// keeps about the records per image of a full-size one, not a handful.
pub fn r_max_pixels(r_max: f32, r_min: f32, width: u32) -> f32 {
    if r_max > 0.0 {
        return r_max;
    }
    (R_MAX_AUTO * (width as f32 / R_MAX_FULL_WIDTH as f32).min(1.0)).max(r_min)
}

/// `count` empty caches over the bounding cube of `scene`.
pub fn new_caches(
    scene: &RenderScene,
    count: usize,
    kappa: f32,
    gradients: bool,
    clamping: bool,
) -> Vec<Cache> {
    let half = (scene.radius * 1.01).max(1e-6);
    (0..count)
        .map(|_| Cache::new(scene.center, half, kappa, gradients, clamping))
        .collect()
}
