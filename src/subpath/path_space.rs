//! Whole paths in path space (Veach 1997, ch. 8 and 11): a path z₀ … z_k from a light
//! point z₀ to a lens point z_k, its measurement contribution (the unweighted product of
//! emission, BSDFs, geometry terms and importance) and the densities with which the
//! bidirectional random walks sample each of its vertices from either end. The density of
//! any strategy, or of any way of regenerating part of a path, is a product of these — the
//! same densities the subpath vertices store (`pdf_fwd`/`pdf_rev`), recomputed for a path
//! that may have been assembled from pieces.
//!
//! Delta vertices (mirrors, smooth glass) have no finite densities or BSDF values; both are
//! taken with respect to the delta lobe: the BSDF as the lobe's coefficient and the
//! direction density as the probability of choosing that lobe. Their ratio is what a walk
//! multiplies its throughput by, so every ratio of contribution to density is the one the
//! walks and connections compute.

use super::vertex::{Vertex, VertexKind};
use crate::Rgb;
use crate::bsdf::{BsdfSample, Frame, Transport};
use crate::world::RenderScene;
use glam::{Vec2, Vec3};

/// The delta lobe of `v`'s BSDF that turns the world direction `from` (toward the vertex
/// the sampling comes from) into `to`: its sample (coefficient `f`, and in `pdf` the
/// probability of picking it among all lobes). None when no delta lobe does.
pub fn delta_lobe(
    scene: &RenderScene,
    v: &Vertex,
    from: Vec3,
    to: Vec3,
    mode: Transport,
) -> Option<BsdfSample> {
    let m = v.material?;
    let bsdf = scene.bsdf_at(m, v.uv, v.hit);
    let frame = Frame::from_normal(v.ns);
    let (wo, target) = (frame.to_local(from), frame.to_local(to));
    let q = bsdf.delta_probability(wo);
    let od = bsdf.only_delta()?;
    // the delta lobes are at most a reflection and a transmission, picked by uc in order
    for uc in [1e-4, 0.5, 1.0 - 1e-4] {
        if let Some(mut bs) = od.sample_mode(wo, uc, Vec2::splat(0.5), mode)
            && bs.delta
            && bs.wi.dot(target) > 1.0 - 1e-4
        {
            bs.pdf *= q;
            return Some(bs);
        }
    }
    None
}

/// The delta lobe of `v`'s BSDF from `from` that scatters to the same side as `reflect`
/// says (reflection or transmission): its world direction. For retracing a specular chain.
pub fn delta_direction(
    scene: &RenderScene,
    v: &Vertex,
    from: Vec3,
    reflect: bool,
    mode: Transport,
) -> Option<Vec3> {
    let m = v.material?;
    let od = scene.bsdf_at(m, v.uv, v.hit).only_delta()?;
    let frame = Frame::from_normal(v.ns);
    let wo = frame.to_local(from);
    for uc in [1e-4, 0.5, 1.0 - 1e-4] {
        if let Some(bs) = od.sample_mode(wo, uc, Vec2::splat(0.5), mode)
            && bs.delta
            && (bs.wi.z * wo.z > 0.0) == reflect
        {
            let wi = frame.to_world(bs.wi);
            // the geometric normal must agree with the shading frame on both sides
            if wi.dot(v.ng) * bs.wi.z > 0.0 && from.dot(v.ng) * wo.z > 0.0 {
                return Some(wi);
            }
        }
    }
    None
}

/// Whether the path scatters back to the side it came from at `v` (between `a` and `b`).
pub fn reflects(v: &Vertex, a: &Vertex, b: &Vertex) -> bool {
    (a.p - v.p).dot(v.ng) * (b.p - v.p).dot(v.ng) > 0.0
}

/// |cos| of `w` at `v` with its geometric normal (1 off surfaces: point lights, the lens).
fn cos_g(v: &Vertex, w: Vec3) -> f64 {
    if v.is_on_surface() {
        v.ng.dot(w).abs() as f64
    } else {
        1.0
    }
}

/// Solid angle at `a` to area at `b`: |cos θ_b| / d².
pub fn conversion(a: &Vertex, b: &Vertex) -> f64 {
    let w = b.p - a.p;
    let d2 = w.length_squared() as f64;
    if !(d2 > 0.0) {
        return 0.0;
    }
    cos_g(b, w.normalize()) / d2
}

/// Density (area measure at `to`) of sampling `to` from surface vertex `v` reached from
/// `from`. At a delta vertex: the lobe's choice probability, expressed (as the path's
/// contribution is) against the light-side direction — a light walk's refraction is
/// turned into it by the Jacobian dω_light / dω_eye = |cos_eye| / (η'² |cos_light|),
/// η' the relative index seen from the eye side (1 for a reflection).
fn scatter_density(
    scene: &RenderScene,
    v: &Vertex,
    (from, to): (&Vertex, &Vertex),
    toward_eye: bool,
) -> f64 {
    if !v.delta {
        return v.pdf(scene, Some(from), to) as f64;
    }
    let (wf, wt) = ((from.p - v.p).normalize(), (to.p - v.p).normalize());
    if !toward_eye {
        return delta_lobe(scene, v, wf, wt, Transport::Radiance)
            .map_or(0.0, |bs| bs.pdf as f64 * conversion(v, to));
    }
    let Some(choice) = delta_lobe(scene, v, wf, wt, Transport::Importance) else {
        return 0.0;
    };
    choice.pdf as f64 * delta_jacobian(scene, v, from, to) * conversion(v, to)
}

/// dω_light / dω_eye at delta vertex `v` between `light` and `eye`: |cos_eye| / (η'²
/// |cos_light|), η' the relative index seen from the eye side (1 for a reflection; 0
/// when no delta lobe joins the two). A walk or trace from the light side picks the eye-side
/// direction; the contribution's delta is against the light-side one.
pub fn delta_jacobian(scene: &RenderScene, v: &Vertex, light: &Vertex, eye: &Vertex) -> f64 {
    let (wl, we) = ((light.p - v.p).normalize(), (eye.p - v.p).normalize());
    let Some(seen) = delta_lobe(scene, v, we, wl, Transport::Radiance) else {
        return 0.0;
    };
    let (ce, cl) = (v.ns.dot(we).abs() as f64, v.ns.dot(wl).abs() as f64);
    let eta = seen.eta as f64;
    if !(cl > 0.0 && eta > 0.0) {
        return 0.0;
    }
    ce / (eta * eta * cl)
}

/// Each vertex's density when sampled from the light end (`light[i]`: light choice and
/// position for z₀, emission for z₁, BSDF sampling after; the lens z_k by a connection to
/// the camera) and from the camera end (`eye[i]`: the lens position for z_k, the camera
/// ray for z_{k−1} with the film drawn uniformly, `film_scale` times the full frame's
/// density, BSDF sampling after; z₀ only if it is on an emitting surface).
#[derive(Clone, Debug, Default)]
pub struct Densities {
    pub light: Vec<f64>,
    pub eye: Vec<f64>,
}

impl Densities {
    pub fn compute(scene: &RenderScene, z: &[Vertex], film_scale: f32, out: &mut Densities) {
        let n = z.len();
        out.light.clear();
        out.eye.clear();
        out.light.resize(n, 0.0);
        out.eye.resize(n, 0.0);
        if n < 2 {
            return;
        }
        let k = n - 1;
        let lens = &z[k];
        let (pos, _) = scene
            .camera
            .pdf_we(lens.p, (z[k - 1].p - lens.p).normalize());
        let pos = if pos > 0.0 {
            1.0 / scene.camera.lens_area() as f64
        } else {
            0.0
        };
        out.light[0] = z[0].pdf_light_origin(scene, &z[1]) as f64;
        if k > 1 {
            out.light[1] = z[0].pdf_light(scene, &z[1]) as f64;
        }
        for i in 2..k {
            out.light[i] = scatter_density(scene, &z[i - 1], (&z[i - 2], &z[i]), true);
        }
        out.light[k] = pos;
        out.eye[k] = pos;
        let d = (z[k - 1].p - lens.p).normalize();
        out.eye[k - 1] = scene.camera.pdf_we(lens.p, d).1 as f64
            * film_scale as f64
            * conversion(lens, &z[k - 1]);
        for i in (0..k - 1).rev() {
            out.eye[i] = scatter_density(scene, &z[i + 1], (&z[i + 2], &z[i]), false);
        }
        // a camera walk reaches z₀ only if it is a surface that emits
        let hittable = z[0].is_on_surface() && !z[0].is_delta_light(scene);
        if !hittable {
            out.eye[0] = 0.0;
        }
    }
}

/// What light point `z0` emits toward `z1`: its radiance, or for a delta light (point,
/// spot: no radiance) its intensity.
fn emission(scene: &RenderScene, z0: &Vertex, z1: &Vertex) -> Rgb {
    if !z0.is_delta_light(scene) {
        return z0.le(scene, z1);
    }
    let Some(l) = z0.light else {
        return Rgb::ZERO;
    };
    let d2 = (z1.p - z0.p).length_squared();
    match scene.lights.lights[l as usize].sample_li(z1.p, Vec2::ZERO) {
        Some(ls) => ls.li * d2,
        None => Rgb::ZERO,
    }
}

/// The measurement contribution of the path (z₀ on a light, z_k on the lens; visibility
/// assumed): L_e · Π G · Π f_s · W_e, with shading normals in the BSDFs (Veach §5.3:
/// f_s |cos_s| / |cos_g| on the light side) and geometric normals in G; W_e is the lens
/// position density times the full frame's film density times `film_scale` (zero off
/// the frame), so that W_e over the camera-ray density is 1. Zero for anything else.
pub fn contribution(scene: &RenderScene, z: &[Vertex], film_scale: f32) -> Rgb {
    let n = z.len();
    if n < 2 || z[n - 1].kind != VertexKind::Camera || !z[0].is_emitter(scene) {
        return Rgb::ZERO;
    }
    let k = n - 1;
    let mut f = emission(scene, &z[0], &z[1]);
    let mut g = 1.0f64;
    for i in 0..k {
        let w = z[i + 1].p - z[i].p;
        let d2 = w.length_squared() as f64;
        if !(d2 > 0.0) {
            return Rgb::ZERO;
        }
        let w = w.normalize();
        g *= cos_g(&z[i], w) * cos_g(&z[i + 1], w) / d2;
    }
    for i in 1..k {
        let v = &z[i];
        let (we, wl) = (
            (z[i + 1].p - v.p).normalize(),
            (z[i - 1].p - v.p).normalize(),
        );
        let fs = if v.delta {
            match delta_lobe(scene, v, we, wl, Transport::Radiance) {
                Some(bs) => bs.f,
                None => return Rgb::ZERO,
            }
        } else {
            let Some(m) = v.material else {
                return Rgb::ZERO;
            };
            let mut u = *v;
            u.wo = we;
            u.f_with(scene, &scene.bsdf_at(m, v.uv, v.hit), &z[i - 1], false)
        };
        let cg = v.ng.dot(wl).abs();
        if !(cg > 0.0) {
            return Rgb::ZERO;
        }
        f *= fs * (v.ns.dot(wl).abs() / cg);
        if f.max_element() <= 0.0 {
            return Rgb::ZERO;
        }
    }
    let lens = &z[k];
    let (pos, dir) = scene
        .camera
        .pdf_we(lens.p, (z[k - 1].p - lens.p).normalize());
    let we = pos as f64 * dir as f64 * film_scale as f64;
    let v = f * (g * we) as f32;
    if v.is_finite() { v } else { Rgb::ZERO }
}
