//! The lens perturbation and the multi-chain perturbation (Veach 1997 §11.4.3): move the
//! film position by a distance drawn between r1 and r2 pixels (log-uniform, uniform
//! azimuth), trace from the same lens point through the camera's specular chain — the
//! same number of specular vertices, each reflecting or transmitting as before — to the
//! first non-specular vertex z_c, and join it to z_{c−1}. Where z_{c−1} is specular too
//! (E S* D S+ D …: caustics seen through glass) the lens perturbation does not apply and
//! the multi-chain perturbation continues instead: the direction leaving each such diffuse
//! vertex is turned by a small angle and the next chain is traced, until a non-specular
//! vertex follows one. Pinhole cameras only (a thin lens is not applicable: null move).

use super::moves::{Move, Proposal, Sizes};
use super::path::PathState;
use super::trace::{dir, exp_between, perturb_direction, trace_role};
use crate::bsdf::Transport;
use crate::camera::Lens;
use crate::integrators::mlt::contribution::Frame;
use crate::sampling::hash::Pcg32;
use crate::scene::RayKind;
use crate::subpath::{VertexKind, visible};
use crate::transport::Stats;
use crate::world::RenderScene;
use glam::Vec2;

/// The vertex the retrace joins to the rest (c, then z_{c−1} is kept) and whether it
/// crosses more than one specular chain; None when the camera's chains reach the light.
pub fn structure(x: &PathState) -> Option<(usize, bool)> {
    let z = &x.z;
    let k = x.segments();
    let mut i = k - 1;
    let mut multi = false;
    loop {
        while i > 0 && z[i].delta {
            i -= 1;
        }
        if i == 0 {
            return None;
        }
        if !z[i - 1].delta {
            return Some((i, multi));
        }
        multi = true;
        i -= 1;
    }
}

pub fn propose(
    scene: &RenderScene,
    frame: &Frame,
    sz: &Sizes,
    x: &PathState,
    multi_chain: bool,
    rng: &mut Pcg32,
    stats: &mut Stats,
) -> Proposal {
    if !matches!(scene.camera.lens, Lens::Pinhole) || x.segments() < 2 {
        return Proposal::NotApplicable;
    }
    let Some((c, multi)) = structure(x) else {
        return Proposal::NotApplicable;
    };
    if multi != multi_chain {
        return Proposal::NotApplicable;
    }
    let k = x.segments();
    let r = exp_between(sz.lens_radius, rng.next_f32());
    let phi = std::f32::consts::TAU * rng.next_f32();
    let film = x.film + Vec2::new(phi.cos(), phi.sin()) * r;
    let (_, d) = scene.camera.generate_ray(film, Vec2::ZERO);
    let mut z = x.z.clone();
    let (mut o, mut d) = (z[k].p, d);
    for i in (c..k).rev() {
        let kind = if i == k - 1 {
            RayKind::Camera
        } else {
            RayKind::Diffuse
        };
        let Some((v, si, next)) = trace_role(
            scene,
            (o, d),
            kind,
            &x.z[i],
            (&x.z[i + 1], &x.z[i - 1]),
            Transport::Radiance,
        ) else {
            return Proposal::Failed;
        };
        z[i] = v;
        if i == c {
            break;
        }
        d = match next {
            Some(w) => w,
            // a diffuse vertex between chains: turn the direction it left by
            None => perturb_direction(dir(&x.z[i], &x.z[i - 1]), sz.angle, rng),
        };
        o = si.spawn(d);
    }
    let (a, b) = (&z[c - 1], &z[c]);
    if (c - 1 > 0 && !a.connectible(scene)) || !b.connectible(scene) {
        return Proposal::Failed;
    }
    let ignore = a.light.filter(|_| a.kind == VertexKind::Light);
    if !visible(scene, b, a, ignore, stats) {
        return Proposal::Failed;
    }
    let y = PathState::new(scene, frame, z);
    if y.c.f == 0.0 {
        return Proposal::Failed;
    }
    Proposal::Moved {
        y,
        mv: Move::Lens { c },
    }
}
