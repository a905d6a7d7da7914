//! Multiple bounces: the cloud's radiance iterated with its own gather
//! (Jacobi: every surfel gathers from the previous iterate, in parallel, so
//! the result does not depend on the thread count):
//! L_{k+1} = L_direct + ρ/π · E[L_k]. A fixed number of iterations, or —
//! automatic — until the cloud's power grows by less than `tolerance`
//! relative in one iteration.

use super::PointCloud;
use super::gather::{GatherOptions, Gathers, gather};
use super::raster::{Layout, Raster};
use rayon::prelude::*;
use std::f32::consts::FRAC_1_PI;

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

pub fn iterate(
    cloud: &mut PointCloud,
    layout: &Layout,
    max_solid_angle: f32,
    b: Bounces,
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
    for _ in 0..iterations {
        let c: &PointCloud = cloud;
        let next: Vec<_> = c
            .surfels
            .par_iter()
            .map_init(
                || Raster::new(layout),
                |r, s| s.direct + s.albedo * FRAC_1_PI * gather(c, layout, r, (s.p, s.n), opts).e,
            )
            .collect();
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
