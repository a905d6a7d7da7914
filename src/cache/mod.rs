//! The cache machinery of irradiance caching (Ward; Tabellion–Lamorlette;
//! Křivánek): what `ic` and AO caching share, apart from either method.
//!
//! - [`record`]: a record (position, normal, validity radius, value, gradients).
//! - [`weight`]: the Tabellion–Lamorlette weight and the behind test.
//! - [`octree`]: records by reach; lookup from the root down the child holding p.
//! - [`store`]: the cache (records + octree, neighbour clamping, interpolation).
//! - [`hemisphere`]: the M×N stratified hemisphere, its estimate and gradients.
//! - [`query`]: a lookup point with its gathering side and pixel footprint.
//! - [`fill`]: the deterministic coarse-to-fine parallel fill.
//! - [`file`]: records saved to and loaded from a cache file.
//! - [`debug`]: per-pixel debug passes (records, used, computed).

pub mod debug;
pub mod file;
pub mod fill;
pub mod hemisphere;
pub mod octree;
pub mod query;
pub mod record;
pub mod store;
pub mod weight;

pub use query::Query;
pub use record::{RadiusRule, Record};
pub use store::Cache;

use crate::world::RenderScene;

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
