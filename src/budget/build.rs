//! The BVH build under the time budget and the cancel flag. obvhs builds one BVH in one
//! call that cannot be interrupted, so the build is guarded around those calls:
//!
//! - between the pieces (each mesh baked into render space, each shared mesh's BVH, the
//!   instance-level BVH) the cancel flag and the deadline are checked;
//! - before a BVH over more than [`PROBE_ABOVE`] triangles, the build time is estimated
//!   from a probe build of its first [`PROBE`] triangles (scaled by n log n); a build that
//!   would end past the deadline by more than half the slack, max(1 s, 10 %), is
//!   refused with an error naming the mesh, the estimate and `time` — before it starts.
//!   The same holds for a huge environment map's sampling table (its first rows timed).
//!
//! So a render asked for T seconds returns within T + max(1 s, 10 %) even when the BVH is
//! the long part; a cancel lands within one uninterruptible call.

use super::Watch;
use crate::{Error, Result};
use std::time::Instant;

/// BVHs over more triangles than this are probed before they are built.
pub const PROBE_ABOVE: usize = 1 << 20;
/// Triangles of the probe build.
pub const PROBE: usize = 1 << 16;

/// What a BVH build asks between its pieces.
pub trait BuildCheck: Sync {
    /// Before a piece of work: Err once cancelled or past the deadline.
    fn between(&self, after: &str) -> Result<()>;
    /// Before one uninterruptible build (`what`, e.g. "the BVH of mesh 'm' (n triangles)")
    /// over `items` triangles or texels; `probe` estimates its seconds (only called when the
    /// check needs it: a deadline and more than [`PROBE_ABOVE`] items).
    fn before_build(&self, what: &str, items: usize, probe: &dyn Fn() -> f64) -> Result<()>;
}

/// No checks (builds outside a render: tests, benchmarks, previews).
pub struct NoCheck;

impl BuildCheck for NoCheck {
    fn between(&self, _: &str) -> Result<()> {
        Ok(())
    }
    fn before_build(&self, _: &str, _: usize, _: &dyn Fn() -> f64) -> Result<()> {
        Ok(())
    }
}

/// The render's check: its cancel flag and deadline (`time`, counted from the build's start).
pub struct RenderBuild<'a> {
    pub watch: Watch<'a>,
    /// The time budget in seconds and when it started.
    pub budget: Option<(f64, Instant)>,
}

/// Cancellation during the build (a render that returns an empty, cancelled image).
pub const CANCELLED: &str = "cancelled while building the BVH";

impl RenderBuild<'_> {
    fn slack(&self) -> f64 {
        self.budget.map_or(0.0, |(t, _)| (0.1 * t).max(1.0))
    }
}

impl BuildCheck for RenderBuild<'_> {
    fn between(&self, after: &str) -> Result<()> {
        if self.watch.cancelled() {
            return Err(Error::Runtime(CANCELLED.into()));
        }
        if self.watch.stop() {
            let (t, start) = self.budget.unwrap_or((0.0, Instant::now()));
            return Err(Error::Invalid(format!(
                "the time budget (`time` = {t} s) ran out while building the BVH ({:.2} s in, \
                 after {after}): raise the time budget or simplify the scene",
                start.elapsed().as_secs_f64()
            )));
        }
        Ok(())
    }

    fn before_build(&self, what: &str, items: usize, probe: &dyn Fn() -> f64) -> Result<()> {
        self.between(&format!("the builds before {what}"))?;
        let Some((t, start)) = self.budget else {
            return Ok(());
        };
        if items <= PROBE_ABOVE {
            return Ok(());
        }
        let est = probe();
        let spent = start.elapsed().as_secs_f64();
        if spent + est > t + 0.5 * self.slack() {
            return Err(Error::Invalid(format!(
                "{what} would take about {est:.1} s to build (measured on a part of it), past \
                 the time budget (`time` = {t} s, {:.1} s left): raise the time budget or \
                 simplify the scene",
                (t - spent).max(0.0)
            )));
        }
        Ok(())
    }
}

/// Seconds a build over `n` triangles takes, from `probe_secs` for [`PROBE`] of them
/// (the builder's sort and passes grow as n log n).
pub fn scale_probe(probe_secs: f64, n: usize) -> f64 {
    let (n, p) = (n as f64, PROBE as f64);
    probe_secs * (n / p) * (n.log2() / p.log2())
}
