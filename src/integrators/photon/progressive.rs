//! The progressive photon-mapping loop shared by `ppm` (fixed hit points) and
//! `sppm` (new hit points every pass).
//!
//! A pass is: an eye pass (one new camera path per pixel to its first
//! non-specular vertex; emission seen along the way and direct light there
//! by NEE go into the film as ordinary per-pixel samples, so that part is
//! anti-aliased and converges like `pt`'s), then a photon pass of
//! `photons_per_pass` paths (photons stored only after at least one bounce:
//! direct light is NEE's), a kd-tree over them, and for every hit point the
//! photons M within its radius R and their flux Φ = Σ β f Φp, updated as
//! (Hachisuka et al. 2008)
//!
//!   N' = N + αM,  R' = R √(N' / (N + M)),  τ' = (τ + Φ) R'² / R²
//!
//! (nothing when M = 0), giving the radiance τ / (N_e π R²) with N_e the
//! photon paths emitted so far. In `sppm` the statistics (N, R, τ) belong to
//! the pixel (Hachisuka & Jensen 2009) and the hit point changes every pass
//! (anti-aliasing, glossy surfaces, depth of field): it is the visible point
//! of that pass's camera path. In `ppm` each pixel has `eye_samples` fixed
//! hit points (traced once, jittered in the pixel) with their own
//! statistics; only the photon part is estimated at them. Memory is
//! bounded by pixels × hit points plus one pass of photons.
//!
//! The photon part reaches the film as a splat buffer holding the current
//! estimate (each pass adds the difference to what it showed before), so the
//! image after every pass is exact and deterministic.

use super::metropolis::MetropolisPhotons;
use super::metropolis::visibility::{VisPoint, VisiblePoints};
use super::passes::photon_passes;
use crate::film::passes::PassSample;
use crate::film::tile::make_tiles;
use crate::film::{Film, TileBuffer};
use crate::integrators::{Context, Stats};
use crate::lpe::PathPasses;
use crate::lpe::path::first_surface_colors;
use crate::photon_map::estimate::{PhotonMap, SurfacePoint};
use crate::photon_map::trace::{Keep, TraceOptions, trace_photons_watched};
use crate::sampling::dims;
use crate::sampling::{PixelSampler, Sampler};
use crate::transport::direct_light_unweighted_from;
use crate::transport::passes::direct_passes;
use crate::transport::{EyePath, ShadingPoint, camera_path, camera_path_with};
use crate::{Error, Result, Rgb};
use glam::UVec2;
use rayon::prelude::*;
use serde_json::json;

/// The photon pass's name (progress events, memory-budget errors).
const PHOTON_PHASE: &str = "photon pass (`photons_per_pass`)";

/// Settings common to `ppm` and `sppm`.
#[derive(Clone, Copy, Debug)]
pub struct Progressive {
    pub photons_per_pass: u64,
    pub alpha: f64,
    /// Fraction of the scene radius; 0 = `radius_pixels` pixel footprints at the first hit point.
    pub initial_radius: f64,
    pub radius_pixels: f64,
    pub max_depth: i64,
    /// Fixed hit points per pixel (`ppm`), or None: new ones every pass (`sppm`).
    pub fixed: Option<u32>,
    /// Metropolis photon tracing with this many chains ([`super::metropolis`]), or None:
    /// uniform photon passes.
    pub metropolis_chains: Option<u32>,
}

/// One hit point's (or pixel's) statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HitStats {
    /// Accumulated photon count N.
    pub n: f64,
    /// Radius R (0 = not set yet).
    pub r: f64,
    /// Flux τ (Σ β f Φ, rescaled with the radius).
    pub tau: [f64; 3],
}

impl HitStats {
    /// The progressive update with M new photons of flux Φ; the factor R'²/R² that scaled
    /// τ + Φ (None: no update).
    pub fn update(&mut self, m: u32, phi: Rgb, alpha: f64) -> Option<f64> {
        if m == 0 || !(self.r > 0.0) {
            return None;
        }
        let m = m as f64;
        let n_new = self.n + alpha * m;
        let r_new = self.r * (n_new / (self.n + m)).sqrt();
        let s = (r_new / self.r).powi(2);
        for c in 0..3 {
            self.tau[c] = (self.tau[c] + phi[c] as f64) * s;
        }
        self.n = n_new;
        self.r = r_new;
        Some(s)
    }

    /// τ / (N_e π R²).
    pub fn radiance(&self, emitted: u64) -> [f64; 3] {
        let k = self.radiance_scale(emitted);
        self.tau.map(|t| t * k)
    }

    /// 1 / (N_e π R²) (0 before the first photons or without a radius).
    pub fn radiance_scale(&self, emitted: u64) -> f64 {
        if emitted == 0 || !(self.r > 0.0) {
            return 0.0;
        }
        1.0 / (emitted as f64 * std::f64::consts::PI * self.r * self.r)
    }
}

/// One tile's eye pass: its samples, its new hit points (slot, path), counters.
type TileEyes = (TileBuffer, Vec<(usize, EyePath)>, Stats);

/// Sampler "pixel" salt of ppm's fixed hit points.
const FIXED_STREAM: u64 = 0x4650_0000_0000_0000;

/// Photon stream of the progressive passes.
const STREAM: u64 = 3;

impl Progressive {
    pub fn check(&self, method: &str) -> Result<()> {
        if !(self.alpha > 0.0 && self.alpha <= 1.0) {
            return Err(Error::Invalid(format!(
                "{method}: setting 'alpha' = {} must be in (0, 1]",
                self.alpha
            )));
        }
        Ok(())
    }

    /// Render passes until the sample count or the time budget is reached.
    pub fn run(&self, method: &str, ctx: &Context, film: &mut Film) -> Result<Stats> {
        let scene = ctx.scene;
        let crop = film.crop;
        let full_w = film.full_width as u64;
        let tiles = make_tiles(crop.w, crop.h, ctx.tile_size);
        let k = self.fixed.unwrap_or(1).max(1) as usize;
        let pixels = crop.area();
        let target = ctx.target_spp();
        let mut eyes: Vec<EyePath> = vec![EyePath::default(); pixels * k];
        let mut hits: Vec<HitStats> = vec![HitStats::default(); pixels * k];
        let mut shown: Vec<[f64; 3]> = vec![[0.0; 3]; pixels];
        // light passes: each hit point's flux per pass, and what the film shows per pixel
        let n_passes = ctx.passes.map_or(0, |p| p.len());
        let mut pass_tau: Vec<Rgb> = vec![Rgb::ZERO; hits.len() * n_passes];
        let mut pass_shown: Vec<Rgb> = vec![Rgb::ZERO; pixels * n_passes];
        let mut stats = Stats::default();
        let mut emitted = 0u64;
        let mut stored = 0u64;
        let mut pass = 0u32;
        let mut last_secs = 0.0f64;
        let mut photon_secs = 0.0f64;
        let (mut trace_secs, mut build_secs, mut gather_secs) = (0.0f64, 0.0f64, 0.0f64);
        let mut lookups = 0u64;
        let mut tree_bytes = 0usize;
        let opts = TraceOptions {
            sampler: ctx.sampler,
            seed: ctx.seed,
            max_bounces: self.max_depth,
            stream: STREAM,
            history: ctx.passes.is_some(),
        };
        let mut metro = self
            .metropolis_chains
            .map(|c| MetropolisPhotons::new(c, ctx.seed));
        while pass < target && !ctx.cancelled() {
            if !ctx.pass_fits(pass, last_secs) {
                break;
            }
            let t0 = std::time::Instant::now();
            // eye pass: per tile, in parallel; merged in tile order
            let results: Vec<Option<TileEyes>> = tiles
                .par_iter()
                .map(|tile| {
                    if ctx.cancelled() {
                        return None;
                    }
                    let mut buf = TileBuffer::with_passes(*tile, n_passes);
                    let mut st = Stats::default();
                    let mut new_eyes = Vec::new();
                    let mut ps_passes = PassSample::new(n_passes);
                    for y in 0..tile.h {
                        for x in 0..tile.w {
                            let px = UVec2::new(crop.x + tile.x + x, crop.y + tile.y + y);
                            let pid = px.y as u64 * full_w + px.x as u64;
                            let ci = ((tile.y + y) * crop.w + tile.x + x) as usize;
                            // the film's sample: a fresh camera path every pass
                            // (emission along it + NEE at its visible point)
                            let mut sampler = ctx.sample_sampler(pid, pass);
                            let pp = &mut ps_passes;
                            let eye = camera_path_with(
                                scene,
                                px,
                                &mut sampler,
                                &mut st,
                                &mut |chain, end, e| {
                                    if let Some(set) = ctx.passes {
                                        PathPasses::after_chain(set, chain).add(end, e, pp);
                                    }
                                },
                            );
                            let mut l = eye.le;
                            if let Some(vp) = &eye.vp {
                                sampler.set_dimension(dims::VISIBLE_NEE);
                                let ul = sampler.next_1d();
                                let u = (ul, sampler.next_2d());
                                let (si, bsdf) = (&vp.si, &vp.bsdf);
                                let dl = direct_light_unweighted_from(
                                    scene, si, bsdf, vp.wo, u, &mut st,
                                );
                                if let Some(dl) = dl {
                                    l += vp.beta * dl.value;
                                    if let Some(set) = ctx.passes {
                                        let x = ShadingPoint::new(si, bsdf, -vp.wo);
                                        let p = PathPasses::after_chain(set, vp.chain);
                                        direct_passes(&p, &x, &dl, vp.beta, &mut ps_passes);
                                    }
                                }
                                if ctx.passes.is_some() && vp.chain.is_empty() {
                                    let wo = ShadingPoint::new(si, bsdf, -vp.wo).wo;
                                    first_surface_colors(bsdf, wo, &mut ps_passes);
                                }
                            }
                            if !l.is_finite() || l.min_element() < 0.0 {
                                st.bad_samples += 1;
                                l = Rgb::ZERO;
                            }
                            let mut ps = eye.aov;
                            ps.radiance = l;
                            if n_passes > 0 {
                                if ps_passes.is_finite() {
                                    buf.add_passes(x, y, &ps_passes);
                                }
                                ps_passes.clear();
                            }
                            match self.fixed {
                                // sppm: this path's visible point is the pixel's hit point
                                None => new_eyes.push((ci, eye)),
                                // ppm: `k` fixed hit points, traced once
                                Some(_) if pass == 0 => {
                                    for j in 0..k {
                                        let mut sampler = PixelSampler::new(
                                            ctx.sampler,
                                            pid ^ FIXED_STREAM,
                                            j as u32,
                                            ctx.seed,
                                        );
                                        let e = camera_path(scene, px, &mut sampler, &mut st);
                                        new_eyes.push((ci * k + j, e));
                                    }
                                }
                                Some(_) => {}
                            }
                            buf.add(x, y, &ps, pass);
                        }
                    }
                    Some((buf, new_eyes, st))
                })
                .collect();
            if results.iter().any(|r| r.is_none()) {
                break; // cancelled: keep the passes already done
            }
            for (buf, new_eyes, st) in results.into_iter().flatten() {
                film.merge(&buf);
                stats.add(&st);
                for (slot, e) in new_eyes {
                    eyes[slot] = e;
                }
            }
            // initial radii where a hit point appears for the first time
            for (e, h) in eyes.iter().zip(hits.iter_mut()) {
                if h.r == 0.0
                    && let Some(vp) = &e.vp
                {
                    h.r = if self.initial_radius > 0.0 {
                        self.initial_radius * scene.radius as f64
                    } else {
                        self.radius_pixels * scene.camera.pixel_footprint(vp.distance) as f64
                    };
                }
            }
            // photon pass
            let tp = std::time::Instant::now();
            // past the time budget a pass keeps the photons traced (normalised by them; a
            // Metropolis pass by the iterations done); cut at 70 % of the time left, so its
            // gather fits too. A cancelled pass is dropped.
            let watch = ctx.watch(PHOTON_PHASE).share(0.7);
            let batch = match &mut metro {
                None => trace_photons_watched(
                    scene,
                    pass as u64 * self.photons_per_pass,
                    self.photons_per_pass,
                    Keep::Indirect,
                    &opts,
                    &watch,
                )?,
                Some(m) => {
                    let vis = VisiblePoints::new(visible_points(&eyes, &hits));
                    m.trace_pass(scene, &vis, self.photons_per_pass, &opts, &|| watch.stop())
                }
            };
            if ctx.cancelled() {
                break; // a cancelled photon pass is dropped: the image keeps the passes done
            }
            stats.rays += batch.rays;
            stats.bad_samples += batch.bad;
            emitted += batch.emitted;
            stored += batch.photons.len() as u64;
            trace_secs += tp.elapsed().as_secs_f64();
            let tb = std::time::Instant::now();
            // its kd-tree build stops at the deadline too (the pass is then dropped)
            let whole = ctx.watch(PHOTON_PHASE);
            let Some(map) = PhotonMap::new_checked(batch, &|| whole.stop()) else {
                break;
            };
            build_secs += tb.elapsed().as_secs_f64();
            let tg = std::time::Instant::now();
            tree_bytes = tree_bytes.max(map.bytes());
            let alpha = self.alpha;
            match ctx.passes {
                None => eyes.par_iter().zip(hits.par_iter_mut()).for_each(|(e, h)| {
                    if let Some(vp) = &e.vp {
                        let (m, phi) = map.gather(&SurfacePoint::visible(vp), h.r as f32);
                        h.update(m, vp.beta * phi, alpha);
                    }
                }),
                // the passes' flux follows τ's update (the same R'²/R² factor)
                Some(set) => eyes
                    .par_iter()
                    .zip(hits.par_iter_mut())
                    .zip(pass_tau.par_chunks_mut(n_passes))
                    .for_each(|((e, h), tau)| {
                        if let Some(vp) = &e.vp {
                            let mut phi_k = PassSample::new(set.len());
                            let (m, phi) =
                                map.gather_each(&SurfacePoint::visible(vp), h.r as f32, |ph, c| {
                                    photon_passes(
                                        PathPasses::after_chain(set, vp.chain),
                                        vp,
                                        ph,
                                        c,
                                        &mut phi_k,
                                    );
                                });
                            if let Some(scale) = h.update(m, vp.beta * phi, alpha) {
                                for (t, v) in tau.iter_mut().zip(&phi_k.values) {
                                    *t = (*t + vp.beta * *v) * scale as f32;
                                }
                            }
                        }
                    }),
            }
            drop(map);
            gather_secs += tg.elapsed().as_secs_f64();
            lookups += eyes.iter().filter(|e| e.vp.is_some()).count() as u64;
            photon_secs += tp.elapsed().as_secs_f64();
            // the photon estimate, as the difference to what the film shows
            let mut delta = vec![[0.0f64; 3]; pixels];
            let mut bad = 0u64;
            for (ci, d) in delta.iter_mut().enumerate() {
                let mut v = [0.0f64; 3];
                for h in &hits[ci * k..ci * k + k] {
                    let r = h.radiance(emitted);
                    for c in 0..3 {
                        v[c] += r[c] / k as f64;
                    }
                }
                if !v.iter().all(|x| x.is_finite()) {
                    bad += 1;
                    v = shown[ci];
                }
                for c in 0..3 {
                    d[c] = v[c] - shown[ci][c];
                }
                shown[ci] = v;
            }
            stats.bad_samples += bad;
            film.add_splats(&delta);
            if n_passes > 0 {
                // the passes' photon estimates, as differences to what the film shows
                let mut d = vec![Rgb::ZERO; n_passes];
                for ci in 0..pixels {
                    for (j, dj) in d.iter_mut().enumerate() {
                        let mut v = Rgb::ZERO;
                        for (hi, h) in hits[ci * k..ci * k + k].iter().enumerate() {
                            let t = pass_tau[(ci * k + hi) * n_passes + j];
                            let scale = h.radiance_scale(emitted) / k as f64;
                            v += t * scale as f32;
                        }
                        if !v.is_finite() {
                            v = pass_shown[ci * n_passes + j];
                        }
                        *dj = v - pass_shown[ci * n_passes + j];
                        pass_shown[ci * n_passes + j] = v;
                    }
                    film.passes.add_splat(ci, &d);
                }
            }
            film.splat_scale = 1.0;
            pass += 1;
            last_secs = t0.elapsed().as_secs_f64();
            let info = json!({"pass": pass, "photons": emitted});
            if ctx.whole_crop_pass_done(film, &tiles, (pass, target), info) {
                break;
            }
        }
        let radii: Vec<f64> = hits.iter().filter(|h| h.r > 0.0).map(|h| h.r).collect();
        let mean_r = if radii.is_empty() {
            0.0
        } else {
            radii.iter().sum::<f64>() / radii.len() as f64
        };
        stats.passes = pass;
        stats.method.insert("method".into(), json!(method));
        stats
            .method
            .insert("photons_emitted".into(), json!(emitted));
        stats.method.insert("photons_stored".into(), json!(stored));
        stats
            .method
            .insert("photon_seconds".into(), json!(photon_secs));
        stats
            .method
            .insert("trace_seconds".into(), json!(trace_secs));
        stats
            .method
            .insert("build_seconds".into(), json!(build_secs));
        stats
            .method
            .insert("gather_seconds".into(), json!(gather_secs));
        stats.method.insert("radius_lookups".into(), json!(lookups));
        stats
            .method
            .insert("photon_map_bytes".into(), json!(tree_bytes));
        stats.method.insert("hit_points".into(), json!(hits.len()));
        stats.method.insert("mean_radius".into(), json!(mean_r));
        if let Some(m) = &metro {
            m.report(&mut stats.method);
        }
        Ok(stats)
    }
}

/// The hit points of a pass as the Metropolis chains' visible points (their gather radii).
fn visible_points<'a>(eyes: &'a [EyePath], hits: &[HitStats]) -> Vec<VisPoint<'a>> {
    eyes.iter()
        .zip(hits)
        .filter_map(|(e, h)| {
            e.vp.as_ref().map(|vp| VisPoint {
                x: SurfacePoint::visible(vp),
                r: h.r as f32,
            })
        })
        .collect()
}
