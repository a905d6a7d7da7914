//! Penumbra: global-illumination methods side by side.
//!
//! Data flows one way: scene description ([`scene::Scene`], validated) →
//! render-space build ([`render::RenderScene`]: BVHs, lights, camera) →
//! integrator → [`film::Film`] → tiles/progress events → image + report.

// `!(x > 0.0)` is how NaN-rejecting tests are written here, on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod alloc;
pub mod bsdf;
pub mod budget;
pub mod cache;
pub mod camera;
pub mod error;
pub mod film;
pub mod geometry;
pub mod integrators;
pub mod light_tree;
pub mod lights;
pub mod lpe;
pub mod metrics;
pub mod params;
pub mod photon_map;
pub mod point_cloud;
pub mod ray_kind;
pub mod render;
pub mod sampling;
pub mod scene;
pub mod shader;
pub mod subpath;
pub mod texture;
pub mod transport;
pub mod world;

#[cfg(feature = "python")]
mod python;

pub use error::{Error, Result};

/// Linear RGB radiance / reflectance.
pub type Rgb = glam::Vec3;
