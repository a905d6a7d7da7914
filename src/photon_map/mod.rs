//! The photon map, shared by the photon-mapping methods (`pm`, `ppm`, `sppm`)
//! and irradiance caching's photon secondary estimator:
//!
//! - [`trace`]: photon paths from the lights, stored at non-specular hits.
//! - [`kdtree`]: the implicit balanced kd-tree (k nearest, fixed radius).
//! - [`kernel`]: box, cone and Epanechnikov density kernels.
//! - [`estimate`]: the photon map and its radiance estimate.
//! - [`irradiance`]: precomputed irradiance at photons (fast final gathering).
//!
//! For other methods (e.g. irradiance caching's secondary estimator):
//! [`build_global_map`] traces a global map for a scene, and
//! [`PhotonMap::radiance_knn`] / [`PhotonMap::radiance_radius`] give the
//! reflected radiance at a surface point:
//!
//! ```
//! use penumbra::photon_map::{build_global_map, Kernel, KnnScratch, SurfacePoint};
//! use penumbra::world::RenderScene;
//! use penumbra::scene::{Mesh, Scene};
//! use serde_json::json;
//! // a 2 m floor of albedo 0.8 under a point light of 1 W/sr, 1 m above its centre
//! let mut s = Scene::new();
//! s.add_material("floor", &json!({"type": "diffuse", "base_color": [0.8, 0.8, 0.8]})).unwrap();
//! let quad = [-1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0];
//! let m = s.add_mesh(Mesh::new("floor", &quad, &[0, 1, 2, 0, 2, 3], None, None, None).unwrap());
//! s.add_instance(m, glam::DMat4::IDENTITY, "floor").unwrap();
//! s.add_light("lamp", &json!({"type": "point", "position": [0, 0, 1], "intensity": [1, 1, 1]})).unwrap();
//! let scene = RenderScene::build(&s, 8, 8);
//! let map = build_global_map(&scene, 50_000, 1);
//! let bsdf = scene.bsdf_at(0, glam::Vec2::ZERO, penumbra::world::HitRef::NONE);
//! let p = (-scene.camera.origin).as_vec3(); // world origin in render space
//! let x = SurfacePoint { p, ng: glam::Vec3::Z, ns: glam::Vec3::Z, wo: glam::Vec3::Z, bsdf: &bsdf };
//! let mut scratch = KnnScratch::default();
//! let l = map.radiance_knn(&x, 64, f32::INFINITY, Kernel::Epanechnikov, &mut scratch);
//! // E = 1 W/m² there, so L = 0.8 / π
//! assert!((l.x / (0.8 / std::f32::consts::PI) - 1.0).abs() < 0.2, "{l}");
//! ```
//!
//! The global map holds every photon that reached a non-specular surface,
//! direct hits included, each carrying flux (W) and normalised by the number
//! of emitted paths, so its estimate at a point is all the light reflected
//! there except emission.

pub mod estimate;
pub mod irradiance;
pub mod kdtree;
pub mod kernel;
pub mod trace;

pub use estimate::{PhotonMap, SurfacePoint};
pub use kdtree::{Found, KdTree, KnnScratch};
pub use kernel::Kernel;
pub use trace::{Keep, Photon, PhotonBatch, TraceOptions, trace_photons};

use crate::sampling::sampler::SamplerKind;
use crate::world::RenderScene;

/// Trace `photons` emitted paths (Sobol, deterministic for `seed`) and build
/// the global photon map: every non-specular hit, direct ones included.
pub fn build_global_map(scene: &RenderScene, photons: u64, seed: u64) -> PhotonMap {
    let opts = TraceOptions {
        sampler: SamplerKind::Sobol,
        seed,
        max_bounces: -1,
        stream: 0,
        history: false,
    };
    PhotonMap::new(trace_photons(scene, 0, photons, Keep::All, &opts))
}
