//! Multiple bounces: the cloud's radiance iterated with its own gather
//! (Jacobi: every surfel gathers from the previous iterate, in parallel, so
//! the result does not depend on the thread count):
//! L_{k+1} = L_direct + ρ/π · E[L_k]. A fixed number of iterations, or —
//! automatic — until the cloud's power grows by less than `tolerance`
//! relative in one iteration.

use super::PointCloud;
use super::gather::{GatherOptions, Gathers, gather};
use super::raster::{Layout, Raster};
use crate::budget::Watch;
use rayon::prelude::*;
use std::f32::consts::FRAC_1_PI;
use std::sync::atomic::{AtomicU64, Ordering};

/// Most iterations of the automatic mode.
pub const MAX_AUTO: u32 = 64;

/// How many bounces the cloud holds.
#[derive(Clone, Copy, Debug)]
pub enum Bounces {
    /// The image shows this many indirect bounces (1: the cloud holds direct light only).
    Fixed(u32),
    /// Until one more changes the cloud's power by less than this fraction.
    Converged(f64),
}

/// The iteration's record.
#[derive(Clone, Debug, Default)]
pub struct BounceLog {
    /// Cloud power (Σ area · luminance) after each iteration, the first = direct light.
    pub power: Vec<f64>,
    pub gathers: u64,
    pub seconds: f64,
}

/// Surfels per unit of parallel work (and between the watch's checks).
const CHUNK: usize = 16;

/// Iterate `cloud` as `b` asks while `watch` allows: an iteration it stops part-way is
/// dropped, so the cloud keeps the last whole one (fewer bounces; `BounceLog::power` shows
/// how many).
pub fn iterate(
    cloud: &mut PointCloud,
    layout: &Layout,
    max_solid_angle: f32,
    b: Bounces,
    watch: &Watch,
) -> BounceLog {
    let t0 = std::time::Instant::now();
    let mut log = BounceLog {
        power: vec![cloud.power()],
        ..Default::default()
    };
    let iterations = match b {
        Bounces::Fixed(n) => n.saturating_sub(1),
        Bounces::Converged(_) => MAX_AUTO,
    };
    let opts = GatherOptions {
        max_solid_angle,
        what: Gathers::Radiance,
    };
    let chunks = cloud.surfels.len().div_ceil(CHUNK) as u64 * iterations as u64;
    let done = AtomicU64::new(0);
    for _ in 0..iterations {
        let c: &PointCloud = cloud;
        let parts: Vec<Option<Vec<_>>> = c
            .surfels
            .par_chunks(CHUNK)
            .map_init(
                || Raster::new(layout),
                |r, part| {
                    if watch.stop() {
                        return None;
                    }
                    let next = part
                        .iter()
                        .map(|s| {
                            let e = gather(c, layout, r, (s.p, s.n), opts).e;
                            s.direct + s.albedo * FRAC_1_PI * e
                        })
                        .collect();
                    watch.tick(done.fetch_add(1, Ordering::Relaxed) + 1, chunks);
                    Some(next)
                },
            )
            .collect();
        let Some(next) = parts
            .into_iter()
            .collect::<Option<Vec<Vec<_>>>>()
            .map(|v| v.concat())
        else {
            break; // stopped: the last whole iterate stays
        };
        log.gathers += next.len() as u64;
        for (s, l) in cloud.surfels.iter_mut().zip(next) {
            s.radiance = l;
        }
        cloud.refresh();
        let p = cloud.power();
        let prev = *log.power.last().unwrap_or(&0.0);
        log.power.push(p);
        if let Bounces::Converged(tol) = b
            && (p - prev).abs() <= tol * p.abs().max(1e-30)
        {
            break;
        }
    }
    log.seconds = t0.elapsed().as_secs_f64();
    log
}
