//! A light tree over many point lights (virtual point lights) and the lightcut through it
//! (Walter et al. 2005, "Lightcuts: a scalable approach to illumination").
//!
//! - [`build`]: a binary tree over the lights, built top-down by splitting the lights
//!   binned by the dominant axis of their normal and sorted along a Morton curve of their
//!   positions (a fast linear build, not the paper's agglomerative one: clusters are
//!   spatially compact and, below the top levels, share a normal cone); each node keeps its
//!   bounding box, normal cone, total intensity and a representative light chosen among its
//!   children's with probability proportional to their intensity.
//! - [`cut`]: the cut for one shading point: start at the root, refine the node with the
//!   largest error bound (intensity × material bound × geometric bound, visibility
//!   bound 1) while it exceeds `error_ratio` × the current estimate and the cut is smaller
//!   than `max_cut`.

pub mod build;
pub mod cut;

pub use build::{LightTree, Node, TreeLight};
pub use cut::{CutEval, CutResult, cos_bound, emitter_cos_bound, lightcut};
