//! The shared light-transport toolkit: the sampler interface (a sampler other
//! than the per-pixel one drives a method unchanged), the dimension table, and
//! the one side test of the BSDF-continuation step.

mod common;

use common::*;
use glam::{UVec2, Vec2, Vec3};
use penumbra::bsdf::{Bsdf, Transport};
use penumbra::integrators::pixel::{PixelIntegrator, SampleJob};
use penumbra::integrators::pt::{PathTracer, PtParams};
use penumbra::integrators::{Context, Stats};
use penumbra::sampling::sampler::{PixelSampler, Sampler, SamplerKind};
use penumbra::sampling::{dims, hash::mix64};
use penumbra::transport::{ShadingPoint, same_side, sample_bsdf};
use penumbra::world::{Interaction, RenderScene};
use std::sync::atomic::AtomicBool;

/// Reads the per-pixel sampler's values by dimension and logs which dimensions were drawn.
struct Replay {
    inner: PixelSampler,
    dim: u32,
    drawn: Vec<u32>,
}

impl Sampler for Replay {
    fn set_dimension(&mut self, dim: u32) {
        self.dim = dim;
    }
    fn dimension(&self) -> u32 {
        self.dim
    }
    fn next_1d(&mut self) -> f32 {
        self.drawn.push(self.dim);
        self.dim += 1;
        self.inner.value(self.dim - 1)
    }
}

/// A primary-sample-space state as Metropolis keeps it: a vector of numbers, extended on
/// demand, one coordinate perturbed.
struct Primary {
    u: Vec<f32>,
    dim: u32,
    key: u64,
}

impl Sampler for Primary {
    fn set_dimension(&mut self, dim: u32) {
        self.dim = dim;
    }
    fn dimension(&self) -> u32 {
        self.dim
    }
    fn next_1d(&mut self) -> f32 {
        let d = self.dim as usize;
        self.dim += 1;
        if d >= self.u.len() {
            let key = self.key;
            self.u.resize_with(d + 1, || 0.0);
            for (i, v) in self.u.iter_mut().enumerate() {
                if *v == 0.0 {
                    *v = (mix64(key ^ i as u64) >> 40) as f32 / (1u64 << 24) as f32;
                }
            }
        }
        self.u[d]
    }
}

fn with_context<R>(scene: &RenderScene, f: impl FnOnce(&Context) -> R) -> R {
    let cancel = AtomicBool::new(false);
    let (tx, _rx) = std::sync::mpsc::channel();
    let ctx = Context {
        scene,
        spp: Some(1),
        time: None,
        seed: 3,
        sampler: SamplerKind::Sobol,
        split_halves: true,
        target_error: None,
        adaptive: None,
        passes: None,
        tile_size: 16,
        cancel: &cancel,
        start: std::time::Instant::now(),
        memory: Default::default(),
        events: tx,
        kept: None,
    };
    f(&ctx)
}

#[test]
fn another_sampler_drives_pt_unchanged() {
    let s = furnace(0.8, 0.5);
    let rs = RenderScene::build(&s, 16, 16);
    let pt = PathTracer::new(PtParams::default());
    with_context(&rs, |ctx| {
        let (mut stats, mut splats) = (Stats::default(), Vec::new());
        let mut passes = penumbra::film::passes::PassSample::default();
        let mut perturbed_differ = 0;
        for i in 0..64u32 {
            let px = UVec2::new(i % 16, i / 4 % 16);
            let pid = (px.y * 16 + px.x) as u64;
            let mut direct = PixelSampler::new(SamplerKind::Sobol, pid, i, 3);
            let mut replay = Replay {
                inner: PixelSampler::new(SamplerKind::Sobol, pid, i, 3),
                dim: 0,
                drawn: Vec::new(),
            };
            let (st, sp) = (&mut stats, &mut splats);
            let a = pt.sample(SampleJob {
                ctx,
                px,
                sampler: &mut direct,
                stats: st,
                splats: sp,
                passes: &mut passes,
            });
            let (st, sp) = (&mut stats, &mut splats);
            let b = pt.sample(SampleJob {
                ctx,
                px,
                sampler: &mut replay,
                stats: st,
                splats: sp,
                passes: &mut passes,
            });
            let (a, b) = (a.radiance, b.radiance);
            assert_eq!(
                a.to_array().map(f32::to_bits),
                b.to_array().map(f32::to_bits)
            );
            // film (2) and lens (2) first, then whole bounce blocks from dims::CAMERA
            assert_eq!(&replay.drawn[..4], &[0, 1, 2, 3]);
            assert!(replay.drawn[4..].iter().all(|&d| d >= dims::CAMERA));
            // a primary-sample-space state with one coordinate moved: still a valid sample
            let mut pss = Primary {
                u: Vec::new(),
                dim: 0,
                key: pid ^ 77,
            };
            let j = SampleJob {
                ctx,
                px,
                sampler: &mut pss,
                stats: &mut stats,
                splats: &mut splats,
                passes: &mut passes,
            };
            let c = pt.sample(j).radiance;
            pss.u[5] = (pss.u[5] + 0.37) % 1.0;
            pss.dim = 0;
            let j = SampleJob {
                ctx,
                px,
                sampler: &mut pss,
                stats: &mut stats,
                splats: &mut splats,
                passes: &mut passes,
            };
            let d = pt.sample(j).radiance;
            assert!(
                c.is_finite() && d.is_finite() && c.min_element() >= 0.0 && d.min_element() >= 0.0
            );
            perturbed_differ += (c != d) as u32;
        }
        assert!(
            perturbed_differ > 0,
            "moving a primary sample never changed a path"
        );
    });
}

#[test]
fn dimension_blocks_follow_the_table() {
    // the blocks' ordering is checked at compile time in sampling/dims.rs
    assert_eq!(dims::bounce(dims::CAMERA, 1), dims::CAMERA + dims::BOUNCE);
    assert_eq!(
        dims::bounce(dims::CAMERA, i64::MAX),
        dims::CAMERA + dims::BOUNCE * (1 << 20)
    );
    let v = dims::walk_vertex(dims::LIGHT_START, 2);
    assert_eq!(v, dims::LIGHT_START + 2 * dims::WALK_VERTEX);
}

#[test]
fn one_side_test_for_both_directions() {
    // geometric normal +Z, shading normal tilted 60° toward +X
    let ns = Vec3::new(60f32.to_radians().sin(), 0.0, 60f32.to_radians().cos());
    let si = Interaction {
        p: Vec3::ZERO,
        t: 1.0,
        ng: Vec3::Z,
        ns,
        uv: Vec2::ZERO,
        material: Some(0),
        light: None,
        err: 1e-6,
        holdout: false,
        hit: penumbra::world::HitRef::NONE,
    };
    let bsdf = Bsdf::Lambert {
        albedo: Vec3::splat(0.5),
    };
    // arriving from above ng but below ns: the viewer's side disagrees, nothing continues
    let d = -Vec3::new(-0.9, 0.0, 0.2).normalize();
    let x = ShadingPoint::new(&si, &bsdf, d);
    assert!(same_side(si.ng, -d, 1.0) && x.wo.z < 0.0);
    for k in 0..64 {
        let u = Vec2::new((k % 8) as f32 / 8.0 + 0.06, (k / 8) as f32 / 8.0 + 0.06);
        assert!(sample_bsdf(&x, 0.5, u, Transport::Radiance).is_none());
        assert!(sample_bsdf(&x, 0.5, u, Transport::Importance).is_none());
    }
    // a viewer both normals agree on: every continuation leaves on the side both agree on
    let d = -Vec3::new(0.3, 0.0, 0.9).normalize();
    let x = ShadingPoint::new(&si, &bsdf, d);
    let mut taken = 0;
    for k in 0..64 {
        let u = Vec2::new((k % 8) as f32 / 8.0 + 0.06, (k / 8) as f32 / 8.0 + 0.06);
        if let Some(s) = sample_bsdf(&x, 0.5, u, Transport::Radiance) {
            assert!(s.wi.dot(si.ng) > 0.0 && s.bs.wi.z > 0.0);
            taken += 1;
        }
    }
    assert!(taken > 32, "{taken} of 64 continuations taken");
}
