//! The render's first phase, the BVH build, under the time budget and the cancel flag: the
//! build runs on the render's pool and asks [`RenderBuild`] between its pieces, while the
//! calling thread sends a progress event every [`TICK_INTERVAL`] (so a Python signal
//! handler or Blender's Esc is seen during the build) and turns a `false` from the sink
//! into the cancel flag. A render cancelled here returns an empty image, marked cancelled.

use super::{RenderOptions, RenderOutput, panic_message};
use crate::budget::build::{CANCELLED, RenderBuild};
use crate::budget::watch::TICK_INTERVAL;
use crate::budget::{MemoryBudget, Watch};
use crate::film::Rect;
use crate::geometry::blas::Blas;
use crate::integrators::Event;
use crate::scene::Scene;
use crate::world::RenderScene;
use crate::{Error, Result};
use serde_json::json;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::{Duration, Instant};

/// The phase name of the progress events.
pub const PHASE: &str = "bvh";

/// Build `scene`'s render scene; the time budget counts from here.
#[allow(clippy::too_many_arguments)]
pub(super) fn build_scene<'a>(
    scene: &'a Scene,
    opts: &RenderOptions,
    pool: &rayon::ThreadPool,
    blas: Option<&[Arc<Blas>]>,
    cancel: &AtomicBool,
    memory: MemoryBudget,
    sink: &mut dyn FnMut(Event) -> bool,
) -> Result<RenderScene<'a>> {
    let start = Instant::now();
    let deadline = opts
        .time
        .map(|t| start + Duration::from_secs_f64(t.clamp(0.0, 1e9)));
    let check = RenderBuild {
        watch: Watch::new(cancel, deadline, memory, None, PHASE),
        budget: opts.time.map(|t| (t, start)),
    };
    let (tx, rx) = channel::<()>();
    std::thread::scope(|s| {
        let worker = s.spawn(move || {
            let r = pool.install(|| {
                RenderScene::build_checked(scene, opts.width, opts.height, blas, &check)
            });
            drop(tx); // wakes the caller
            r
        });
        while let Err(RecvTimeoutError::Timeout) = rx.recv_timeout(TICK_INTERVAL) {
            let fraction = opts
                .time
                .map_or(0.0, |t| (start.elapsed().as_secs_f64() / t).clamp(0.0, 1.0));
            let info = json!({"phase": PHASE});
            if !sink(Event::Progress { fraction, info }) {
                cancel.store(true, Ordering::Relaxed);
            }
        }
        worker.join().map_err(|p| {
            Error::Runtime(format!(
                "internal error while building the BVH: {}",
                panic_message(p)
            ))
        })?
    })
}

/// Whether a build error is the cancellation (an empty, cancelled render, not an error).
pub(super) fn was_cancelled(e: &Error, cancel: &AtomicBool) -> bool {
    cancel.load(Ordering::Relaxed) && e.to_string() == CANCELLED
}

/// The output of a render cancelled during its build: a transparent black image (and
/// AOVs) of the crop's size, 0 samples, `cancelled` set.
pub(super) fn cancelled_output(opts: &RenderOptions, crop: Rect, build_secs: f64) -> RenderOutput {
    let n = crop.area();
    let aovs = [("albedo", 3), ("normal", 3), ("depth", 1), ("variance", 3)]
        .into_iter()
        .map(|(name, c)| (name.to_string(), c, vec![0.0f32; n * c]))
        .collect();
    let report = json!({
        "method": opts.method,
        "size": [opts.width, opts.height],
        "crop": [crop.x, crop.y, crop.w, crop.h],
        "seed": opts.seed,
        "spp": 0,
        "spp_max": 0,
        "passes": 0,
        "seconds": {"build": build_secs, "render": 0.0, "total": build_secs},
        "rays": {"total": 0, "per_second": 0.0},
        "memory_peak_bytes": crate::alloc::peak_bytes(),
        "bad_samples": 0,
        "method_stats": {},
        "cancelled": true,
        "warnings": [format!("{CANCELLED}: the image is empty")],
        "error_estimate": null,
    });
    RenderOutput {
        width: crop.w,
        height: crop.h,
        rgba: vec![0.0; n * 4],
        aovs,
        report,
    }
}
