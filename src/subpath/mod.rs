//! Bidirectional subpaths (shared by `lt`, `bdpt`, and the light-path methods to come):
//! camera and light subpaths as vertices carrying
//! their densities in the measure they were sampled in (area, or solid angle
//! for vertices at infinity), forward and reverse, with delta flags. Used by
//! `lt` and `bdpt`, and by the later light-path methods (vpl, pm, mlt): the
//! random walk, the connection strategies and the MIS weights live here once.

pub mod connect;
pub mod passes;
pub mod path_space;
pub mod vertex;
pub mod walk;

pub use connect::{
    Join, Memo, Strategies, Strategy, connect, connect_over, join, mis_weight, mis_weight_over,
    visible,
};
pub use vertex::{EndPdf, Vertex, VertexKind};
pub use walk::{Limits, RouletteScale, WalkStart, camera_subpath, light_subpath, random_walk};

/// MIS heuristic for combining strategies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Heuristic {
    Balance,
    Power,
}
