//! `vpl`'s debug passes, accumulated per crop pixel over the passes in fixed point (integer
//! sums: the same on any thread count): `vpl_clamped` (the radiance the clamp removed, per
//! sample), `vpl_cut` (VPLs or cut nodes evaluated per sample), `vpl_positions` (VPLs per
//! pixel per pass, splatted where the camera sees their position).

use super::set::Vpl;
use crate::Rgb;
use crate::cache::debug::project;
use crate::camera::Camera;
use crate::film::{Film, Rect};
use glam::UVec2;
use serde_json::{Map, Value, json};
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};

/// Fixed-point scale of the radiance sums.
const SCALE: f64 = 65536.0;

pub struct Aovs {
    crop: Rect,
    full_width: u32,
    full_height: u32,
    clamped: Vec<AtomicU64>,
    gathered: Vec<AtomicU64>,
    evaluated: Vec<AtomicU64>,
    samples: Vec<AtomicU32>,
    positions: Vec<u32>,
    vpls: u64,
}

fn fixed(v: f32) -> u64 {
    (v as f64 * SCALE).clamp(0.0, 1e15) as u64
}

impl Aovs {
    pub fn new(film: &Film) -> Self {
        let n = film.crop.area();
        let zeros = |k: usize| (0..k).map(|_| AtomicU64::new(0)).collect::<Vec<_>>();
        Aovs {
            crop: film.crop,
            full_width: film.full_width,
            full_height: film.full_height,
            clamped: zeros(3 * n),
            gathered: zeros(3 * n),
            evaluated: zeros(n),
            samples: (0..n).map(|_| AtomicU32::new(0)).collect(),
            positions: vec![0; n],
            vpls: 0,
        }
    }

    fn index(&self, px: UVec2) -> Option<usize> {
        let c = self.crop;
        (px.x >= c.x && px.y >= c.y && px.x < c.x + c.w && px.y < c.y + c.h)
            .then(|| ((px.y - c.y) * c.w + (px.x - c.x)) as usize)
    }

    /// One camera sample at full-frame pixel `px`.
    pub fn add(&self, px: UVec2, gathered: Rgb, clamped: Rgb, evaluated: usize) {
        let Some(i) = self.index(px) else { return };
        for c in 0..3 {
            self.clamped[3 * i + c].fetch_add(fixed(clamped[c]), Ordering::Relaxed);
            self.gathered[3 * i + c].fetch_add(fixed(gathered[c]), Ordering::Relaxed);
        }
        self.evaluated[i].fetch_add(evaluated as u64, Ordering::Relaxed);
        self.samples[i].fetch_add(1, Ordering::Relaxed);
    }

    /// A pass's VPLs, splatted where the camera sees their positions.
    pub fn add_positions(&mut self, camera: &Camera, vpls: &[Vpl]) {
        self.vpls += vpls.len() as u64;
        for v in vpls {
            if let Some(px) = project(camera, v.v.p)
                && px.x < self.full_width
                && px.y < self.full_height
                && let Some(i) = self.index(px)
            {
                self.positions[i] += 1;
            }
        }
    }

    /// Write the AOVs into `film` after `passes` passes, and their totals into `stats`:
    /// mean clamped radiance per pixel, the clamped fraction of the VPL light, mean
    /// evaluations per sample, VPLs per pass.
    pub fn write(self, film: &mut Film, passes: u32, stats: &mut Map<String, Value>) {
        let n = self.crop.area();
        let load = |a: &AtomicU64| a.load(Ordering::Relaxed) as f64;
        let per_sample = |i: usize| (self.samples[i].load(Ordering::Relaxed) as f64).max(1.0);
        let (mut clamped, mut gathered, mut evaluated, mut samples) = (0.0, 0.0, 0.0, 0.0);
        let mut clamp_aov = vec![0.0f32; 3 * n];
        let mut cut_aov = vec![0.0f32; n];
        for i in 0..n {
            let s = per_sample(i);
            for c in 0..3 {
                let v = load(&self.clamped[3 * i + c]) / SCALE;
                clamp_aov[3 * i + c] = (v / s) as f32;
                clamped += v / s;
                gathered += load(&self.gathered[3 * i + c]) / SCALE / s;
            }
            cut_aov[i] = (load(&self.evaluated[i]) / s) as f32;
            evaluated += load(&self.evaluated[i]);
            samples += self.samples[i].load(Ordering::Relaxed) as f64;
        }
        let pos_aov: Vec<f32> = self
            .positions
            .iter()
            .map(|&c| c as f32 / passes.max(1) as f32)
            .collect();
        film.extra_aovs.push(("vpl_clamped".into(), 3, clamp_aov));
        film.extra_aovs.push(("vpl_cut".into(), 1, cut_aov));
        film.extra_aovs.push(("vpl_positions".into(), 1, pos_aov));
        let px = (3 * n).max(1) as f64;
        stats.insert("clamped_radiance".into(), json!(clamped / px));
        stats.insert(
            "clamped_fraction".into(),
            json!(if clamped + gathered > 0.0 {
                clamped / (clamped + gathered)
            } else {
                0.0
            }),
        );
        stats.insert(
            "mean_evaluated".into(),
            json!(if samples > 0.0 {
                evaluated / samples
            } else {
                0.0
            }),
        );
        stats.insert(
            "vpls_per_pass".into(),
            json!(self.vpls as f64 / passes.max(1) as f64),
        );
    }
}
