//! When a progressive render stops — a sample count, a time budget, a target error (the
//! film's own estimate after each pass) or cancellation — and how far along it is. Every
//! progressive loop (the pixel driver, light tracing, the photon passes) asks these.

use super::{Context, DEFAULT_SPP, Event};
use crate::film::Film;
use crate::film::tile::Tile;

impl Context<'_> {
    /// The samples (or passes) to render: `spp` when given; unlimited under a time budget
    /// or a target error (they stop the loop); else [`DEFAULT_SPP`].
    pub fn target_spp(&self) -> u32 {
        match (self.spp, self.time, self.target_error) {
            (Some(s), _, _) => s,
            (None, None, None) => DEFAULT_SPP,
            _ => u32::MAX,
        }
    }

    /// Whether a pass predicted to take `secs` still fits the time budget (the first pass
    /// always runs, so a render is never empty).
    pub fn pass_fits(&self, pass: u32, secs: f64) -> bool {
        match self.time {
            Some(b) if pass > 0 => self.elapsed() + secs <= b,
            _ => true,
        }
    }

    /// Whether the film's estimated rel_mse after the last pass is at most the target.
    pub fn target_reached(&self, film: &Film) -> bool {
        match (self.target_error, film.error_curve.last()) {
            (Some(t), Some((_, _, Some(e)))) => *e <= t,
            _ => false,
        }
    }

    /// Progress in [0, 1] after `done` of `target` samples: the furthest of the sample
    /// count, the time budget and the target error (the error falls as 1/samples, so
    /// target ÷ estimate is the fraction of samples done).
    pub fn progress(&self, done: f64, target: u32, film: &Film) -> f64 {
        let mut f: f64 = 0.0;
        if self.spp.is_some() || (self.time.is_none() && self.target_error.is_none()) {
            f = done / target.max(1) as f64;
        }
        if let Some(b) = self.time {
            f = f.max(self.elapsed() / b);
        }
        if let (Some(t), Some((_, _, Some(e)))) = (self.target_error, film.error_curve.last())
            && *e > 0.0
        {
            f = f.max(t / e);
        }
        f.clamp(0.0, 1.0)
    }
}

impl crate::budget::Ticker for Context<'_> {
    fn phase_progress(&self, phase: &str, done: u64, total: u64) {
        let fraction = self
            .time
            .map_or(0.0, |b| (self.elapsed() / b).clamp(0.0, 1.0));
        self.send(super::Event::Progress {
            fraction,
            info: serde_json::json!({"phase": phase, "done": done, "total": total}),
        });
    }
}

impl Context<'_> {
    /// The time budget's end, if any (counted from the render's start, as [`Self::pass_fits`]).
    pub fn deadline(&self) -> Option<std::time::Instant> {
        self.time
            .map(|t| self.start + std::time::Duration::from_secs_f64(t.min(1e9)))
    }

    /// A long phase's watch: cancel flag, deadline, memory budget, progress events.
    pub fn watch(&self, phase: &'static str) -> crate::budget::Watch<'_> {
        crate::budget::Watch::new(self.cancel, self.deadline(), self.memory, Some(self), phase)
    }

    /// The end of pass `done` (of `target` samples, passes or mutations per pixel) of a
    /// method that renders the whole crop at once (splats, photon estimates, chains): the
    /// film's error point, its image tile by tile, a progress event with `info`. True when
    /// the target error is reached (the render stops).
    pub fn whole_crop_pass_done(
        &self,
        film: &mut Film,
        tiles: &[Tile],
        (done, target): (u32, u32),
        info: serde_json::Value,
    ) -> bool {
        film.push_error_point(self.elapsed(), done);
        self.send_tiles(film, tiles);
        self.send(Event::Progress {
            fraction: self.progress(done as f64, target, film),
            info,
        });
        self.target_reached(film)
    }
}
