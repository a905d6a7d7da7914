//! Light-transport services every method calls (as Mitsuba 3 keeps them on
//! its Scene): a method composes these, and no piece of transport logic is
//! written in a method.
//!
//! - [`nee`]: next-event estimation (MIS or full weight; at a path's end).
//! - [`emission`]: emitted and escaped radiance with their MIS weights.
//! - [`scatter`]: the one BSDF-continuation step and the one side test.
//! - [`roulette`]: Russian roulette's survival rules.
//! - [`path_state`]: a camera path between bounces (continuation + roulette).
//! - [`shading`]: the shading point (hit, BSDF, frame, arrival direction) they all take.
//! - [`camera_ray`]: a sample's camera ray (film jitter, lens).
//! - [`aov`]: first-hit AOVs.
//! - [`light_path`]: the start of a light path (light by power, `sample_le`, offset).
//! - [`specular_chain`]: a camera path through delta bounces to its first non-specular vertex.
//! - [`ray_kind`]: the kind of ray a scattering makes (visibility masks test it).
//! - [`stats`]: the counters workers return.
//!
//! The pixel footprint is the camera's ([`crate::camera::Camera::pixel_footprint`]).

pub mod aov;
pub mod camera_ray;
pub mod emission;
pub mod light_path;
pub mod nee;
pub mod passes;
pub mod path_state;
pub mod ray_kind;
pub mod roulette;
pub mod scatter;
pub mod shading;
pub mod specular_chain;
pub mod stats;

pub use camera_ray::{CameraRay, camera_ray};
pub use emission::{Prev, PrevVertex, emitted_radiance, escaped_radiance};
pub use light_path::{LightStart, start_light_path};
pub use nee::{
    Direct, SplitDirect, direct_light, direct_light_at_end, direct_light_from, direct_light_split,
    direct_light_unweighted, direct_light_unweighted_from, direct_light_with, emission_by_bsdf_ray,
};
pub use path_state::PathState;
pub use ray_kind::scatter_kind;
pub use scatter::{Scattered, same_side, sample_bsdf, shading_correction};
pub use shading::ShadingPoint;
pub use specular_chain::{
    EyePath, VisiblePoint, camera_path, camera_path_with, trace_eye, trace_eye_with,
};
pub use stats::Stats;
