//! The shadow catcher (Blender's Object ▸ Visibility ▸ Shadow Catcher) for `pt`, as Cycles
//! defines it. A camera sample whose first hit is a catcher is traced twice from the same
//! sample numbers: in the scene as it is (L, the catcher lit and shadowed by everything) and
//! in the scene's second view where only catchers exist (L₀, lit as if the other objects
//! were absent). Per pixel:
//!
//! - Shadow Catcher pass S = ΣL / ΣL₀ over the catcher samples (1 where L₀ is 0), seen
//!   over white by the pixel's opacity: S' = (1 − α) + α·S;
//! - the matte: the samples whose first hit is another object (colour; a catcher sample or a
//!   ray that escapes counts as transparent), opacity α_m; alpha of the result
//!   α' = (1 − α_m)(1 − mean(S')) + α_m;
//! - Film Transparent: (matte, α'); otherwise matte + B·(1 − α'), opaque, with B the world
//!   seen along the camera rays (also behind the catcher) — Cycles' approximate shadow
//!   catcher, which is what a Blender user sees in Combined.
//!
//! Sums are fixed point (integers), so the image does not depend on the thread count.
//! Pixels no catcher sample reached keep the film's own value.

use super::{FirstHit, PathTracer};
use crate::Result;
use crate::Rgb;
use crate::film::{Film, PixelSample, Rect};
use crate::integrators::pixel::{PixelIntegrator, SampleJob, run_pixels};
use crate::integrators::{Context, Event, Stats};
use crate::sampling::Sampler;
use crate::transport::{PrevVertex, camera_ray, escaped_radiance};
use crate::world::RenderScene;
use glam::UVec2;
use serde_json::json;
use std::sync::atomic::{AtomicU64, Ordering};

/// Fixed-point scale of the sums.
const SCALE: f64 = (1u64 << 24) as f64;

fn fixed(v: f32) -> u64 {
    if v.is_finite() {
        (v as f64 * SCALE).clamp(0.0, 1e18) as u64
    } else {
        0
    }
}

/// Per crop pixel: matte, caught (L), free (L₀) and background colours; transparent
/// samples of the matte and of the combined image; catcher samples; all samples.
struct Sums {
    crop: Rect,
    rgb: [Vec<AtomicU64>; 4],
    matte_transparent: Vec<AtomicU64>,
    transparent: Vec<AtomicU64>,
    catcher: Vec<AtomicU64>,
    samples: Vec<AtomicU64>,
}

const MATTE: usize = 0;
const CAUGHT: usize = 1;
const FREE: usize = 2;
const BACKGROUND: usize = 3;

impl Sums {
    fn new(crop: Rect) -> Sums {
        let n = crop.area();
        let z = |k: usize| (0..k).map(|_| AtomicU64::new(0)).collect::<Vec<_>>();
        Sums {
            crop,
            rgb: [z(3 * n), z(3 * n), z(3 * n), z(3 * n)],
            matte_transparent: z(n),
            transparent: z(n),
            catcher: z(n),
            samples: z(n),
        }
    }

    fn index(&self, px: UVec2) -> Option<usize> {
        let c = self.crop;
        (px.x >= c.x && px.y >= c.y && px.x < c.x + c.w && px.y < c.y + c.h)
            .then(|| ((px.y - c.y) * c.w + (px.x - c.x)) as usize)
    }

    fn add_rgb(&self, which: usize, i: usize, v: Rgb) {
        for c in 0..3 {
            self.rgb[which][3 * i + c].fetch_add(fixed(v[c]), Ordering::Relaxed);
        }
    }

    fn add(v: &[AtomicU64], i: usize, x: f32) {
        v[i].fetch_add(fixed(x), Ordering::Relaxed);
    }

    fn rgb(&self, which: usize, i: usize) -> [f64; 3] {
        [0, 1, 2].map(|c| self.rgb[which][3 * i + c].load(Ordering::Relaxed) as f64 / SCALE)
    }

    fn get(v: &[AtomicU64], i: usize) -> f64 {
        v[i].load(Ordering::Relaxed) as f64 / SCALE
    }
}

struct Pass<'a> {
    pt: &'a PathTracer,
    view: RenderScene<'a>,
    sums: Sums,
}

impl PixelIntegrator for Pass<'_> {
    fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample {
        let SampleJob {
            ctx,
            px,
            sampler,
            stats,
            splats,
            passes,
        } = job;
        let (out, first) = self.pt.trace(
            SampleJob {
                ctx,
                px,
                sampler: &mut *sampler,
                stats: &mut *stats,
                splats: &mut *splats,
                passes: &mut *passes,
            },
            None,
        );
        let Some(i) = self.sums.index(px) else {
            return out;
        };
        let s = &self.sums;
        Sums::add(&s.samples, i, 1.0);
        match first {
            FirstHit::Catcher => {
                let (free, _) = self.pt.trace(
                    SampleJob {
                        ctx,
                        px,
                        sampler: &mut *sampler,
                        stats: &mut *stats,
                        splats,
                        passes,
                    },
                    Some(&self.view),
                );
                s.add_rgb(CAUGHT, i, out.radiance);
                s.add_rgb(FREE, i, free.radiance);
                // the world behind the catcher, for an opaque film's composite
                let scene = ctx.scene;
                if !scene.film.transparent {
                    let ray = camera_ray(scene, px.as_vec2(), sampler);
                    let bg = escaped_radiance(scene, ray.o, ray.d, PrevVertex::default());
                    s.add_rgb(BACKGROUND, i, bg);
                }
                Sums::add(&s.catcher, i, 1.0);
                Sums::add(&s.matte_transparent, i, 1.0);
            }
            FirstHit::Escaped => {
                s.add_rgb(BACKGROUND, i, out.radiance);
                Sums::add(&s.matte_transparent, i, 1.0);
                Sums::add(&s.transparent, i, 1.0);
            }
            FirstHit::Other => {
                s.add_rgb(MATTE, i, out.radiance);
                Sums::add(&s.matte_transparent, i, out.transparency);
                Sums::add(&s.transparent, i, out.transparency);
            }
        }
        out
    }
}

impl Sums {
    /// Pixel `i`'s composite (RGBA) and Shadow Catcher pass, None without catcher samples.
    fn composite(&self, i: usize, transparent_film: bool) -> Option<([f32; 4], [f32; 3])> {
        let catcher = Sums::get(&self.catcher, i);
        let total = Sums::get(&self.samples, i);
        if catcher == 0.0 || total == 0.0 {
            return None;
        }
        let (caught, free) = (self.rgb(CAUGHT, i), self.rgb(FREE, i));
        let alpha = (1.0 - Sums::get(&self.transparent, i) / total).clamp(0.0, 1.0);
        let sc = [0, 1, 2].map(|c| {
            let ratio = if free[c] > 0.0 {
                caught[c] / free[c]
            } else {
                1.0
            };
            (1.0 - alpha) + alpha * ratio
        });
        let alpha_m = (1.0 - Sums::get(&self.matte_transparent, i) / total).clamp(0.0, 1.0);
        let mean = ((sc[0] + sc[1] + sc[2]) / 3.0).clamp(0.0, 1.0);
        let alpha_out = (1.0 - alpha_m) * (1.0 - mean) + alpha_m;
        let (matte, bg) = (self.rgb(MATTE, i), self.rgb(BACKGROUND, i));
        let mut px = [0.0f32; 4];
        for c in 0..3 {
            let m = matte[c] / total;
            px[c] = if transparent_film {
                m as f32
            } else {
                (m + bg[c] / total * (1.0 - alpha_out)) as f32
            };
        }
        px[3] = if transparent_film {
            alpha_out as f32
        } else {
            1.0
        };
        Some((px, sc.map(|v| v as f32)))
    }
}

/// Render with shadow catchers: `pt`'s passes, their tiles composited on the way to the
/// caller (a forwarding thread between the pixel driver and the caller's channel), then the
/// composite (module doc) as the final image and the `shadow_catcher` AOV.
pub fn render(pt: &PathTracer, ctx: &Context, film: &mut Film) -> Result<Stats> {
    let scene = ctx.scene;
    let transparent_film = scene.film.transparent;
    let pass = Pass {
        pt,
        view: scene.catchers_only(),
        sums: Sums::new(film.crop),
    };
    let (tx, rx) = std::sync::mpsc::channel::<Event>();
    let inner = Context {
        scene,
        spp: ctx.spp,
        time: ctx.time,
        seed: ctx.seed,
        sampler: ctx.sampler,
        split_halves: ctx.split_halves,
        target_error: ctx.target_error,
        adaptive: ctx.adaptive,
        passes: ctx.passes,
        tile_size: ctx.tile_size,
        cancel: ctx.cancel,
        start: ctx.start,
        events: tx,
        kept: ctx.kept,
        memory: ctx.memory,
    };
    let sums = &pass.sums;
    let mut stats = std::thread::scope(|sc| {
        sc.spawn(move || {
            for ev in rx {
                ctx.send(match ev {
                    Event::Tile {
                        x,
                        y,
                        w,
                        h,
                        mut rgba,
                    } => {
                        for j in 0..h {
                            for k in 0..w {
                                let Some(i) = sums.index(UVec2::new(x + k, y + j)) else {
                                    continue;
                                };
                                if let Some((px, _)) = sums.composite(i, transparent_film) {
                                    let o = 4 * (j * w + k) as usize;
                                    rgba[o..o + 4].copy_from_slice(&px);
                                }
                            }
                        }
                        Event::Tile { x, y, w, h, rgba }
                    }
                    other => other,
                });
            }
        });
        let st = run_pixels(&pass, &inner, film);
        drop(inner); // closes the channel: the forwarding thread ends
        st
    });
    let n = film.crop.area();
    let mut rgba = film.rgba();
    let mut shadow = vec![1.0f32; 3 * n];
    let mut pixels = 0u64;
    for i in 0..n {
        if let Some((px, sc)) = sums.composite(i, transparent_film) {
            pixels += 1;
            rgba[4 * i..4 * i + 4].copy_from_slice(&px);
            shadow[3 * i..3 * i + 3].copy_from_slice(&sc);
        }
    }
    film.final_rgba = Some(rgba);
    film.extra_aovs
        .push(("shadow_catcher".to_string(), 3, shadow));
    stats
        .method
        .insert("shadow_catcher_pixels".into(), json!(pixels));
    Ok(stats)
}
