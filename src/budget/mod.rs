//! What a render may spend inside its long phases, checked where they run:
//!
//! - [`memory`]: the memory budget (`max_memory`): a structure's estimated bytes are
//!   checked before it is allocated; fallible allocation where the size comes from the
//!   user, so no allocation failure aborts the process.
//! - [`watch`]: a phase's view of the time budget, the cancel flag and the progress
//!   events ([`Watch`]); phases that run long (photon tracing, VPL generation, point-cloud
//!   building, cache filling, MLT's bootstrap) ask it once per chunk of work.
//! - [`build`]: the BVH build's checks between its uninterruptible pieces.

pub mod build;
pub mod memory;
pub mod watch;

pub use build::{BuildCheck, NoCheck};
pub use memory::MemoryBudget;
pub use watch::{Ticker, Watch};
