//! What a state of the chain is worth: the path (or paths) its primary sample makes, as
//! contributions to crop pixels, and the scalar the chain is proportional to, the sum of
//! their luminances.
//!
//! - **Multiplexed** (Hachisuka et al. 2014): the chain has a fixed path length k; the
//!   state's first coordinate picks one of the k + 1 strategies (s, t), s + t = k + 1; the
//!   camera subpath gets exactly t vertices, the light subpath s, both without Russian
//!   roulette; the value is the strategy's MIS-weighted contribution times k + 1.
//! - **PSSMLT** (Kelemen et al. 2002): the state is one whole `bdpt` sample (every
//!   strategy of every length up to `max_depth`); its value is all of them together.
//!
//! Units: a pixel's value is N · E[contribution to it], N the crop's pixel count, when
//! the camera pixel is chosen uniformly over the crop. A t = 1 splat from `connect` is in
//! the units of light tracing (full frame W·H · E), so it is scaled by W·H / N.

use crate::Rgb;
use crate::cache::record::LUMINANCE;
use crate::film::Rect;
use crate::film::passes::PassSample;
use crate::lpe::PassSet;
use crate::sampling::{Sampler, dims};
use crate::subpath::connect::Connection;
use crate::subpath::passes::connection_passes;
use crate::subpath::{
    Heuristic, Limits, RouletteScale, Strategy, Vertex, camera_subpath, connect, light_subpath,
};
use crate::transport::Stats;
use crate::world::RenderScene;
use glam::Vec2;
use std::cell::RefCell;

/// The kind of state a chain explores.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StateKind {
    /// Multiplexed MLT, paths of exactly this many segments.
    Multiplexed { length: usize },
    /// A full bidirectional sample of paths up to `max_depth` segments.
    Bidirectional { max_depth: usize },
}

/// A state's contributions (crop pixel, value) and its scalar contribution.
#[derive(Clone, Debug, Default)]
pub struct Contribution {
    pub items: Vec<(u32, Rgb)>,
    pub f: f32,
    /// The items' light-pass values (one per pass each, in item order; empty without
    /// passes).
    pub passes: Vec<Rgb>,
}

impl Contribution {
    fn clear(&mut self) {
        self.items.clear();
        self.f = 0.0;
        self.passes.clear();
    }

    /// Add item (pixel, value) and, with passes, the passes of strategy `camera` × `light`
    /// that made it, scaled like the value by `k`.
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        scene: &RenderScene,
        frame: &Frame,
        item: (u32, Rgb),
        (camera, light): (&[Vertex], &[Vertex]),
        c: &Connection,
        k: f32,
        scratch: &mut PassSample,
    ) {
        self.items.push(item);
        if let Some(set) = frame.passes {
            connection_passes(scene, set, (camera, light), c, scratch);
            self.passes.extend(scratch.values.iter().map(|v| *v * k));
        }
    }
}

/// Where the chains' images go: the crop and the splat unit conversion, and the light
/// passes the contributions are classified into (None: none).
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    pub full: (u32, u32),
    pub crop: Rect,
    pub passes: Option<&'a PassSet>,
}

impl Frame<'_> {
    pub fn crop_index(&self, film: Vec2) -> Option<u32> {
        if !(film.x >= 0.0 && film.y >= 0.0) {
            return None;
        }
        let (x, y) = (film.x as u32, film.y as u32);
        let c = self.crop;
        if x < c.x || y < c.y || x >= c.x + c.w || y >= c.y + c.h {
            return None;
        }
        Some((y - c.y) * c.w + (x - c.x))
    }

    /// W·H / N: light-tracing splat units to the chain's.
    pub fn splat_factor(&self) -> f32 {
        (self.full.0 as f64 * self.full.1 as f64 / self.crop.area() as f64) as f32
    }

    /// The camera pixel of the state (uniform over the crop): its full-frame corner and
    /// crop index.
    fn pixel(&self, sampler: &mut impl Sampler) -> (Vec2, u32) {
        sampler.set_dimension(dims::MLT_CONTROL + 1);
        let u = sampler.next_2d();
        let c = self.crop;
        let x = ((u.x * c.w as f32) as u32).min(c.w - 1);
        let y = ((u.y * c.h as f32) as u32).min(c.h - 1);
        (Vec2::new((c.x + x) as f32, (c.y + y) as f32), y * c.w + x)
    }
}

thread_local! {
    static PATHS: RefCell<(Vec<Vertex>, Vec<Vertex>)> = const { RefCell::new((Vec::new(), Vec::new())) };
}

/// Evaluate the state `sampler` holds into `out`.
pub fn evaluate(
    scene: &RenderScene,
    frame: &Frame,
    kind: StateKind,
    sampler: &mut impl Sampler,
    out: &mut Contribution,
    stats: &mut Stats,
) {
    out.clear();
    PATHS.with(|paths| {
        let (cam, light) = &mut *paths.borrow_mut();
        match kind {
            StateKind::Multiplexed { length } => {
                multiplexed(scene, frame, length, sampler, (cam, light), out, stats)
            }
            StateKind::Bidirectional { max_depth } => {
                bidirectional(scene, frame, max_depth, sampler, (cam, light), out, stats)
            }
        }
    });
    let mut f = 0.0f32;
    for (_, v) in &out.items {
        f += v.dot(LUMINANCE);
    }
    // a NaN or infinite sample is no state the chain may move to
    out.f = if f.is_finite() && f > 0.0 { f } else { 0.0 };
    if out.f == 0.0 {
        if !f.is_finite() {
            stats.bad_samples += 1;
        }
        out.items.clear();
    }
}

const NO_ROULETTE: usize = usize::MAX;

/// The multiplexed state's strategy (s, t), connection and camera pixel, its subpaths
/// left in `cam` and `light` (None: no contribution).
fn multiplexed_parts(
    scene: &RenderScene,
    frame: &Frame,
    length: usize,
    sampler: &mut impl Sampler,
    (cam, light): (&mut Vec<Vertex>, &mut Vec<Vertex>),
    stats: &mut Stats,
) -> Option<(Strategy, Connection, u32)> {
    let strategies = length + 1;
    sampler.set_dimension(dims::MLT_CONTROL);
    let s = ((sampler.next_1d() * strategies as f32) as usize).min(strategies - 1);
    let t = strategies - s;
    let (corner, pixel) = frame.pixel(sampler);
    let lim = |max_vertices| Limits {
        max_vertices,
        rr_depth: NO_ROULETTE,
        rr_scale: RouletteScale::Absolute,
    };
    camera_subpath(scene, corner, sampler, lim(t), cam, stats);
    if cam.len() != t {
        return None;
    }
    light_subpath(scene, (sampler, dims::LIGHT_SUBPATH), lim(s), light, stats);
    if light.len() != s {
        return None;
    }
    let dim = connection_dims(s, t);
    let st = Strategy { s, t };
    let c = connect(
        scene,
        light,
        cam,
        st,
        (sampler, dim),
        Some(Heuristic::Power),
        stats,
    )?;
    Some((st, c, pixel))
}

fn multiplexed(
    scene: &RenderScene,
    frame: &Frame,
    length: usize,
    sampler: &mut impl Sampler,
    (cam, light): (&mut Vec<Vertex>, &mut Vec<Vertex>),
    out: &mut Contribution,
    stats: &mut Stats,
) {
    let Some((_, c, pixel)) = multiplexed_parts(
        scene,
        frame,
        length,
        sampler,
        (&mut *cam, &mut *light),
        stats,
    ) else {
        return;
    };
    let n = (length + 1) as f32;
    let mut scratch = PassSample::new(frame.passes.map_or(0, |p| p.len()));
    let sub = (&cam[..], &light[..]);
    match c.film {
        Some(film) => {
            if let Some(i) = frame.crop_index(film) {
                let k = n * frame.splat_factor();
                out.push(scene, frame, (i, c.value * k), sub, &c, k, &mut scratch);
            }
        }
        None => out.push(scene, frame, (pixel, c.value * n), sub, &c, n, &mut scratch),
    }
}

/// The path of the multiplexed state `sampler` holds, light point first, lens last, with
/// its strategy and connection (for Veach's mutations, which start from these states).
pub fn multiplexed_path(
    scene: &RenderScene,
    frame: &Frame,
    length: usize,
    sampler: &mut impl Sampler,
    stats: &mut Stats,
) -> Option<(Vec<Vertex>, Strategy, Connection)> {
    let (mut cam, mut light) = (Vec::new(), Vec::new());
    let (st, c, _) =
        multiplexed_parts(scene, frame, length, sampler, (&mut cam, &mut light), stats)?;
    let Strategy { s, t } = st;
    let mut z: Vec<Vertex> = light[..s].to_vec();
    // s = 1 samples its light point (but for (1, 1), whose sampled vertex is the lens)
    if s == 1 && t > 1 {
        z[0] = c.sampled?;
    }
    let first_eye = z.len();
    z.extend(cam[..t].iter().rev());
    if t == 1 {
        z[first_eye] = c.sampled?;
    }
    Some((z, st, c))
}

/// `bdpt`'s connection dimensions of strategy (s, t).
fn connection_dims(s: usize, t: usize) -> u32 {
    if t == 1 {
        dims::BDPT_T1 + dims::CONNECTION * s as u32
    } else {
        dims::BDPT_S1 + dims::CONNECTION * t as u32
    }
}

fn bidirectional(
    scene: &RenderScene,
    frame: &Frame,
    max_depth: usize,
    sampler: &mut impl Sampler,
    (cam, light): (&mut Vec<Vertex>, &mut Vec<Vertex>),
    out: &mut Contribution,
    stats: &mut Stats,
) {
    let (corner, pixel) = frame.pixel(sampler);
    let lim = |max_vertices| Limits {
        max_vertices,
        rr_depth: NO_ROULETTE,
        rr_scale: RouletteScale::Absolute,
    };
    camera_subpath(scene, corner, sampler, lim(max_depth + 1), cam, stats);
    light_subpath(
        scene,
        (sampler, dims::LIGHT_SUBPATH),
        lim(max_depth),
        light,
        stats,
    );
    let mut l = Rgb::ZERO;
    let k = frame.passes.map_or(0, |p| p.len());
    let mut scratch = PassSample::new(k);
    // the camera pixel's passes, summed over its strategies
    let mut at_pixel = vec![Rgb::ZERO; k];
    for t in 1..=cam.len() {
        for s in 0..=light.len() {
            if s + t < 2 || s + t - 1 > max_depth {
                continue;
            }
            let Some(c) = connect(
                scene,
                light,
                cam,
                Strategy { s, t },
                (sampler, connection_dims(s, t)),
                Some(Heuristic::Power),
                stats,
            ) else {
                continue;
            };
            let sub = (&cam[..t], &light[..s]);
            match c.film {
                Some(film) => {
                    if let Some(i) = frame.crop_index(film) {
                        let f = frame.splat_factor();
                        out.push(scene, frame, (i, c.value * f), sub, &c, f, &mut scratch);
                    }
                }
                None => {
                    l += c.value;
                    if let Some(set) = frame.passes {
                        connection_passes(scene, set, sub, &c, &mut scratch);
                        for (a, v) in at_pixel.iter_mut().zip(&scratch.values) {
                            *a += *v;
                        }
                    }
                }
            }
        }
    }
    if l.max_element() > 0.0 || !l.is_finite() {
        out.items.push((pixel, l));
        out.passes.extend_from_slice(&at_pixel);
    }
}
