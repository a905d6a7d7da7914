//! One pass's virtual point lights: `light_paths` light subpaths (lights chosen by power,
//! every type, the environment and sun included), a VPL at every vertex after the light's
//! own whose BSDF has a non-delta part, carrying the subpath's throughput / `light_paths`
//! and its incoming direction (the vertex's `wo`), so that it reflects with its own BSDF.
//! The light's own vertex is no VPL: real lights are next-event estimation's.

use crate::Result;
use crate::bsdf::Bsdf;
use crate::budget::Watch;
use crate::budget::memory::try_vec;
use crate::light_tree::TreeLight;
use crate::sampling::PixelSampler;
use crate::sampling::sampler::SamplerKind;
use crate::subpath::{Limits, Vertex, VertexKind, light_subpath};
use crate::transport::Stats;
use crate::world::RenderScene;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A virtual point light: the light-subpath vertex (its `beta` already divided by the
/// number of light paths), its BSDF, and its path length from the light in segments.
#[derive(Clone, Debug)]
pub struct Vpl {
    pub v: Vertex,
    pub bsdf: Bsdf,
    pub depth: u32,
}

impl Vpl {
    /// Its intensity for the light tree: largest channel of its power × a bound of its BSDF
    /// (albedo / π: exact for Lambertian VPLs, an estimate for glossy ones); a reflecting
    /// VPL emits to the side its light came from (its normal cone), a transmitting one to
    /// both.
    pub fn tree_light(&self) -> TreeLight {
        let reflects = matches!(self.bsdf, Bsdf::Lambert { .. } | Bsdf::Conductor(_));
        let ns = self.v.ns;
        let n = if !reflects {
            glam::Vec3::ZERO
        } else if ns.dot(self.v.wo) >= 0.0 {
            ns
        } else {
            -ns
        };
        TreeLight {
            n,
            p: self.v.p,
            intensity: self.v.beta.max_element() * self.bsdf.albedo().max_element()
                / std::f32::consts::PI,
        }
    }
}

/// Light paths per parallel chunk (merged in chunk order: the same set on any thread count).
const CHUNK: u64 = 64;
/// The sampler "pixel" id of pass 0's light paths (pass k uses `STREAM + k`; the probe of
/// `light_paths` = 0 is pass `u32::MAX`).
const STREAM: u64 = 0x5650_4c00_0000;

/// A chunk's paths traced, VPLs and counters.
type Chunk = (u64, (Vec<Vpl>, Stats));

/// The VPLs of pass `pass`: `paths` light subpaths of at most `max_vertices` vertices (the
/// light's included), Russian roulette from `rr_depth`. Under `watch`: the first chunk is
/// a probe whose VPLs per path × `paths` must fit the memory budget (else an error naming
/// `light_paths`); later chunks run while the watch allows, and a set cut short by the
/// deadline is normalised by the paths traced.
pub fn generate(
    scene: &RenderScene,
    (kind, seed, pass): (SamplerKind, u64, u32),
    paths: u64,
    lim: Limits,
    stats: &mut Stats,
    watch: &Watch,
) -> Result<Vec<Vpl>> {
    if paths == 0 || scene.lights.is_empty() {
        return Ok(Vec::new());
    }
    let chunk = |c: u64| {
        let mut st = Stats::default();
        let mut out = Vec::new();
        let mut path: Vec<Vertex> = Vec::new();
        for i in c * CHUNK..((c + 1) * CHUNK).min(paths) {
            let mut sampler = PixelSampler::new(kind, STREAM + pass as u64, i as u32, seed);
            light_subpath(scene, (&mut sampler, 0), lim, &mut path, &mut st);
            for (depth, v) in path.iter().enumerate().skip(1) {
                if v.kind != VertexKind::Surface {
                    continue;
                }
                let Some(m) = v.material else { continue };
                let bsdf = scene.bsdf_at(m, v.uv, v.hit);
                if !bsdf.has_smooth() || bsdf.is_black() {
                    continue;
                }
                if v.beta.max_element() > 0.0 && v.beta.is_finite() {
                    out.push(Vpl {
                        v: *v,
                        bsdf,
                        depth: depth as u32,
                    });
                }
            }
        }
        (out, st)
    };
    let n_chunks = paths.div_ceil(CHUNK);
    let size = std::mem::size_of::<Vpl>() as u64;
    let first = chunk(0);
    let probe_paths = CHUNK.min(paths);
    let per_path = first.0.len() as f64 / probe_paths as f64;
    let estimate = (per_path * paths as f64 * 2.0 * size as f64).min(u64::MAX as f64) as u64;
    let how = format!("{per_path:.2} VPLs per path (measured on {probe_paths}) × 2 × {size} B");
    let what = format!("vpl: {paths} light paths (`light_paths`)");
    watch
        .memory
        .check(&what, estimate, &how, "lower light_paths or vpls")?;
    let stored = AtomicU64::new(first.0.len() as u64);
    let over = AtomicBool::new(false);
    let done = AtomicU64::new(1);
    let rest: Vec<Option<Chunk>> = (1..n_chunks)
        .into_par_iter()
        .map(|c| {
            if over.load(Ordering::Relaxed) || watch.stop() {
                return None;
            }
            let r = chunk(c);
            let now = stored.fetch_add(r.0.len() as u64, Ordering::Relaxed);
            if !watch.memory.fits(now * size) {
                over.store(true, Ordering::Relaxed);
            }
            watch.tick(done.fetch_add(1, Ordering::Relaxed) + 1, n_chunks);
            Some((((c + 1) * CHUNK).min(paths) - c * CHUNK, r))
        })
        .collect();
    if over.load(Ordering::Relaxed) {
        let bytes = stored.load(Ordering::Relaxed) * 2 * size;
        let how = "more VPLs per path than the first chunk showed";
        return Err(watch.memory.over(&what, bytes, how, "lower light_paths"));
    }
    let mut traced = 0;
    let mut vpls: Vec<Vpl> = try_vec(stored.load(Ordering::Relaxed) as usize, &what)?;
    for (n, (v, st)) in std::iter::once(Some((probe_paths, first)))
        .chain(rest)
        .flatten()
    {
        traced += n;
        vpls.extend(v);
        stats.add(&st);
    }
    // normalised by the paths traced (all of them unless the deadline cut the set short)
    let norm = 1.0 / traced as f32;
    for v in &mut vpls {
        v.v.beta *= norm;
    }
    Ok(vpls)
}
