//! Ray casting: watertight triangles, BVHs per mesh (obvhs CwBvh), a two-level
//! structure over instances with real transforms, robust ray-origin offsets.

pub mod accel;
pub mod blas;
mod hybrid_nodes;
mod leaf_layout;
mod node_test;
pub mod offset;
mod packet;
mod simd4;
mod traverse;
pub mod triangle;
mod wide_build;
mod wide_node;

pub use accel::{Accel, Hit};
pub use offset::{HIT_ERROR, offset_point, offset_ray_origin};
