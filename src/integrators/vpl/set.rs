//! One pass's virtual point lights: `light_paths` light subpaths (lights chosen by power,
//! every type, the environment and sun included), a VPL at every vertex after the light's
//! own whose BSDF has a non-delta part, carrying the subpath's throughput / `light_paths`
//! and its incoming direction (the vertex's `wo`), so that it reflects with its own BSDF.
//! The light's own vertex is no VPL: real lights are next-event estimation's.

use crate::bsdf::Bsdf;
use crate::light_tree::TreeLight;
use crate::sampling::PixelSampler;
use crate::sampling::sampler::SamplerKind;
use crate::subpath::{Limits, Vertex, VertexKind, light_subpath};
use crate::transport::Stats;
use crate::world::RenderScene;
use rayon::prelude::*;

/// A virtual point light: the light-subpath vertex (its `beta` already divided by the
/// number of light paths), its BSDF, and its path length from the light in segments.
#[derive(Clone, Copy, Debug)]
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

/// The VPLs of pass `pass`: `paths` light subpaths of at most `max_vertices` vertices (the
/// light's included), Russian roulette from `rr_depth`.
pub fn generate(
    scene: &RenderScene,
    (kind, seed, pass): (SamplerKind, u64, u32),
    paths: u64,
    lim: Limits,
    stats: &mut Stats,
) -> Vec<Vpl> {
    if paths == 0 || scene.lights.is_empty() {
        return Vec::new();
    }
    let norm = 1.0 / paths as f32;
    let chunks: Vec<(Vec<Vpl>, Stats)> = (0..paths.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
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
                    let mut v = *v;
                    v.beta *= norm;
                    if v.beta.max_element() > 0.0 && v.beta.is_finite() {
                        out.push(Vpl {
                            v,
                            bsdf,
                            depth: depth as u32,
                        });
                    }
                }
            }
            (out, st)
        })
        .collect();
    let mut vpls = Vec::new();
    for (v, st) in chunks {
        vpls.extend(v);
        stats.add(&st);
    }
    vpls
}
