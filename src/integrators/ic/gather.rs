//! SampleHemisphere for the irradiance cache: the M×N rays of a record,
//! their radiance from the secondary estimator, and the finished record.
//! With `secondary = cache` the rays' diffuse hits become queries of the
//! next cache level, which is filled (deterministically) before the
//! records of this level are finished.

use super::secondary::Secondary;
use super::walk::{AtDiffuse, Endpoint, Limits, Walk, WalkOut};
use crate::bsdf::{Bsdf, Frame};
use crate::cache::adaptive::{Passes, Rule};
use crate::cache::fill::{FillStats, fill};
use crate::cache::hemisphere::{Estimate, Grid, RaySample, estimate};
use crate::cache::query::Query;
use crate::cache::record::{LUMINANCE, Record};
use crate::cache::store::Cache;
use crate::integrators::Stats;
use crate::photon_map::{Kernel, KnnScratch, PhotonMap, SurfacePoint};
use crate::sampling::dims;
use crate::sampling::hash::mix64;
use crate::sampling::sampler::SamplerKind;
use crate::sampling::{PixelSampler, Sampler};
use crate::transport::nee::direct_light_unweighted;
use crate::world::RenderScene;
use rayon::prelude::*;

/// Next-event estimates of a record's direct irradiance (adaptive ray counts only).
pub const DIRECT_SAMPLES: u32 = 8;

/// Everything that decides a record, shared by all threads.
pub struct Gatherer<'a> {
    pub scene: &'a RenderScene<'a>,
    pub grid: Grid,
    /// The grid of records for queries found after a glossy bounce ([`Query::reflected`]).
    pub glossy_grid: Grid,
    pub secondary: Secondary,
    pub limits: Limits,
    /// Glossy chains at least this rough read deeper caches (see [`Walk`]).
    pub cache_roughness: f32,
    /// Test-only: hemisphere rays count emission at their first hit.
    pub count_emission: bool,
    /// R_min, R_max in pixel footprints.
    pub r_min_px: f32,
    pub r_max_px: f32,
    pub radius: crate::cache::RadiusRule,
    /// Limit R by E / |grad_t E|.
    pub gradient_limit: bool,
    /// Shrink the records' gradients by their noise (not with the `direct` secondary).
    pub shrink_gradients: bool,
    /// How many passes of the grid a record shoots (adaptive ray count).
    pub passes: Rule,
    pub sampler: SamplerKind,
    pub seed: u64,
    /// For `secondary = photon`: the map of indirect light, its k nearest, and the rays
    /// its photons took.
    pub photons: Option<(std::sync::Arc<PhotonMap>, usize, u64)>,
}

/// Counters of a cache build (per level).
#[derive(Clone, Debug, Default)]
pub struct Counters {
    pub stats: Stats,
    pub fill: Vec<FillStats>,
    /// Hemisphere rays traced for records.
    pub record_rays: u64,
    /// Deeper-cache lookups that found no record (contributed 0).
    pub misses_below: u64,
}

/// The rays of one record before its deeper-cache endpoints are resolved.
pub struct Shot {
    pub samples: Vec<RaySample>,
    /// Hemisphere rays shot (passes × MN).
    pub rays: u64,
    pub ends: Vec<(u32, Endpoint)>,
    pub stats: Stats,
}

impl Gatherer<'_> {
    fn count(&self) -> usize {
        self.secondary.cache_count()
    }

    /// Trace the record's rays at `level` around (q.p, q.n): passes of the grid while
    /// [`Gatherer::passes`] asks for more (adaptive ray count), their cells averaged.
    pub fn shoot(&self, q: &Query, level: usize) -> Shot {
        let frame = Frame::from_normal(q.n);
        let policy = self.secondary.policy(level, self.count());
        let key = mix64(q.id ^ mix64(level as u64 + 0x1c));
        let mut stats = Stats::default();
        let mut ends = Vec::new();
        let mut scratch = KnnScratch::default();
        let grid = self.grid_for(q);
        let mut passes = Passes::new(grid);
        let mut e_direct = None;
        loop {
            let pass = passes.count();
            let samples = (0..grid.len())
                .map(|i| {
                    let (mut sampler, w) =
                        grid.ray_of_pass(&frame, q.ng, (i, pass), (self.sampler, key, self.seed));
                    let Some(w) = w else {
                        return RaySample {
                            l: crate::Rgb::ZERO,
                            dist: f32::INFINITY,
                        };
                    };
                    let walk = Walk {
                        scene: self.scene,
                        count_first: self.count_emission,
                        policy,
                        lim: self.limits,
                        cache_roughness: self.cache_roughness,
                        cache: None,
                        hemisphere: true,
                    };
                    let index = i as u64 + pass as u64 * grid.len() as u64;
                    let t = walk.trace(
                        (q.si.spawn(w), w),
                        (&mut sampler, dims::HEMISPHERE_RAY),
                        mix64(key ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15)),
                        &mut stats,
                        WalkOut::default(),
                    );
                    let mut l = t.l;
                    for e in t.endpoints() {
                        match &self.photons {
                            Some((map, k, _)) => {
                                l += e.weight * photon_irradiance(map, *k, &e.query, &mut scratch)
                            }
                            None => ends.push((i as u32, *e)),
                        }
                    }
                    RaySample {
                        l,
                        dist: t.first_dist,
                    }
                })
                .collect();
            passes.add(samples);
            if passes.count() >= self.passes.max_passes {
                break;
            }
            let ed = *e_direct.get_or_insert_with(|| self.direct_irradiance(q, key, &mut stats));
            if !self.passes.more(&passes, ed) {
                break;
            }
        }
        let count = passes.count();
        if count > 1 {
            // the cells hold the passes' mean: so does what the deeper cache adds
            for (_, e) in &mut ends {
                e.weight /= count as f32;
            }
        }
        Shot {
            samples: passes.finish(),
            rays: count as u64 * grid.len() as u64,
            ends,
            stats,
        }
    }

    /// The direct irradiance at a record (luminance; [`DIRECT_SAMPLES`] next-event
    /// estimates for a white Lambertian surface): the light next to which the
    /// record's noise is judged.
    fn direct_irradiance(&self, q: &Query, key: u64, stats: &mut Stats) -> f32 {
        let white = Bsdf::Lambert {
            albedo: crate::Rgb::ONE,
        };
        let mut sum = crate::Rgb::ZERO;
        for s in 0..DIRECT_SAMPLES {
            let mut sp = PixelSampler::new(self.sampler, mix64(key ^ 0xd1ec_7e57), s, self.seed);
            let u = (sp.next_1d(), sp.next_2d());
            sum += direct_light_unweighted(self.scene, &q.si, &white, q.n, u, stats);
        }
        (sum * (std::f32::consts::PI / DIRECT_SAMPLES as f32)).dot(LUMINANCE)
    }

    /// The hemisphere grid of a record for `q`.
    pub fn grid_for(&self, q: &Query) -> Grid {
        if q.reflected {
            self.glossy_grid
        } else {
            self.grid
        }
    }

    /// The record from finished ray samples.
    pub fn finish(&self, q: &Query, samples: &[RaySample]) -> Record {
        let shrink = self.shrink_gradients && self.secondary != Secondary::Direct;
        let est: Estimate = estimate(self.grid_for(q), &Frame::from_normal(q.n), samples, shrink);
        let r_px = (self.r_min_px, self.r_max_px);
        Record::for_query(q, &est, r_px, self.radius, self.gradient_limit)
    }

    /// Records for `queries` of cache level `level`; `below` are the deeper
    /// levels (filled here as their queries appear). Not inserted.
    pub fn compute(
        &self,
        below: &mut [Cache],
        level: usize,
        queries: &[Query],
        acc: &mut Counters,
    ) -> Vec<Record> {
        let mut shots: Vec<Shot> = queries.par_iter().map(|q| self.shoot(q, level)).collect();
        for s in &shots {
            acc.stats.add(&s.stats);
            acc.record_rays += s.rays;
        }
        if let Some((next, rest)) = below.split_first_mut() {
            let next_kappa = next.kappa;
            let eq: Vec<Query> = shots
                .iter()
                .flat_map(|s| s.ends.iter().map(|(_, e)| e.query))
                .collect();
            let fs = fill(
                next,
                &eq,
                &|q| self.spacing(q, next_kappa),
                &mut |qs| self.compute(rest, level + 1, qs, acc),
                &|| false,
            );
            if acc.fill.len() <= level + 1 {
                acc.fill.resize(level + 2, FillStats::default());
            }
            acc.fill[level + 1].add(&fs);
            let next: &Cache = next;
            let misses: u64 = shots.par_iter_mut().map(|s| resolve(s, next)).sum();
            acc.misses_below += misses;
        }
        queries
            .par_iter()
            .zip(shots.par_iter())
            .map(|(q, s)| self.finish(q, &s.samples))
            .collect()
    }

    /// One record without changing any cache (a miss in the read-only final
    /// pass): deeper endpoints are looked up, misses contribute 0.
    pub fn compute_readonly(
        &self,
        below: &[Cache],
        level: usize,
        q: &Query,
    ) -> (Record, Stats, u64) {
        let mut s = self.shoot(q, level);
        let misses = match below.first() {
            Some(next) => resolve(&mut s, next),
            None => 0,
        };
        (self.finish(q, &s.samples), s.stats, misses)
    }

    /// Fill rounds keep queries R_max/κ apart (world units at q): the most
    /// a record can reach, so a round rarely computes a record that an
    /// earlier one of the round covers.
    pub fn spacing(&self, q: &Query, kappa: f32) -> f32 {
        self.r_max_px * q.footprint / kappa
    }

    pub fn uses_deeper_caches(&self) -> bool {
        self.count() > 1 && matches!(self.secondary.policy(0, self.count()), AtDiffuse::Gather)
    }
}

/// Irradiance at a query point from the photon map: the radiance a white Lambertian surface
/// there would reflect (E/π), times π.
fn photon_irradiance(map: &PhotonMap, k: usize, q: &Query, scratch: &mut KnnScratch) -> crate::Rgb {
    let white = Bsdf::Lambert {
        albedo: crate::Rgb::ONE,
    };
    let x = SurfacePoint {
        p: q.si.p,
        ng: q.ng,
        ns: q.n,
        wo: q.n,
        bsdf: &white,
    };
    map.radiance_knn(&x, k, f32::INFINITY, Kernel::Epanechnikov, scratch) * std::f32::consts::PI
}

/// Add weight · E(endpoint) from `cache` to each ray's radiance; returns the misses.
fn resolve(s: &mut Shot, cache: &Cache) -> u64 {
    let mut misses = 0;
    for (i, e) in &s.ends {
        match cache.interpolate(e.query.si.p, e.query.n) {
            Some(v) => s.samples[*i as usize].l += e.weight * v.e,
            None => misses += 1,
        }
    }
    misses
}
