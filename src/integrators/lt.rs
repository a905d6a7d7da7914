//! `lt`: light tracing. Paths start on the lights (chosen by power, every
//! light type and the environment); every vertex that can be connected is
//! joined to the lens and splatted. Sees caustics directly (L S+ D E); cannot
//! see what a camera ray would hit directly through a specular chain, nor
//! the environment directly. Light paths run in fixed-size chunks, each
//! into its own splat list, merged in chunk order: same seed, same image at
//! any thread count.

use super::{Context, Integrator, Stats};
use crate::film::Film;
use crate::film::passes::PassSample;
use crate::film::tile::make_tiles;
use crate::method_params;
use crate::sampling::Sampler;
use crate::sampling::dims;
use crate::subpath::passes::joined_to_lens;
use crate::subpath::{Limits, RouletteScale, Strategy, Vertex, connect, light_subpath};
use crate::{Error, Result, Rgb};
use rayon::prelude::*;
use serde_json::json;

method_params! {
    /// Light tracing.
    pub struct LtParams {
        /// Maximum path length in segments (Mitsuba convention): -1 unbounded.
        max_depth: i64 = -1, [Some(-1.0), Some(100000.0)];
        /// Subpath length (bounces) from which Russian roulette may end a path.
        rr_depth: i64 = 5, [Some(1.0), Some(100000.0)];
    }
}

pub struct LightTracer {
    p: LtParams,
}

/// A chunk's splats (crop pixel, value), the parity of each one's light path, the splats'
/// light-pass values (one per pass, in splat order; empty without passes), counters and
/// the number of paths traced.
type ChunkResult = (Vec<(u32, [f32; 3])>, Vec<u8>, Vec<Rgb>, Stats, u64);

/// Light paths per chunk (the unit of parallel work and of ordered merging).
const CHUNK: u64 = 8192;
/// The sampler "pixel" id of the light-path stream.
const STREAM: u64 = 0x4c54_0000_0000;

impl LightTracer {
    pub fn new(p: LtParams) -> Self {
        LightTracer { p }
    }
}

impl Integrator for LightTracer {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        let scene = ctx.scene;
        if scene.camera.is_delta_direction() {
            return Err(Error::Invalid(
                "lt: an orthographic camera cannot be reached from the lights (its directions are a delta); use pt or bdpt"
                    .into(),
            ));
        }
        let pixels = film.full_width as u64 * film.full_height as u64;
        let target_spp = ctx.target_spp();
        let max_light = if self.p.max_depth < 0 {
            usize::MAX
        } else {
            self.p.max_depth as usize
        };
        let rr = self.p.rr_depth as usize;
        let mut stats = Stats::default();
        let mut done_paths = 0u64;
        let mut done_spp = 0u32;
        let mut pass = 0u32;
        let mut secs_per_spp = 0.0f64;
        let tiles = make_tiles(film.crop.w, film.crop.h, ctx.tile_size);
        while done_spp < target_spp && !ctx.cancelled() {
            let n = if pass == 0 {
                1
            } else {
                (1u32 << (pass - 1)).min(16)
            }
            .min(target_spp - done_spp);
            if !ctx.pass_fits(pass, secs_per_spp * n as f64) {
                break;
            }
            let t0 = std::time::Instant::now();
            let paths = n as u64 * pixels;
            let chunks = paths.div_ceil(CHUNK);
            let film_ref: &Film = film;
            let results: Vec<Option<ChunkResult>> = (0..chunks)
                .into_par_iter()
                .map(|c| {
                    if ctx.cancelled() {
                        return None;
                    }
                    let mut st = Stats::default();
                    let mut out = Vec::new();
                    let mut half: Vec<u8> = Vec::new();
                    let mut pass_values: Vec<Rgb> = Vec::new();
                    let mut pass_sample = PassSample::new(ctx.passes.map_or(0, |p| p.len()));
                    let mut path: Vec<Vertex> = Vec::new();
                    let begin = done_paths + c * CHUNK;
                    let end = (begin + CHUNK).min(done_paths + paths);
                    for i in begin..end {
                        let mut sampler = ctx.sample_sampler(STREAM + (i >> 32), i as u32);
                        let lim = Limits {
                            max_vertices: max_light,
                            rr_depth: rr,
                            rr_scale: RouletteScale::Absolute,
                        };
                        light_subpath(scene, (&mut sampler, 0), lim, &mut path, &mut st);
                        for s in 1..=path.len() {
                            if self.p.max_depth >= 0 && s as i64 > self.p.max_depth {
                                break;
                            }
                            let st_ = Strategy { s, t: 1 };
                            let dim = dims::LT_CONNECTIONS + dims::CONNECTION * s as u32;
                            // pure light tracing: every contribution comes through t = 1 (weight 1)
                            if let Some((film_pos, value, lens)) =
                                connect_unweighted(ctx, &path, st_, &mut sampler, dim, &mut st)
                            {
                                match film_ref.crop_index(film_pos) {
                                    Some(px) if value.is_finite() && value.min_element() >= 0.0 => {
                                        out.push((px, value.to_array()));
                                        half.push((i & 1) as u8);
                                        if let Some(set) = ctx.passes {
                                            let ps = &mut pass_sample;
                                            joined_to_lens(scene, set, &path, s, &lens, value, ps);
                                            pass_values.extend_from_slice(&ps.values);
                                        }
                                    }
                                    Some(_) => st.bad_samples += 1,
                                    None => {}
                                }
                            }
                        }
                    }
                    Some((out, half, pass_values, st, end - begin))
                })
                .collect();
            let mut traced = 0u64;
            let k = ctx.passes.map_or(0, |p| p.len());
            for (splats, half, values, st, paths) in results.iter().flatten() {
                film.add_splat_list(splats);
                film.add_half_splats(splats, |j| half[j]);
                if k > 0 {
                    for (j, (px, _)) in splats.iter().enumerate() {
                        film.passes
                            .add_splat(*px as usize, &values[j * k..(j + 1) * k]);
                    }
                }
                stats.add(st);
                traced += paths;
            }
            done_paths += traced;
            if done_paths > 0 {
                film.splat_scale = pixels as f64 / done_paths as f64;
            }
            // light path i goes to half i & 1
            film.half_paths = [done_paths.div_ceil(2), done_paths / 2];
            if results.iter().any(|r| r.is_none()) {
                break;
            }
            done_spp += n;
            pass += 1;
            secs_per_spp = t0.elapsed().as_secs_f64() / n as f64;
            let info = json!({"pass": pass, "spp": done_spp, "light_paths": done_paths});
            if ctx.whole_crop_pass_done(film, &tiles, (done_spp, target_spp), info) {
                break;
            }
        }
        stats.passes = pass;
        film.splat_spp = done_spp;
        stats.method.insert("light_paths".into(), json!(done_paths));
        Ok(stats)
    }

    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }

    fn writes_passes(&self) -> bool {
        true
    }
}

/// The t = 1 connection without MIS (light tracing uses only this strategy).
fn connect_unweighted(
    ctx: &Context,
    path: &[Vertex],
    st: Strategy,
    sampler: &mut impl Sampler,
    dim: u32,
    stats: &mut Stats,
) -> Option<(glam::Vec2, Rgb, Vertex)> {
    let c = connect(ctx.scene, path, &[], st, (sampler, dim), None, stats)?;
    Some((c.film?, c.value, c.sampled?))
}
