//! Debug views: the surfels splatted onto the image (`pbgi_points`: each
//! camera-facing surfel drawn as a disk of its radiance, nearest wins), the
//! mean octree level drawn per pixel (`pbgi_level`), and one shading
//! point's raster unfolded as an image (teaching).

use super::PointCloud;
use super::raster::{Face, Layout, Raster};
use crate::cache::debug::project;
use crate::camera::Camera;
use crate::film::{Film, Rect};
use glam::{UVec2, Vec3};
use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};

/// `pbgi_points`: RGB per pixel of the crop.
pub fn points_aov(cloud: &PointCloud, camera: &Camera, crop: Rect) -> Vec<f32> {
    let n = crop.area();
    let mut rgb = vec![0.0f32; 3 * n];
    let mut depth = vec![f32::INFINITY; n];
    for s in &cloud.surfels {
        let d = s.p.length();
        // camera at the origin: the side facing it
        if s.n.dot(-s.p) <= 0.0 || d <= 0.0 {
            continue;
        }
        let Some(px) = project(camera, s.p) else {
            continue;
        };
        let rp = (s.r / camera.pixel_footprint(d)).max(0.5);
        let k = rp.ceil() as i64;
        for dy in -k..=k {
            for dx in -k..=k {
                if ((dx * dx + dy * dy) as f32) > rp * rp {
                    continue;
                }
                let (x, y) = (px.x as i64 + dx, px.y as i64 + dy);
                if x < crop.x as i64
                    || y < crop.y as i64
                    || x >= (crop.x + crop.w) as i64
                    || y >= (crop.y + crop.h) as i64
                {
                    continue;
                }
                let i = ((y as u32 - crop.y) * crop.w + (x as u32 - crop.x)) as usize;
                if d < depth[i] {
                    depth[i] = d;
                    rgb[3 * i..3 * i + 3].copy_from_slice(&s.radiance.to_array());
                }
            }
        }
    }
    rgb
}

/// Per-pixel sums of the mean octree level of the first gather of each sample (each pixel
/// is written by the one tile job that owns it: thread-count independent).
pub struct LevelCounters {
    crop: Rect,
    level_milli: Vec<AtomicU64>,
    samples: Vec<AtomicU32>,
}

impl LevelCounters {
    pub fn new(crop: Rect) -> Self {
        LevelCounters {
            crop,
            level_milli: (0..crop.area()).map(|_| AtomicU64::new(0)).collect(),
            samples: (0..crop.area()).map(|_| AtomicU32::new(0)).collect(),
        }
    }

    pub fn add(&self, px: UVec2, level: f32) {
        let c = self.crop;
        if px.x < c.x || px.y < c.y || px.x >= c.x + c.w || px.y >= c.y + c.h {
            return;
        }
        let i = ((px.y - c.y) * c.w + (px.x - c.x)) as usize;
        self.level_milli[i].fetch_add((level * 1000.0).round() as u64, Ordering::Relaxed);
        self.samples[i].fetch_add(1, Ordering::Relaxed);
    }

    /// Append `pbgi_level` and `pbgi_points` to the film's AOVs.
    pub fn write(&self, film: &mut Film, cloud: &PointCloud, camera: &Camera) {
        let lv: Vec<f32> = self
            .level_milli
            .iter()
            .zip(&self.samples)
            .map(|(l, s)| {
                let s = s.load(Ordering::Relaxed);
                if s == 0 {
                    0.0
                } else {
                    l.load(Ordering::Relaxed) as f32 * 1e-3 / s as f32
                }
            })
            .collect();
        film.extra_aovs.push(("pbgi_level".into(), 1, lv));
        film.extra_aovs.push((
            "pbgi_points".into(),
            3,
            points_aov(cloud, camera, self.crop),
        ));
    }
}

/// The raster unfolded as a cross (2·res × 2·res RGB, rows top first): the top face in
/// the middle, the half side faces around it (+y above, −y below, −x left, +x right), each
/// pixel its coverage-weighted radiance; `coverage` gives the coverage instead.
pub fn raster_image(layout: &Layout, r: &Raster, coverage: bool) -> (usize, Vec<f32>) {
    let res = layout.res;
    let size = 2 * res;
    let h = res / 2;
    let mut img = vec![0.0f32; 3 * size * size];
    for (face, i, j, _, _, k) in layout.pixels() {
        // a side face's v = 1 edge (up) touches the top face, v = 0 (the horizon) is outside
        let (cx, cy) = match face {
            Face::Top => (h + i, h + j),
            Face::PosY => (h + i, h + res + (h - 1 - j)),
            Face::NegY => (h + i, j),
            Face::PosX => (h + res + (h - 1 - j), h + i),
            Face::NegX => (j, h + i),
        };
        let row = size - 1 - cy;
        let v = if coverage {
            Vec3::splat(r.cov[k])
        } else {
            r.rgb[k]
        };
        img[3 * (row * size + cx)..3 * (row * size + cx) + 3].copy_from_slice(&v.to_array());
    }
    (size, img)
}
