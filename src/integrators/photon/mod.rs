//! The photon-mapping family: `pm` (two passes with final gathering), `ppm`
//! (progressive, fixed hit points) and `sppm` (stochastic progressive).

//! The photon map itself (tracing, kd-tree, kernels, estimates) is the shared
//! structure [`crate::photon_map`].

//! - [`eye`]: camera paths to their first non-specular vertex.
//! - [`progressive`]: the pass loop shared by `ppm` and `sppm`.
//! - [`passes`]: their light passes (and `pm`'s).
//! - [`metropolis`]: Metropolis photon tracing for the progressive passes (`sppm`).

pub mod metropolis;
pub mod passes;
pub mod pm;
pub mod ppm;
pub mod progressive;
pub mod sppm;
