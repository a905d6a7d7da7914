//! Deterministic parallel filling of a cache.
//!
//! The queries come in a fixed order (camera queries coarse to fine over
//! the image). They are processed in batches of doubling size (16, 32, …,
//! capped at 256): the whole batch is looked up in parallel against the
//! cache as it was before the batch (frozen); of the missing ones, a round
//! takes those that are not near a query taken before it in the round
//! (greedy in query order), computes their records in parallel and inserts
//! them one by one in query order, skipping a record whose query point an
//! earlier record now covers; the queries left waiting are looked up again
//! and the uncovered ones make the next round. Nothing depends on the
//! thread count or on timing.

use super::query::Query;
use super::record::Record;
use super::store::Cache;
use crate::sampling::PixelSampler;
use crate::sampling::sampler::SamplerKind;
use crate::transport::Stats;
use glam::UVec2;
use rayon::prelude::*;

pub const FIRST_BATCH: usize = 16;
pub const MAX_BATCH: usize = 256;

/// Counters of one fill.
#[derive(Clone, Copy, Debug, Default)]
pub struct FillStats {
    pub queries: u64,
    pub computed: u64,
    pub inserted: u64,
    /// Computed, then found covered by a record inserted earlier in its batch.
    pub skipped: u64,
}

impl FillStats {
    pub fn add(&mut self, o: &FillStats) {
        self.queries += o.queries;
        self.computed += o.computed;
        self.inserted += o.inserted;
        self.skipped += o.skipped;
    }
}

/// Fill `cache` so that every query is covered (unless `stop` says so
/// between batches: a cancelled render). `compute` returns one
/// record per given query, in order (it may run in parallel inside).
/// `spacing(q)` is the distance within which a query that is near one
/// already chosen in the same round waits for the next round (it will
/// likely be covered by then): it keeps parallel rounds from computing
/// records that the first insertion makes redundant.
pub fn fill(
    cache: &mut Cache,
    queries: &[Query],
    spacing: &dyn Fn(&Query) -> f32,
    compute: &mut dyn FnMut(&[Query]) -> Vec<Record>,
    stop: &dyn Fn() -> bool,
) -> FillStats {
    let mut st = FillStats {
        queries: queries.len() as u64,
        ..Default::default()
    };
    let mut start = 0usize;
    let mut batch = FIRST_BATCH;
    while start < queries.len() && !stop() {
        let end = (start + batch).min(queries.len());
        let frozen: &Cache = cache;
        let mut pending: Vec<Query> = queries[start..end]
            .par_iter()
            .filter(|q| !frozen.covered(q.si.p, q.n))
            .copied()
            .collect();
        while !pending.is_empty() && !stop() {
            // greedy, in query order: a round's queries are mutually apart
            let mut chosen: Vec<Query> = Vec::new();
            let mut wait: Vec<Query> = Vec::new();
            for q in pending {
                let near = chosen.iter().any(|c| {
                    let s = spacing(c).max(spacing(&q));
                    (c.si.p - q.si.p).length_squared() < s * s && c.n.dot(q.n) > 0.9
                });
                if near { wait.push(q) } else { chosen.push(q) }
            }
            let recs = compute(&chosen);
            st.computed += recs.len() as u64;
            for (q, r) in chosen.iter().zip(recs) {
                if cache.covered(q.si.p, q.n) || !r.is_finite() {
                    st.skipped += 1;
                } else {
                    cache.insert(r);
                    st.inserted += 1;
                }
            }
            let now: &Cache = cache;
            pending = wait
                .into_par_iter()
                .filter(|q| !now.covered(q.si.p, q.n))
                .collect();
        }
        start = end;
        batch = (batch * 2).min(MAX_BATCH);
    }
    st
}

/// The pixels of a w×h crop ordered coarse to fine: those on a 16-pixel
/// grid first, then the 8-grid, … then every pixel; row-major within a level.
pub fn coarse_to_fine(w: u32, h: u32) -> Vec<UVec2> {
    let level = |x: u32, y: u32| -> u32 {
        let mut s = 16u32;
        while s > 1 {
            if x % s == 0 && y % s == 0 {
                return s;
            }
            s /= 2;
        }
        1
    };
    let mut v: Vec<UVec2> = (0..h)
        .flat_map(|y| (0..w).map(move |x| UVec2::new(x, y)))
        .collect();
    v.sort_by_key(|p| (u32::MAX - level(p.x, p.y), p.y, p.x));
    v
}

/// The first camera sample of every pixel of the full frame (not only the
/// crop), coarse to fine, mapped by `query` to its queries (none, one or
/// several; in parallel, in that order).
pub fn camera_queries<Q: IntoIterator<Item = Query> + Send>(
    kind: SamplerKind,
    seed: u64,
    (full_width, full_height): (u32, u32),
    query: &(dyn Fn(UVec2, u64, &mut PixelSampler, &mut Stats) -> Q + Sync),
    stats: &mut Stats,
) -> Vec<Query> {
    // the whole frame, whatever the crop: a crop's cache (and so its image)
    // is then exactly the full render's
    let order = coarse_to_fine(full_width, full_height);
    let full_w = full_width as u64;
    let out: Vec<(Q, Stats)> = order
        .par_iter()
        .map(|p| {
            let px = UVec2::new(p.x, p.y);
            let pid = px.y as u64 * full_w + px.x as u64;
            let mut sampler = PixelSampler::new(kind, pid, 0, seed);
            let mut st = Stats::default();
            let q = query(px, pid, &mut sampler, &mut st);
            (q, st)
        })
        .collect();
    let mut v = Vec::with_capacity(out.len());
    for (q, st) in out {
        stats.add(&st);
        v.extend(q);
    }
    v
}
