//! The render pass of `ic`: every camera sample, read-only against the
//! filled caches (`pt`'s tiled progressive driver). A sample whose diffuse
//! endpoint finds no usable record computes one for itself and drops it.

use super::Ic;
use super::gather::Gatherer;
use super::walk::{AtDiffuse, Walk, WalkOut};
use crate::cache::debug::DebugCounters;
use crate::cache::query::Query;
use crate::cache::store::Cache;
use crate::film::PixelSample;
use crate::integrators::pixel::{PixelIntegrator, SampleJob};
use crate::sampling::Sampler;
use crate::sampling::dims;
use crate::sampling::hash::mix64;
use crate::transport::passes::add_masked;
use crate::transport::{CameraRay, camera_ray};
use std::sync::atomic::{AtomicU64, Ordering};

pub(super) struct FinalPass<'a> {
    pub(super) ic: &'a Ic,
    pub(super) g: &'a Gatherer<'a>,
    pub(super) levels: &'a [Cache],
    pub(super) dbg: &'a DebugCounters,
    pub(super) misses_below: AtomicU64,
    pub(super) computed: AtomicU64,
    pub(super) lookup_ns: AtomicU64,
    pub(super) lookups: AtomicU64,
    /// A path's second or later endpoints (after a glossy bounce) read on the way, and
    /// those that found no record (path traced from there).
    pub(super) later_lookups: AtomicU64,
    pub(super) later_misses: AtomicU64,
    /// Diffuse-lobe vertices path traced (the chain to them was too smooth).
    pub(super) smooth_chain: AtomicU64,
}

impl PixelIntegrator for FinalPass<'_> {
    fn sample(&self, job: SampleJob<'_, impl Sampler>) -> PixelSample {
        let (ctx, px, sampler, stats) = (job.ctx, job.px, job.sampler, job.stats);
        let scene = ctx.scene;
        let CameraRay { film: fpos, o, d } = camera_ray(scene, px.as_vec2(), sampler);
        let pid = px.y as u64 * scene.camera.width as u64 + px.x as u64;
        let mut out = PixelSample::default();
        let walk = Walk {
            scene,
            count_first: true,
            policy: AtDiffuse::Gather,
            lim: self.ic.limits(),
            cache_roughness: self.ic.params().cache_roughness as f32,
            cache: Some(&self.levels[0]),
            hemisphere: false,
        };
        let passes = job.passes;
        let wo = WalkOut {
            aov: Some(&mut out),
            passes: ctx.passes.map(|set| (set, &mut *passes)),
        };
        let t = walk.trace((o, d), (sampler, dims::CAMERA), pid, stats, wo);
        let with_passes = ctx.passes.is_some();
        let mut l = t.l;
        self.smooth_chain
            .fetch_add(t.smooth_chain as u64, Ordering::Relaxed);
        self.later_lookups
            .fetch_add(t.later_hits as u64, Ordering::Relaxed);
        self.later_misses
            .fetch_add(t.later_misses as u64, Ordering::Relaxed);
        let mut any = false;
        for (k, e) in t.endpoints().enumerate() {
            any = true;
            let q = e.query;
            let t0 = std::time::Instant::now();
            let hit = self.levels[0].interpolate(q.si.p, q.n);
            self.lookup_ns
                .fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
            self.lookups.fetch_add(1, Ordering::Relaxed);
            match hit {
                Some(v) => {
                    l += e.weight * v.e;
                    if with_passes {
                        add_masked(&e.passes, e.weight * v.e, passes);
                    }
                    if k == 0 {
                        self.dbg.add(px, v.used, false);
                    }
                }
                None => {
                    // a miss in the read-only pass: a record for this sample only
                    let mut q2: Query = q;
                    q2.id = mix64(
                        pid ^ mix64((fpos.x.to_bits() as u64) << 32 | fpos.y.to_bits() as u64)
                            ^ 0x7f4a_7c15
                            ^ k as u64,
                    );
                    let (rec, st, m) = self.g.compute_readonly(&self.levels[1..], 0, &q2);
                    stats.add(&st);
                    self.misses_below.fetch_add(m, Ordering::Relaxed);
                    self.computed.fetch_add(1, Ordering::Relaxed);
                    l += e.weight * rec.e;
                    if with_passes {
                        add_masked(&e.passes, e.weight * rec.e, passes);
                    }
                    if k == 0 {
                        self.dbg.add(px, 0, true);
                    }
                }
            }
        }
        if !any {
            self.dbg.add(px, 0, false);
        }
        out.radiance = l;
        out
    }
}
