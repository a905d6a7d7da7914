//! Debug passes, as extra EXR channels / AOVs: where the records are,
//! how many records each pixel interpolated, and which samples had to
//! compute their value instead of interpolating it.

use super::record::Record;
use crate::camera::{Camera, Lens};
use crate::film::{Film, Rect};
use glam::{UVec2, Vec3};
use std::sync::atomic::{AtomicU32, Ordering};

/// Per-pixel counters of the final pass. Each pixel is written by the one
/// tile job that owns it, so the sums do not depend on the thread count.
pub struct DebugCounters {
    crop: Rect,
    used: Vec<AtomicU32>,
    computed: Vec<AtomicU32>,
    samples: Vec<AtomicU32>,
}

impl DebugCounters {
    pub fn new(crop: Rect) -> Self {
        let n = crop.area();
        let z = || (0..n).map(|_| AtomicU32::new(0)).collect::<Vec<_>>();
        DebugCounters {
            crop,
            used: z(),
            computed: z(),
            samples: z(),
        }
    }

    fn index(&self, px: UVec2) -> Option<usize> {
        let c = self.crop;
        (px.x >= c.x && px.y >= c.y && px.x < c.x + c.w && px.y < c.y + c.h)
            .then(|| ((px.y - c.y) * c.w + (px.x - c.x)) as usize)
    }

    /// One camera sample: `used` records interpolated, or `computed`.
    pub fn add(&self, px: UVec2, used: u32, computed: bool) {
        if let Some(i) = self.index(px) {
            self.samples[i].fetch_add(1, Ordering::Relaxed);
            self.used[i].fetch_add(used, Ordering::Relaxed);
            if computed {
                self.computed[i].fetch_add(1, Ordering::Relaxed);
            }
        }
    }

    /// Append `<prefix>_records` (records whose position projects into the
    /// pixel), `<prefix>_used` (mean records interpolated per sample) and
    /// `<prefix>_computed` (fraction of samples whose value was computed,
    /// not interpolated) to the film's AOVs.
    pub fn write(&self, film: &mut Film, camera: &Camera, records: &[Record], prefix: &str) {
        let n = self.crop.area();
        let mut pos = vec![0.0f32; n];
        for r in records {
            if let Some(px) = project(camera, r.p)
                && let Some(i) = self.index(px)
            {
                pos[i] += 1.0;
            }
        }
        let ratio = |a: &[AtomicU32]| -> Vec<f32> {
            a.iter()
                .zip(&self.samples)
                .map(|(x, s)| {
                    let s = s.load(Ordering::Relaxed);
                    if s > 0 {
                        x.load(Ordering::Relaxed) as f32 / s as f32
                    } else {
                        0.0
                    }
                })
                .collect()
        };
        film.extra_aovs.push((format!("{prefix}_records"), 1, pos));
        film.extra_aovs
            .push((format!("{prefix}_used"), 1, ratio(&self.used)));
        film.extra_aovs
            .push((format!("{prefix}_computed"), 1, ratio(&self.computed)));
    }
}

/// Full-frame pixel of render-space point `p` (perspective through the
/// lens centre, or orthographic), if in front of the camera and inside.
pub fn project(camera: &Camera, p: Vec3) -> Option<UVec2> {
    let l = camera.basis.transpose() * p;
    let ndc = match camera.lens {
        Lens::Orthographic { half } => (glam::Vec2::new(l.x, l.y) - camera.shift) / half,
        _ => {
            if l.z >= 0.0 {
                return None;
            }
            (glam::Vec2::new(l.x, l.y) / -l.z - camera.shift) / camera.tan_half
        }
    };
    let x = (ndc.x + 1.0) * 0.5 * camera.width as f32;
    let y = (1.0 - ndc.y) * 0.5 * camera.height as f32;
    (x >= 0.0 && y >= 0.0 && x < camera.width as f32 && y < camera.height as f32)
        .then(|| UVec2::new(x as u32, y as u32))
}
