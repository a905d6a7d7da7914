//! The driver for per-pixel methods: progressive passes over tiles.
//!
//! Pass k renders samples [s_k, s_k+n_k) of every pixel; tiles run in parallel,
//! each into its own buffer, and are merged into the film in tile order, so
//! the image is the same for any thread count. Sample values depend only on
//! (pixel, sample index, dimension, seed). With a time budget, passes continue
//! while the next one is predicted to fit. Cancellation stops starting new
//! tiles; finished tiles are kept (the film counts samples per pixel). Past the time
//! budget's deadline, or once cancelled, a running tile stops before its next pixel and
//! keeps the pixels it finished (so a budget holds even when one pass is too long).

use super::{Context, Event, Stats};
use crate::film::passes::PassSample;
use crate::film::tile::make_tiles;
use crate::film::{Film, PixelSample, Splat, TileBuffer};
use crate::sampling::Sampler;
use glam::UVec2;
use rayon::prelude::*;
use serde_json::json;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One camera sample to render: full-frame pixel `px`, its `sampler` positioned at
/// dimension 0 (any [`Sampler`]: the per-pixel one here, a primary-sample-space one under
/// Metropolis), the worker's counters, and `splats` for contributions to other pixels (the
/// film normalises them by W·H / number of camera samples: one light path per camera
/// sample).
pub struct SampleJob<'a, S: Sampler> {
    pub ctx: &'a Context<'a>,
    pub px: UVec2,
    pub sampler: &'a mut S,
    pub stats: &'a mut Stats,
    pub splats: &'a mut Vec<Splat>,
    /// The sample's light-pass contributions (empty without passes), cleared before it.
    pub passes: &'a mut PassSample,
}

pub trait PixelIntegrator: Sync {
    /// The radiance (and AOVs) of one camera sample.
    fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample;
}

/// The pass sizes: 1, 1, 2, 4, … capped at 16 samples per pass.
fn next_pass_size(pass: u32) -> u32 {
    if pass == 0 {
        1
    } else {
        (1u32 << (pass - 1)).min(16)
    }
}

pub fn run_pixels<P: PixelIntegrator>(integ: &P, ctx: &Context, film: &mut Film) -> Stats {
    let target = ctx.target_spp();
    let mut stats = Stats::default();
    let mut done_spp = 0u32;
    let mut pass = 0u32;
    let mut last_pass_secs_per_spp = 0.0f64;
    // adaptive sampling: the pixels still taking samples (crop index), and how many after
    // each pass
    let mut active = vec![true; film.crop.area()];
    let mut active_counts: Vec<usize> = Vec::new();
    while done_spp < target && !ctx.cancelled() {
        let n = next_pass_size(pass).min(target - done_spp);
        if !ctx.pass_fits(pass, last_pass_secs_per_spp * n as f64) {
            break;
        }
        let t0 = std::time::Instant::now();
        let samples = PassSamples {
            first: done_spp,
            n,
            pass,
            target,
        };
        let (st, complete) = run_pixel_pass(integ, ctx, film, samples, Some(&active));
        stats.add(&st);
        if !complete {
            break;
        }
        done_spp += n;
        pass += 1;
        last_pass_secs_per_spp = t0.elapsed().as_secs_f64() / n as f64;
        film.push_error_point(ctx.elapsed(), done_spp);
        if ctx.target_reached(film) {
            break;
        }
        if let Some((threshold, min_spp)) = ctx.adaptive
            && done_spp >= min_spp
        {
            let still = super::adaptive::update_active(film, &mut active, threshold);
            active_counts.push(still);
            if still == 0 {
                break;
            }
        }
    }
    if ctx.adaptive.is_some() {
        stats.method.insert(
            "adaptive".into(),
            json!({"active_pixels_after_passes": active_counts, "samples": film.total_samples()}),
        );
    }
    stats.passes = pass;
    stats
}

/// The samples one pass renders in every pixel: [first, first + n), pass number `pass`
/// of a render aiming at `target` samples per pixel (for progress).
#[derive(Clone, Copy, Debug)]
pub struct PassSamples {
    pub first: u32,
    pub n: u32,
    pub pass: u32,
    pub target: u32,
}

/// One pass over every tile (over the pixels `active` allows, crop index; None: all),
/// merged into `film` in tile order: its counters, and whether it finished (false:
/// cancelled; the finished tiles are kept).
pub fn run_pixel_pass<P: PixelIntegrator>(
    integ: &P,
    ctx: &Context,
    film: &mut Film,
    samples: PassSamples,
    active: Option<&[bool]>,
) -> (Stats, bool) {
    let PassSamples {
        first: done_spp,
        n,
        pass,
        target,
    } = samples;
    let crop = film.crop;
    let full_w = film.full_width as u64;
    let tiles = make_tiles(crop.w, crop.h, ctx.tile_size);
    let n_passes = ctx.passes.map_or(0, |p| p.len());
    let mut stats = Stats::default();
    let finished = AtomicUsize::new(0);
    let watch = ctx.watch("pixels");
    let cut = std::sync::atomic::AtomicBool::new(false);
    let film_ref: &Film = film;
    let results: Vec<Option<(TileBuffer, Stats)>> = tiles
        .par_iter()
        .map(|tile| {
            if ctx.cancelled() {
                return None;
            }
            let mut buf = TileBuffer::with_passes(*tile, n_passes);
            let mut st = Stats::default();
            let mut splats: Vec<Splat> = Vec::new();
            let mut passes = PassSample::new(n_passes);
            'rows: for y in 0..tile.h {
                for x in 0..tile.w {
                    // past the deadline or cancelled: the pixels done are kept
                    if watch.stop() {
                        cut.store(true, Ordering::Relaxed);
                        break 'rows;
                    }
                    if active.is_some_and(|a| !a[((tile.y + y) * crop.w + tile.x + x) as usize]) {
                        continue;
                    }
                    let px = UVec2::new(crop.x + tile.x + x, crop.y + tile.y + y);
                    let pid = px.y as u64 * full_w + px.x as u64;
                    for s in done_spp..done_spp + n {
                        let mut sampler = ctx.sample_sampler(pid, s);
                        let mut ps = integ.sample(SampleJob {
                            ctx,
                            px,
                            sampler: &mut sampler,
                            stats: &mut st,
                            splats: &mut splats,
                            passes: &mut passes,
                        });
                        // the splats' pass values (one set per splat, if the method gave them)
                        let sv = std::mem::take(&mut passes.splat_values);
                        if !ps.radiance.is_finite() || ps.radiance.min_element() < 0.0 {
                            st.bad_samples += 1;
                            ps.radiance = glam::Vec3::ZERO;
                        } else if n_passes > 0 && passes.is_finite() {
                            buf.add_passes(x, y, &passes);
                        }
                        if n_passes > 0 {
                            passes.clear();
                        }
                        if !ps.albedo.is_finite() || !ps.normal.is_finite() {
                            ps.albedo = glam::Vec3::ZERO;
                            ps.normal = glam::Vec3::ZERO;
                        }
                        if ps.depth.is_some_and(|d| !d.is_finite()) {
                            ps.depth = None;
                        }
                        buf.add(x, y, &ps, s);
                        let per = if n_passes > 0 && sv.len() == n_passes * splats.len() {
                            n_passes
                        } else {
                            0
                        };
                        for (j, sp) in splats.drain(..).enumerate() {
                            if !sp.value.is_finite() || sp.value.min_element() < 0.0 {
                                st.bad_samples += 1;
                            } else {
                                let pv = &sv[j * per..(j + 1) * per];
                                let pv = if pv.iter().all(|v| v.is_finite()) { pv } else { &[] };
                                buf.add_splat_with(film_ref, sp, s, pv);
                            }
                        }
                        passes.splat_values = sv;
                        passes.splat_values.clear();
                    }
                }
            }
            let rgba = film_ref.rgba_rect(*tile, Some(&buf));
            ctx.send(Event::Tile { x: crop.x + tile.x, y: crop.y + tile.y, w: tile.w, h: tile.h, rgba });
            let k = finished.fetch_add(1, Ordering::Relaxed) + 1;
            let done = done_spp as f64 + n as f64 * k as f64 / tiles.len() as f64;
            ctx.send(Event::Progress {
                fraction: ctx.progress(done, target, film_ref),
                info: json!({"pass": pass, "spp": done_spp, "pass_spp": n, "tiles_done": k, "tiles": tiles.len()}),
            });
            Some((buf, st))
        })
        .collect();
    for (buf, st) in results.iter().flatten() {
        film.merge(buf);
        stats.add(st);
    }
    // one light path per camera sample (methods that splat)
    let samples = film.total_samples();
    if samples > 0 {
        film.splat_scale = film.full_width as f64 * film.full_height as f64 / samples as f64;
    }
    film.half_paths = film.half_samples();
    let complete = results.iter().all(|r| r.is_some()) && !cut.load(Ordering::Relaxed);
    (stats, complete)
}
