//! Direct light at the surfels: next-event estimation from every light
//! (the environment included) at full weight, `samples` light samples per
//! surfel from its own sampler stream, times the Lambertian lobe: the
//! outgoing radiance ρ/π · E_direct a bounce of the cloud starts from.

use super::surfel::{Surfel, interaction, lambert};
use crate::Rgb;
use crate::budget::Watch;
use crate::sampling::PixelSampler;
use crate::sampling::hash::mix64;
use crate::sampling::sampler::SamplerKind;
use crate::transport::{ShadingPoint, Stats, direct_light};
use crate::world::RenderScene;
use rayon::prelude::*;

/// Fill `direct` and `radiance` of every surfel; returns the shadow rays' counters. Once
/// `watch` stops (deadline, cancel) the surfels not lit yet stay dark.
pub fn light_surfels(
    scene: &RenderScene,
    surfels: &mut [Surfel],
    samples: u32,
    (kind, seed): (SamplerKind, u64),
    watch: &Watch,
) -> Stats {
    let n = surfels.len() as u64;
    if scene.lights.is_empty() {
        return Stats::default();
    }
    let stats: Vec<Stats> = surfels
        .par_iter_mut()
        .enumerate()
        .map(|(i, s)| {
            let mut st = Stats::default();
            if watch.stop() {
                return st;
            }
            watch.tick(i as u64, n);
            let si = interaction(s);
            let bsdf = lambert(s);
            // seen along its normal, after one scattering (lights' bounce limits)
            let x = ShadingPoint::new(&si, &bsdf, -s.n).after(1);
            let key = mix64(i as u64 ^ 0x5_0bf1_0000_0000);
            let mut l = Rgb::ZERO;
            for k in 0..samples {
                let mut sampler = PixelSampler::new(kind, key, k, seed);
                l += direct_light(scene, &x, false, &mut sampler, &mut st);
            }
            s.direct = l / samples.max(1) as f32;
            s.radiance = s.direct;
            st
        })
        .collect();
    let mut out = Stats::default();
    for s in &stats {
        out.add(s);
    }
    out
}
