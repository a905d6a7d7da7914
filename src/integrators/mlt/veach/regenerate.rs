//! Refilling a gap in a path — the bidirectional mutation's "add a subpath" and the large
//! step's fresh path: keep z₀ … z_l and z_m … z_k, add `s` vertices by a light walk from
//! z_l and `t` by a camera walk from z_m, and join the two ends by a connection (one
//! shadow ray). Every strategy's density is a product of the path's vertex densities
//! ([`gap_density`]).
//!
//! Rules (the same in generation and in the densities, so that each move has the reverse
//! the densities assume): a light walk does not start again from a kept light point
//! (l = 0, s ≥ 1 is never used), nor a camera walk from a kept lens point (m = k, t ≥ 1);
//! a regenerated lens (m past the end) comes from the camera end (t ≥ 1: the lens alone,
//! t = 1, is a connection to a lens point chosen as `bdpt`'s t = 1 does); without a light
//! walk (l = −1, s = 0) the camera walk must end on an emitting surface.

use super::sampler::RngSampler;
use crate::Rgb;
use crate::bsdf::Transport;
use crate::integrators::mlt::contribution::Frame;
use crate::sampling::hash::Pcg32;
use crate::subpath::connect::spawn_toward;
use crate::subpath::path_space::Densities;
use crate::subpath::{
    Limits, RouletteScale, Vertex, VertexKind, WalkStart, camera_subpath, light_subpath,
    random_walk, visible,
};
use crate::transport::Stats;
use crate::world::RenderScene;
use glam::Vec2;

const NO_ROULETTE: usize = usize::MAX;

fn limits(max_vertices: usize) -> Limits {
    Limits {
        max_vertices,
        rr_depth: NO_ROULETTE,
        rr_scale: RouletteScale::Absolute,
    }
}

/// Continue a walk from `v` (reached from `prev`) by `count` vertices: the edge prev → v
/// is traced again (so the engine's walk does the scattering at v), then the walk goes
/// on. Returns the new vertices in walk order and whether v scattered by a delta lobe.
fn extend_from(
    scene: &RenderScene,
    (prev, v): (&Vertex, &Vertex),
    count: usize,
    mode: Transport,
    sampler: &mut RngSampler,
    stats: &mut Stats,
) -> Option<(Vec<Vertex>, bool)> {
    let o = spawn_toward(prev, v.p);
    let d = (v.p - o).normalize();
    let mut path = vec![*prev];
    let start = WalkStart {
        o,
        d,
        beta: Rgb::ONE,
        pdf_dir: 1.0,
        mode,
    };
    random_walk(
        scene,
        start,
        limits(2 + count),
        (sampler, 0),
        &mut path,
        stats,
    );
    if path.len() != 2 + count {
        return None;
    }
    // the traced edge must end where it did
    let tol = 1e-4 * (1.0 + (v.p - prev.p).length() + v.p.abs().max_element());
    if (path[1].p - v.p).length() > tol {
        return None;
    }
    Some((path[2..].to_vec(), path[1].delta))
}

/// A uniform crop pixel's full-frame corner.
fn crop_pixel(frame: &Frame, rng: &mut Pcg32) -> Vec2 {
    let c = frame.crop;
    let x = ((rng.next_f32() * c.w as f32) as u32).min(c.w - 1);
    let y = ((rng.next_f32() * c.h as f32) as u32).min(c.h - 1);
    Vec2::new((c.x + x) as f32, (c.y + y) as f32)
}

/// Which part of the source is kept (z₀ … z_l, l = −1: none; z_m … z_k, m = k + 1: none)
/// and how many vertices the light and camera walks add.
#[derive(Clone, Copy, Debug)]
pub struct Gap {
    pub l: isize,
    pub m: usize,
    pub s: usize,
    pub t: usize,
}

/// Refill gap `g` of path `x` (empty for a fresh path). None when a walk ends early, the
/// connection is not possible or occluded.
pub fn regenerate(
    scene: &RenderScene,
    frame: &Frame,
    x: &[Vertex],
    g: Gap,
    rng: &mut Pcg32,
    stats: &mut Stats,
) -> Option<Vec<Vertex>> {
    let k = x.len() as isize - 1;
    let Gap { l, m, s, t } = g;
    let mut light: Vec<Vertex> = Vec::new();
    if l < 0 {
        if s > 0 {
            let mut sm = RngSampler::new(rng);
            light_subpath(scene, (&mut sm, 0), limits(s), &mut light, stats);
            if light.len() != s {
                return None;
            }
        }
    } else {
        let l = l as usize;
        light.extend_from_slice(&x[..=l]);
        if s > 0 {
            if l == 0 {
                return None;
            }
            let mut sm = RngSampler::new(rng);
            let (new, delta) = extend_from(
                scene,
                (&x[l - 1], &x[l]),
                s,
                Transport::Importance,
                &mut sm,
                stats,
            )?;
            light[l].delta = delta;
            light.extend(new);
        } else {
            light[l].delta = false;
        }
    }
    let mut eye: Vec<Vertex> = Vec::new(); // lens first
    if m as isize > k {
        match t {
            0 => return None,
            1 => {
                let a = light.last()?;
                let cs = scene
                    .camera
                    .sample_wi(a.p, Vec2::new(rng.next_f32(), rng.next_f32()))?;
                eye.push(Vertex::camera(cs.p, false));
            }
            _ => {
                let corner = crop_pixel(frame, rng);
                let mut sm = RngSampler::new(rng);
                camera_subpath(scene, corner, &mut sm, limits(t), &mut eye, stats);
                if eye.len() != t {
                    return None;
                }
            }
        }
    } else {
        eye.extend(x[m..].iter().rev());
        let last = eye.len() - 1;
        if t > 0 {
            if m as isize == k {
                return None;
            }
            let mut sm = RngSampler::new(rng);
            let (new, delta) = extend_from(
                scene,
                (&x[m + 1], &x[m]),
                t,
                Transport::Radiance,
                &mut sm,
                stats,
            )?;
            eye[last].delta = delta;
            eye.extend(new);
        } else {
            eye[last].delta = false;
        }
    }
    let b = eye.last()?;
    match light.last() {
        Some(a) => {
            let a_ok = light.len() == 1 || (!a.delta && a.connectible(scene));
            if !a_ok || b.delta || !b.connectible(scene) {
                return None;
            }
            let ignore = a.light.filter(|_| a.kind == VertexKind::Light);
            if !visible(scene, a, b, ignore, stats) {
                return None;
            }
        }
        None => {
            if !(b.is_on_surface() && b.is_emitter(scene) && !b.is_delta_light(scene)) {
                return None;
            }
        }
    }
    light.extend(eye.iter().rev());
    Some(light)
}

/// Density of refilling the gap between kept z₀ … z_l and z_m … z_k of path `z` with `s`
/// light-walk vertices (the rest from the camera end): a product of the path's vertex
/// densities; 0 for what [`regenerate`] never does.
pub fn gap_density(
    scene: &RenderScene,
    z: &[Vertex],
    dens: &Densities,
    (l, m): (isize, usize),
    s: usize,
) -> f64 {
    let k = z.len() - 1;
    let n = m as isize - l - 1;
    if n < 0 || s as isize > n || dens.light.len() != z.len() {
        return 0.0;
    }
    let t = n as usize - s;
    if (l == 0 && s > 0) || (m == k && t > 0) || (m == k + 1 && t == 0) {
        return 0.0;
    }
    let a = l + s as isize;
    if a >= 0 {
        let (za, zb) = (&z[a as usize], &z[a as usize + 1]);
        // a light point is always joinable; a scattering vertex needs a non-delta lobe
        let a_ok = a == 0 || (!za.delta && za.connectible(scene));
        if !a_ok || zb.delta || !zb.connectible(scene) {
            return 0.0;
        }
    } else if !(z[0].is_on_surface() && z[0].is_emitter(scene) && !z[0].is_delta_light(scene)) {
        return 0.0;
    }
    let mut p = 1.0f64;
    for i in (l + 1)..=a {
        p *= dens.light[i as usize];
    }
    for i in (a + 1) as usize..m {
        p *= dens.eye[i];
    }
    p
}
