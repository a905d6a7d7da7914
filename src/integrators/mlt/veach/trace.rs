//! What the perturbations share: distances and angles drawn from Veach's exponential
//! distribution between a smallest and a largest size (most moves small, some large),
//! direction perturbation at uniform azimuth, their densities (symmetric: they depend only
//! on how far the new state is from the old), and tracing one segment to a new vertex that
//! takes the old vertex's role (delta or not, reflection or transmission).

use crate::bsdf::Transport;
use crate::sampling::hash::Pcg32;
use crate::scene::RayKind;
use crate::subpath::Vertex;
use crate::subpath::path_space::{delta_direction, reflects};
use crate::world::{Interaction, RenderScene};
use glam::{DVec3, Vec3};

/// Sizes between `lo` and `hi` with density ∝ 1/size (log-uniform).
pub fn exp_between((lo, hi): (f32, f32), u: f32) -> f32 {
    hi * (lo / hi).powf(u)
}

/// Density of a size `x` drawn by [`exp_between`] (clamped into the range: a size
/// recomputed from positions may round outside it).
pub fn exp_density((lo, hi): (f32, f32), x: f64) -> f64 {
    let x = x.clamp(lo as f64, hi as f64);
    1.0 / (x * (hi as f64 / lo as f64).ln())
}

/// `w` turned by an angle from `range` toward a uniform azimuth.
pub fn perturb_direction(w: Vec3, range: (f32, f32), rng: &mut Pcg32) -> Vec3 {
    let theta = exp_between(range, rng.next_f32());
    let phi = std::f32::consts::TAU * rng.next_f32();
    let (t, b) = w.any_orthonormal_pair();
    (w * theta.cos() + (t * phi.cos() + b * phi.sin()) * theta.sin()).normalize()
}

/// Solid-angle density of turning `a` into `b` by [`perturb_direction`].
pub fn direction_density(range: (f32, f32), a: Vec3, b: Vec3) -> f64 {
    let (a, b) = (a.as_dvec3(), b.as_dvec3());
    let theta = a.cross(b).length().atan2(a.dot(b));
    let theta = theta.clamp(range.0 as f64, range.1 as f64);
    exp_density(range, theta) / (std::f64::consts::TAU * theta.sin())
}

/// Unit direction from `a` to `b` in double precision (small perturbations).
pub fn dir(a: &Vertex, b: &Vertex) -> Vec3 {
    let d: DVec3 = b.p.as_dvec3() - a.p.as_dvec3();
    d.normalize().as_vec3()
}

/// Trace from `o` along `d` to the vertex taking `old`'s role in the path; for a delta
/// role also the direction it scatters to (as `old` did between `toward` — the side the
/// trace comes from — and `away`).
#[allow(clippy::too_many_arguments)]
pub fn trace_role(
    scene: &RenderScene,
    (o, d): (Vec3, Vec3),
    kind: RayKind,
    old: &Vertex,
    (toward, away): (&Vertex, &Vertex),
    mode: Transport,
) -> Option<(Vertex, Interaction, Option<Vec3>)> {
    let mut si = scene.intersect(o, d, f32::INFINITY, kind)?;
    si.material?;
    si.hit.path = old.hit.path; // the role's place on its path (Light Path's depths)
    let mut v = Vertex::surface(&si, -d, crate::Rgb::ONE);
    v.delta = old.delta;
    let next = if old.delta {
        Some(delta_direction(
            scene,
            &v,
            -d,
            reflects(old, toward, away),
            mode,
        )?)
    } else {
        None
    };
    Some((v, si, next))
}
