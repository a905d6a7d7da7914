//! `mlt`: Metropolis light transport in primary sample space. A bootstrap of independent
//! samples gives the normalisation b and the chains' first states; `chains` Markov chains
//! then mutate their states (large and small steps, [`crate::sampling::pss`]) and splat expected
//! values ([`chain`]); the image is b / (mutations per pixel) × the splats. b is refined after
//! every pass by the large steps' proposals, which are independent uniform samples of their
//! chain's kind (Kelemen et al. 2002): its error falls with the render instead of staying
//! the bootstrap's (consistent; the correlation with the splats is O(1 / samples)).
//!
//! - `mutation = mmlt` (default): multiplexed MLT over the bidirectional strategies
//!   (Hachisuka et al. 2014; pbrt-v4's MLTIntegrator is the model): a chain per path
//!   length, the state chooses the strategy.
//! - `mutation = pssmlt`: Kelemen et al. 2002 over whole `bdpt` samples.
//! - `mutation = veach`: Veach's path-space mutations over whole paths ([`veach`]): the
//!   bidirectional mutation, lens, caustic and multi-chain perturbations and large steps,
//!   mixed by the `veach_*` selection weights; b and the chains' first states come from
//!   the multiplexed bootstrap.
//!
//! The mutation budget (mutations per pixel × crop pixels) is split over the chains by
//! index alone, each chain has its own random stream, and the splats are merged in chain
//! order: the image depends on the seed, never on the thread count. The bootstrap takes
//! exactly `bootstrap` samples per path length whatever the image size or budget (it is
//! never scaled down: b would then change with the budget).
//!
//! Error estimate: chain c's splats go to half c & 1; the halves are independent renders
//! but for the shared normalisation b, whose relative error (b_std_error / b in the
//! report) is a global scale the estimate does not see.

mod bootstrap;
mod chain;
mod contribution;
pub mod veach;

use super::{Context, Event, Integrator, Stats};
use crate::film::Film;
use crate::film::tile::make_tiles;
use crate::method_params;
use crate::{Error, Result};
use bootstrap::{Bootstrap, Tuning, normalisation};
use chain::{Acceptance, Chain, Splats};
use contribution::{Frame, StateKind};
use rayon::prelude::*;
use serde_json::json;
use veach::chain::{Mix, VeachChain};
use veach::moves::{Kind, Sizes};

/// The family of mutations the chains use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mutation {
    Mmlt,
    Pssmlt,
    Veach,
}

method_params! {
    /// Metropolis light transport.
    pub struct MltParams {
        /// Mutations: multiplexed MLT over the bidirectional strategies, primary-sample-space MLT over whole bdpt samples, or Veach's path mutations.
        mutation: Mutation = Mutation::Mmlt, {
            /// Multiplexed MLT (Hachisuka 2014): the state picks the path length's strategy (s, t).
            "mmlt" => Mutation::Mmlt,
            /// Primary-sample-space MLT (Kelemen 2002): the state is a whole bdpt sample, its luminance the target.
            "pssmlt" => Mutation::Pssmlt,
            /// Veach's path-space mutations (bidirectional mutation, lens/caustic/multi-chain perturbations, large steps), mixed by the veach_* weights.
            "veach" => Mutation::Veach,
        };
        /// Maximum path length in segments (2 = direct light only); every length up to it is sampled.
        max_depth: i64 = 8, [Some(1.0), Some(64.0)];
        /// Probability that a mutation is a large step (a fresh independent sample).
        large_step_probability: f64 = 0.3, [Some(0.0), Some(1.0)];
        /// Standard deviation of a small step in primary sample space.
        sigma: f64 = 0.01, [Some(1e-6), Some(1.0)];
        /// Bootstrap samples per path length (pssmlt: whole bdpt samples, each holding every length); never scaled down with the image or the budget.
        bootstrap: i64 = 100000, [Some(1.0), Some(1e9)];
        /// Markov chains (the mutation budget is split over them by index, not by thread).
        chains: i64 = 1000, [Some(1.0), Some(1e7)];
        /// Mutations per pixel when the render gives neither samples per pixel (spp, which then counts mutations per pixel) nor a time budget.
        mutations_per_pixel: i64 = 64, [Some(1.0), Some(1e7)];
        /// veach: selection weight of the large step (a fresh path of a uniform length and strategy; keeps the chain ergodic). The five veach_* weights are normalised by their sum.
        veach_large_step: f64 = 0.1, [Some(0.0), Some(1e6)];
        /// veach: selection weight of the bidirectional mutation (delete a subpath, mostly a short one, and regenerate it from both ends).
        veach_bidirectional: f64 = 0.4, [Some(0.0), Some(1e6)];
        /// veach: selection weight of the lens perturbation (film position moved 0.1 px to 10 % of the image, the camera's specular chain retraced; pinhole cameras).
        veach_lens: f64 = 0.2, [Some(0.0), Some(1e6)];
        /// veach: selection weight of the caustic perturbation (paths ending S+ D E: the direction into the specular chain turned by 0.0001 to 0.1 rad).
        veach_caustic: f64 = 0.2, [Some(0.0), Some(1e6)];
        /// veach: selection weight of the multi-chain perturbation (the lens perturbation continued across several specular chains, E S* D S+ D …).
        veach_multi_chain: f64 = 0.1, [Some(0.0), Some(1e6)];
    }
}

pub struct Mlt {
    p: MltParams,
}

impl Mlt {
    pub fn new(p: MltParams) -> Result<Self> {
        if p.mutation == Mutation::Veach && !(p.veach_weights().iter().sum::<f64>() > 0.0) {
            return Err(Error::Invalid(
                "mlt: the veach_* selection weights are all 0; give at least one mutation a positive weight".into(),
            ));
        }
        Ok(Mlt { p })
    }

    fn mix(&self, film: &Film) -> Mix {
        let (w, h) = (film.full_width, film.full_height);
        Mix::new(
            self.p.veach_weights(),
            Sizes {
                max_depth: self.p.max_depth as usize,
                lens_radius: (0.1, 0.1 * w.max(h).max(2) as f32),
                angle: (1e-4, 0.1),
                frame_pixels: w as f64 * h as f64,
            },
        )
    }

    fn kinds(&self) -> (Vec<StateKind>, usize) {
        let k = self.p.max_depth as usize;
        let n = self.p.bootstrap as usize;
        match self.p.mutation {
            // one bdpt sample holds a path of every length: `bootstrap` of them is as many
            // per length as multiplexed MLT takes
            Mutation::Pssmlt => (vec![StateKind::Bidirectional { max_depth: k }], n),
            _ => (
                (1..=k)
                    .map(|length| StateKind::Multiplexed { length })
                    .collect(),
                n,
            ),
        }
    }

    fn target_mpp(&self, ctx: &Context) -> u32 {
        match (ctx.spp, ctx.time, ctx.target_error) {
            (Some(s), _, _) => s,
            (None, None, None) => self.p.mutations_per_pixel.min(u32::MAX as i64) as u32,
            _ => u32::MAX,
        }
    }
}

/// Chain `c`'s share of the first `m` mutations of `chains` chains.
fn share(m: u64, chains: u64, c: u64) -> u64 {
    m / chains + u64::from(c < m % chains)
}

impl Integrator for Mlt {
    fn render(&self, ctx: &Context, film: &mut Film) -> Result<Stats> {
        let scene = ctx.scene;
        if self.p.mutation == Mutation::Veach {
            veach::supported(scene, ctx.passes.is_some())?;
        }
        let frame = Frame {
            full: (film.full_width, film.full_height),
            crop: film.crop,
            passes: ctx.passes,
        };
        let n_passes = ctx.passes.map_or(0, |p| p.len());
        let pixels = film.crop.area() as u64;
        let tuning = Tuning {
            sigma: self.p.sigma as f32,
            large_step_probability: self.p.large_step_probability as f32,
        };
        let mut stats = Stats::default();
        let t0 = std::time::Instant::now();
        let (kinds, per_kind) = self.kinds();
        ctx.send(Event::Progress {
            fraction: 0.0,
            info: json!({"phase": "bootstrap", "samples": per_kind * kinds.len()}),
        });
        let total = (per_kind * kinds.len()) as u64;
        let how = format!("{total} samples × {} B", Bootstrap::bytes(1));
        let what = "mlt: the bootstrap (`bootstrap` per path length)";
        let fix = "lower bootstrap or max_depth";
        ctx.memory.check(what, Bootstrap::bytes(total), &how, fix)?;
        let Some(boot) = Bootstrap::run(ctx, &frame, kinds, per_kind, tuning, &mut stats)? else {
            return Ok(stats);
        };
        let bootstrap_secs = t0.elapsed().as_secs_f64();
        let n_chains = self.p.chains as u64;
        let veach = self.p.mutation == Mutation::Veach;
        let mix = self.mix(film);
        let started: Vec<(Option<AnyChain>, Stats)> = (0..n_chains)
            .into_par_iter()
            .map(|c| {
                let mut st = Stats::default();
                let ch = if veach {
                    VeachChain::start(scene, &frame, &boot, (ctx.seed, c), (tuning, mix), &mut st)
                        .map(AnyChain::Veach)
                } else {
                    Chain::start(scene, &frame, &boot, (ctx.seed, c), tuning, &mut st)
                        .map(AnyChain::Pss)
                };
                (ch, st)
            })
            .collect();
        let mut chains = Vec::with_capacity(started.len());
        for (ch, st) in started {
            stats.add(&st);
            chains.extend(ch);
        }
        let target = self.target_mpp(ctx);
        let tiles = make_tiles(film.crop.w, film.crop.h, ctx.tile_size);
        let mut acceptance = Acceptance::default();
        let (mut done_mpp, mut pass, mut done) = (0u32, 0u32, 0u64);
        let mut half_done = [0u64; 2];
        let mut secs_per_mpp = 0.0f64;
        let (mut b, mut b_se) = (boot.b, boot.std_error);
        // b = 0: nothing reaches the camera; the image stays black (no chain to run)
        while !chains.is_empty() && done_mpp < target && !ctx.cancelled() {
            let n = if pass == 0 {
                1
            } else {
                (1u32 << (pass - 1)).min(16)
            }
            .min(target - done_mpp);
            if !ctx.pass_fits(pass, secs_per_mpp * n as f64) {
                break;
            }
            let tp = std::time::Instant::now();
            let (before, after) = (done, done + n as u64 * pixels);
            let nc = chains.len() as u64;
            let results: Vec<Option<(Splats, Stats, u64)>> = chains
                .par_iter_mut()
                .enumerate()
                .map(|(c, ch)| {
                    if ctx.cancelled() {
                        return None;
                    }
                    let c = c as u64;
                    let k = share(after, nc, c) - share(before, nc, c);
                    let mut out = Splats::default();
                    let mut st = Stats::default();
                    ch.run(k, scene, &frame, &mut out, &mut st);
                    Some((out, st, k))
                })
                .collect();
            for (c, r) in results.iter().enumerate() {
                let Some((splats, st, k)) = r else { continue };
                film.add_splat_list(&splats.items);
                film.add_half_splats(&splats.items, |_| (c & 1) as u8);
                if n_passes > 0 && splats.passes.len() == n_passes * splats.items.len() {
                    for (j, (i, _)) in splats.items.iter().enumerate() {
                        let v = &splats.passes[j * n_passes..(j + 1) * n_passes];
                        film.passes.add_splat(*i as usize, v);
                    }
                }
                stats.add(st);
                done += k;
                half_done[c & 1] += k;
            }
            // b from the bootstrap and every large step so far (independent uniform samples)
            let mut moments = boot.moments.clone();
            for ch in &chains {
                match ch {
                    AnyChain::Pss(ch) => moments[ch.kind_index].add(&ch.large),
                    // veach's large steps: per path length, the multiplexed kinds' order
                    AnyChain::Veach(ch) => {
                        for (m, l) in moments.iter_mut().zip(&ch.large) {
                            m.add(l);
                        }
                    }
                }
            }
            (b, b_se) = normalisation(&moments);
            if done > 0 {
                film.splat_scale = b * pixels as f64 / done as f64;
            }
            // chain c goes to the error estimate's half c & 1
            film.half_paths = half_done;
            if results.iter().any(|r| r.is_none()) {
                break;
            }
            done_mpp += n;
            pass += 1;
            secs_per_mpp = tp.elapsed().as_secs_f64() / n as f64;
            let info = json!({"pass": pass, "mutations_per_pixel": done_mpp, "mutations": done});
            if ctx.whole_crop_pass_done(film, &tiles, (done_mpp, target), info) {
                break;
            }
        }
        for ch in &chains {
            acceptance.add(ch.acceptance());
        }
        stats.passes = pass;
        film.splat_spp = done_mpp;
        let m = &mut stats.method;
        m.insert("mutation".into(), json!(self.p.mutation_name()));
        m.insert("b".into(), json!(b));
        m.insert("b_std_error".into(), json!(b_se));
        m.insert("b_bootstrap".into(), json!(boot.b));
        m.insert("b_bootstrap_std_error".into(), json!(boot.std_error));
        m.insert(
            "bootstrap_samples".into(),
            json!(boot.per_kind * boot.kinds.len()),
        );
        m.insert("bootstrap_seconds".into(), json!(bootstrap_secs));
        m.insert("chains".into(), json!(chains.len()));
        m.insert("mutations".into(), json!(done));
        m.insert(
            "mutations_per_pixel".into(),
            json!(done as f64 / pixels.max(1) as f64),
        );
        let acc = if veach {
            let mut a = serde_json::Map::new();
            let mut proposed = serde_json::Map::new();
            for k in Kind::ALL {
                a.insert(k.name().into(), json!(acceptance.rate(k as usize)));
                proposed.insert(k.name().into(), json!(acceptance.proposed[k as usize]));
            }
            a.insert("proposed".into(), proposed.into());
            serde_json::Value::Object(a)
        } else {
            json!({"large_step": acceptance.rate(0), "small_step": acceptance.rate(1),
                   "proposed": {"large_step": acceptance.proposed[0], "small_step": acceptance.proposed[1]}})
        };
        m.insert("acceptance".into(), acc);
        Ok(stats)
    }

    fn writes_passes(&self) -> bool {
        true
    }
    fn settings(&self) -> serde_json::Value {
        self.p.to_json()
    }
}

/// A chain of either family (the render loop drives both alike).
enum AnyChain {
    Pss(Chain),
    Veach(VeachChain),
}

impl AnyChain {
    fn run(
        &mut self,
        n: u64,
        scene: &crate::world::RenderScene,
        frame: &Frame,
        out: &mut Splats,
        st: &mut Stats,
    ) {
        match self {
            AnyChain::Pss(c) => c.run(n, scene, frame, out, st),
            AnyChain::Veach(c) => c.run(n, scene, frame, out, st),
        }
    }

    fn acceptance(&self) -> &Acceptance {
        match self {
            AnyChain::Pss(c) => &c.acceptance,
            AnyChain::Veach(c) => &c.acceptance,
        }
    }
}

impl MltParams {
    fn veach_weights(&self) -> [f64; 5] {
        [
            self.veach_large_step,
            self.veach_bidirectional,
            self.veach_lens,
            self.veach_caustic,
            self.veach_multi_chain,
        ]
    }

    fn mutation_name(&self) -> &'static str {
        crate::params::Choice::choice_name(&self.mutation)
    }
}
