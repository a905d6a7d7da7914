//! Photon tracing: paths from the lights (chosen by power, every light type
//! including delta lights, the sun and the environment, emitted with
//! `Light::sample_le`), Russian roulette by the sampled scattering albedo,
//! photons stored only where the surface has a non-delta BSDF component.
//!
//! Photon `i` draws its numbers from sample index `i` of one Sobol stream
//! (low-discrepancy over photons); chunks of photons are traced in parallel
//! and concatenated in chunk order, so the stored photons are a function of
//! (first index, count, seed) only.

use super::kdtree::Positioned;
use crate::Result;
use crate::Rgb;
use crate::bsdf::Transport;
use crate::budget::Watch;
use crate::budget::memory::try_vec;
use crate::lpe::{Symbol, Symbols};
use crate::sampling::sampler::SamplerKind;
use crate::sampling::{PixelSampler, Sampler, dims};
use crate::transport::roulette::survival_by_albedo;
use crate::transport::{ShadingPoint, sample_bsdf, start_light_path};
use crate::world::RenderScene;
use glam::Vec3;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A photon stored at a non-specular surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Photon {
    pub p: Vec3,
    /// Unit direction back toward where the photon came from.
    pub wi: Vec3,
    /// Geometric normal on the side the photon arrived from.
    pub n: Vec3,
    /// Flux carried (W), before dividing by the number of emitted paths.
    pub power: Rgb,
    /// Scattering events between the light and this point (0: direct).
    pub bounces: u16,
    /// Every scattering before this point was a delta (specular) lobe.
    pub specular_chain: bool,
    /// Its path's scattering vertices, the most recent first, and whether it left a light at
    /// infinity (the flag): light passes classify it by them (recorded only when
    /// [`TraceOptions::history`] asks).
    pub history: Symbols,
}

impl Positioned for Photon {
    #[inline]
    fn position(&self) -> Vec3 {
        self.p
    }
}

/// Which photons a trace stores.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Keep {
    /// Every non-specular hit (the global map of `pm`).
    All,
    /// Every non-specular hit after at least one bounce (direct light is
    /// next-event estimation's: `ppm`, `sppm`).
    Indirect,
    /// Paths L S+ D only (the caustic map); the walk stops at its first
    /// non-specular hit.
    Caustic,
}

#[derive(Clone, Copy, Debug)]
pub struct TraceOptions {
    pub sampler: SamplerKind,
    pub seed: u64,
    /// Maximum scattering events of a photon path (−1: unbounded, capped at
    /// [`HARD_MAX_BOUNCES`]).
    pub max_bounces: i64,
    /// Distinguishes independent photon sets traced with the same seed.
    pub stream: u64,
    /// Record each photon's path ([`Photon::history`], for light passes); else it stays empty.
    pub history: bool,
}

/// Safety cap on photon path length (a photon trapped in lossless glass).
pub const HARD_MAX_BOUNCES: usize = 1024;
/// Photons per parallel chunk.
const CHUNK: u64 = 4096;
/// The sampler "pixel" id base of photon streams.
pub const PHOTON_STREAM: u64 = 0x5048_0000_0000_0000;

/// Photons of one trace and its counters.
#[derive(Clone, Debug, Default)]
pub struct PhotonBatch {
    pub photons: Vec<Photon>,
    /// Paths emitted (the normalisation of every estimate from this batch).
    pub emitted: u64,
    pub rays: u64,
    /// Photons dropped because their power was not finite.
    pub bad: u64,
}

impl PhotonBatch {
    pub fn append(&mut self, o: PhotonBatch) {
        self.photons.extend(o.photons);
        self.emitted += o.emitted;
        self.rays += o.rays;
        self.bad += o.bad;
    }
}

/// Trace photon paths `first .. first + count` and keep what `keep` asks for.
pub fn trace_photons(
    scene: &RenderScene,
    first: u64,
    count: u64,
    keep: Keep,
    opts: &TraceOptions,
) -> PhotonBatch {
    trace_photons_until(scene, first, count, keep, opts, &AtomicBool::new(false))
}

/// [`trace_photons`], leaving out the chunks not started when `cancel` is
/// set (the batch's `emitted` counts only the paths traced, so its
/// estimates stay normalised).
pub fn trace_photons_until(
    scene: &RenderScene,
    first: u64,
    count: u64,
    keep: Keep,
    opts: &TraceOptions,
    cancel: &AtomicBool,
) -> PhotonBatch {
    let watch = Watch::cancel_only(cancel);
    // no memory limit: never an error
    trace_photons_watched(scene, first, count, keep, opts, &watch).unwrap_or_default()
}

/// Bytes a stored photon costs at the peak of a trace and its kd-tree build (the chunks'
/// photons and their concatenation, then the tree's node and axis).
pub const PEAK_BYTES_PER_PHOTON: u64 = 2 * std::mem::size_of::<Photon>() as u64 + 17;

/// [`trace_photons`] under a [`Watch`]: the first chunk is traced alone as a probe, and
/// the photons the whole trace would store (its photons per path × `count`) are checked
/// against the memory budget before the rest is traced — over it, an error naming the
/// phase (`watch`'s name), the estimate and `max_memory`. The other chunks run while the
/// watch allows (deadline, cancel; leaving out the chunks not started, `emitted` counting
/// only the paths traced), tick its progress, and stop with the same error should the
/// photons stored outgrow the budget after all.
pub fn trace_photons_watched(
    scene: &RenderScene,
    first: u64,
    count: u64,
    keep: Keep,
    opts: &TraceOptions,
    watch: &Watch,
) -> Result<PhotonBatch> {
    let chunks = count.div_ceil(CHUNK);
    let chunk = |c: u64| {
        let begin = first + c * CHUNK;
        let end = (begin + CHUNK).min(first + count);
        let mut b = PhotonBatch {
            emitted: end - begin,
            ..Default::default()
        };
        for i in begin..end {
            // long paths (a closed box of albedo 1) make a chunk slow: look every 64 paths
            if (i - begin) % 64 == 0 && i > begin && watch.stop() {
                b.emitted = i - begin;
                break;
            }
            trace_one(scene, i, keep, opts, &mut b);
        }
        b
    };
    if chunks == 0 || watch.stop() {
        return Ok(PhotonBatch::default());
    }
    let probe = chunk(0);
    let per_path = probe.photons.len() as f64 / probe.emitted.max(1) as f64;
    let estimate = (per_path * count as f64 * PEAK_BYTES_PER_PHOTON as f64).min(u64::MAX as f64);
    let what = || format!("{}: {} photon paths", watch.name(), count);
    let how = format!(
        "{per_path:.2} stored photons per path (measured on the first {}) × {PEAK_BYTES_PER_PHOTON} B",
        probe.emitted
    );
    watch
        .memory
        .check(&what(), estimate as u64, &how, "lower the photon count")?;
    let stored = AtomicU64::new(probe.photons.len() as u64);
    let over = AtomicBool::new(false);
    let done = AtomicU64::new(1);
    let rest: Vec<PhotonBatch> = (1..chunks)
        .into_par_iter()
        .map(|c| {
            if over.load(Ordering::Relaxed) || watch.stop() {
                return PhotonBatch::default();
            }
            let b = chunk(c);
            let now = stored.fetch_add(b.photons.len() as u64, Ordering::Relaxed);
            // what is stored now is copied once more below
            if !watch
                .memory
                .fits(now * std::mem::size_of::<Photon>() as u64)
            {
                over.store(true, Ordering::Relaxed);
            }
            watch.tick(done.fetch_add(1, Ordering::Relaxed) + 1, chunks);
            b
        })
        .collect();
    let total = stored.load(Ordering::Relaxed);
    if over.load(Ordering::Relaxed) {
        return Err(watch.memory.over(
            &what(),
            total.saturating_mul(PEAK_BYTES_PER_PHOTON),
            "more photons stored per path than the first chunk showed",
            "lower the photon count",
        ));
    }
    let mut out = PhotonBatch {
        photons: try_vec(total as usize, &what())?,
        ..Default::default()
    };
    out.append(probe);
    for p in rest {
        out.append(p);
    }
    Ok(out)
}

fn trace_one(scene: &RenderScene, i: u64, keep: Keep, opts: &TraceOptions, out: &mut PhotonBatch) {
    let mut sampler = PixelSampler::new(
        opts.sampler,
        PHOTON_STREAM ^ opts.stream.wrapping_mul(0x1_0000_0000) ^ (i >> 32),
        i as u32,
        opts.seed,
    );
    trace_path(scene, &mut sampler, keep, opts, out);
}

/// Trace one photon path drawing its numbers from `sampler` (from its current dimension on:
/// the light's at 0, then [`dims::walk_vertex`] blocks), storing what `keep` asks for in
/// `out` (its `rays` and `bad` counted; `emitted` is the caller's). A primary-sample-space
/// sampler drives it for Metropolis photon tracing.
pub fn trace_path<S: Sampler>(
    scene: &RenderScene,
    sampler: &mut S,
    keep: Keep,
    opts: &TraceOptions,
    out: &mut PhotonBatch,
) {
    let ul = sampler.next_1d();
    let up = sampler.next_2d();
    let ud = sampler.next_2d();
    let Some(start) = start_light_path(scene, ul, up, ud) else {
        return;
    };
    let mut beta = start.beta();
    let mut o = start.origin;
    let mut d = start.es.dir;
    let max_bounces = if opts.max_bounces < 0 {
        HARD_MAX_BOUNCES
    } else {
        (opts.max_bounces as usize).min(HARD_MAX_BOUNCES)
    };
    let mut bounces = 0usize;
    let mut specular_chain = true;
    let mut history = Symbols::new(start.infinite);
    // Light Path's depths on a light path (from the light, Ray Depth from 1)
    let mut depth = crate::shader::nodes::view::PathDepth::OFF_CAMERA;
    loop {
        out.rays += 1;
        let Some(mut si) = scene.intersect(o, d, f32::INFINITY, crate::scene::RayKind::Diffuse)
        else {
            return;
        };
        si.on_path(depth);
        // an analytic light's shape absorbs
        let Some(m) = si.material else { return };
        let bsdf = scene.bsdf_at(m, si.uv, si.hit);
        if bsdf.has_smooth() {
            let store = match keep {
                Keep::All => true,
                Keep::Indirect => bounces > 0,
                Keep::Caustic => bounces > 0 && specular_chain,
            };
            if store {
                if beta.is_finite() {
                    let n = if si.ng.dot(-d) >= 0.0 { si.ng } else { -si.ng };
                    out.photons.push(Photon {
                        p: si.p,
                        wi: -d,
                        n,
                        power: beta,
                        bounces: bounces.min(u16::MAX as usize) as u16,
                        specular_chain: bounces > 0 && specular_chain,
                        history,
                    });
                } else {
                    out.bad += 1;
                }
            }
            if keep == Keep::Caustic {
                return; // nothing after a diffuse vertex is a caustic path
            }
        }
        if bounces >= max_bounces || bsdf.is_black() {
            return;
        }
        sampler.set_dimension(dims::walk_vertex(dims::LIGHT_START, bounces));
        let x = ShadingPoint::new(&si, &bsdf, d);
        let uc = sampler.next_1d();
        let u = sampler.next_2d();
        let Some(s) = sample_bsdf(&x, uc, u, Transport::Importance) else {
            return;
        };
        let (w, wi, bs) = (s.weight, s.wi, s.bs);
        depth = s.depth_after(&x);
        // Russian roulette by the scattering albedo of this bounce: the
        // surviving photon keeps (about) its power
        let q = survival_by_albedo(w);
        if !(q > 0.0) || sampler.next_1d() >= q {
            return;
        }
        beta *= w / q;
        if !beta.is_finite() {
            out.bad += 1;
            return;
        }
        specular_chain &= bs.delta;
        if opts.history {
            history.push_front(Symbol::scatter(
                bsdf.sampled_lobe(x.wo, uc, bs.delta),
                x.wo.z * bs.wi.z < 0.0,
            ));
        }
        o = si.spawn(wi);
        d = wi;
        bounces += 1;
    }
}
