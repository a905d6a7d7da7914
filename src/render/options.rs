//! What a render was asked to do, validated before anything is allocated.

use crate::film::Rect;
use crate::method_params;
use crate::{Result, invalid};
use serde_json::{Map, Value};

/// Largest accepted image side and pixel count (refused before allocating).
pub const MAX_SIDE: u32 = 16384;
pub const MAX_PIXELS: u64 = 1 << 27;
pub use crate::integrators::DEFAULT_SPP;

method_params! {
    /// Settings every method accepts.
    pub struct CommonParams {
        /// Tile edge in pixels (unit of parallel work and of streaming to the caller).
        tile_size: i64 = 32, [Some(4.0), Some(512.0)];
        /// Use Owen-scrambled Sobol samples (true) or independent random samples (false).
        sobol: bool = true, [None, None];
        /// Each half of the error estimate draws its own Sobol sequence, so the halves are
        /// independent and the estimate tracks the true error (±25 %). Against one sequence
        /// over all samples (false) this costs +5..15 % rel_mse at 64–256 spp (+30 % at 16);
        /// with false the estimate overestimates the error up to 3×.
        sobol_halves: bool = true, [None, None];
        /// Per-pixel adaptive sampling (per-pixel methods: pt, bdpt, ao, pm, ic): after
        /// `adaptive_min_spp` samples a pixel stops once the estimated rel_mse of it and its 8
        /// neighbours is at most `adaptive_threshold`.
        adaptive: bool = false, [None, None];
        /// The per-pixel estimated rel_mse at which a pixel stops (0 = the render's target
        /// error if it has one, else 0.001).
        adaptive_threshold: f64 = 0.0, [Some(0.0), None];
        /// Samples every pixel takes before adaptive sampling may stop it.
        adaptive_min_spp: i64 = 16, [Some(2.0), Some(16777216.0)];
        /// Memory budget in bytes (0 = 75 % of physical memory; Blender's add-on may pass
        /// what Blender leaves): a photon map, VPL set, point cloud, irradiance cache, the
        /// film or the BVH whose estimated size does not fit beside what the engine holds
        /// is refused with an error, before it is allocated.
        max_memory: i64 = 0, [Some(0.0), None];
    }
}

#[derive(Clone, Debug)]
pub struct RenderOptions {
    pub method: String,
    pub spp: Option<u32>,
    /// Time budget in seconds (renders whole passes while the budget lasts).
    pub time: Option<f64>,
    /// Stop once the estimated rel_mse (the report's `error_estimate`) is at most this,
    /// checked after every pass; with `spp` or `time` whichever comes first.
    pub target_error: Option<f64>,
    /// Write the built-in light passes: Blender's (DiffDir … Env and the colours) and the
    /// lecture's path classes (`lpe_direct`, …).
    pub light_passes: bool,
    /// The user's light-path expressions: (pass name, expression).
    pub lpes: Vec<(String, String)>,
    pub width: u32,
    pub height: u32,
    /// Crop window (x, y from the top, w, h) of the full frame.
    pub crop: Option<Rect>,
    pub seed: u64,
    /// 0 = all cores.
    pub threads: usize,
    pub settings: Map<String, Value>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            method: "pt".into(),
            spp: None,
            time: None,
            target_error: None,
            light_passes: false,
            lpes: Vec::new(),
            width: 64,
            height: 64,
            crop: None,
            seed: 0,
            threads: 0,
            settings: Map::new(),
        }
    }
}

impl RenderOptions {
    pub fn validate(&self) -> Result<Rect> {
        let (w, h) = (self.width, self.height);
        if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE || (w as u64 * h as u64) > MAX_PIXELS {
            return Err(invalid!(
                "size {w}x{h} is refused: each side must be 1..{MAX_SIDE} and at most {MAX_PIXELS} pixels"
            ));
        }
        if let Some(s) = self.spp
            && (s == 0 || s > 1 << 24)
        {
            return Err(invalid!("spp {s} is refused: must be 1..{}", 1 << 24));
        }
        if let Some(t) = self.time
            && !(t > 0.0 && t.is_finite())
        {
            return Err(invalid!("time {t} is refused: must be > 0 seconds"));
        }
        if let Some(e) = self.target_error
            && !(e > 0.0 && e.is_finite())
        {
            return Err(invalid!(
                "target error {e} is refused: must be a rel_mse > 0"
            ));
        }
        if self.threads > 1024 {
            return Err(invalid!(
                "threads {} is refused: must be 0 (all) .. 1024",
                self.threads
            ));
        }
        let crop = self.crop.unwrap_or(Rect { x: 0, y: 0, w, h });
        if crop.w == 0
            || crop.h == 0
            || crop.x as u64 + crop.w as u64 > w as u64
            || crop.y as u64 + crop.h as u64 > h as u64
        {
            return Err(invalid!(
                "crop ({}, {}, {}, {}) must be a non-empty window inside the {w}x{h} frame",
                crop.x,
                crop.y,
                crop.w,
                crop.h
            ));
        }
        Ok(crop)
    }

    /// Split settings into the common ones and the method's own.
    pub fn split_settings(&self) -> Result<(CommonParams, Map<String, Value>)> {
        let common_keys: Vec<&str> = CommonParams::specs().iter().map(|s| s.name).collect();
        let (mut c, mut m) = (Map::new(), Map::new());
        for (k, v) in &self.settings {
            if common_keys.contains(&k.as_str()) {
                c.insert(k.clone(), v.clone());
            } else {
                m.insert(k.clone(), v.clone());
            }
        }
        Ok((CommonParams::from_settings(&self.method, &c)?, m))
    }
}
