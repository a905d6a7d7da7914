//! Light passes of a light subpath joined to the lens (the t = 1 strategy): the path read
//! from the camera is C, the joined vertex, the subpath's vertices back to the light, and
//! the light (L, or B for the environment and the sun). The joined vertex's value is split
//! between its diffuse lobe and the rest by their shares of f toward the lens, as next-event
//! estimation splits a camera path's last vertex.

use super::vertex::Vertex;
use crate::Rgb;
use crate::bsdf::{Bsdf, Frame, Lobe};
use crate::film::passes::PassSample;
use crate::lpe::{PassSet, PathPasses, Symbol};
use crate::world::RenderScene;
use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

/// Add `value`, the contribution of light subpath `path[..s]` joined to the lens point
/// `lens`, to the passes of `set` it belongs to (`out.values`, cleared first).
pub fn joined_to_lens(
    scene: &RenderScene,
    set: &PassSet,
    path: &[Vertex],
    s: usize,
    lens: Vec3,
    value: Rgb,
    out: &mut PassSample,
) {
    out.clear();
    let end = if path[0].is_infinite(scene) {
        Symbol::Background
    } else {
        Symbol::Light
    };
    let camera = PathPasses::new(set);
    let q = &path[s - 1];
    let bsdf = match q.material {
        Some(m) if s > 1 => scene.bsdf_at(m, q.uv),
        // the light itself seen by the lens (C L)
        _ => return camera.add(end, value, out),
    };
    let frame = Frame::from_normal(q.ns);
    let (wo, wi) = (
        frame.to_local((lens - q.p).normalize()),
        frame.to_local(q.wo),
    );
    let crossed = wo.z * wi.z < 0.0;
    let fd = if crossed {
        Rgb::ZERO
    } else {
        bsdf.diffuse_albedo(wo) * FRAC_1_PI
    };
    let share = Bsdf::diffuse_share(fd, bsdf.eval(wo, wi));
    for (lobe, v) in [
        (Lobe::Diffuse, value * share),
        (Lobe::Glossy, value * (Rgb::ONE - share)),
    ] {
        if v == Rgb::ZERO {
            continue;
        }
        let mut p = camera;
        p.scatter(Symbol::scatter(lobe, crossed));
        for x in path[1..s - 1].iter().rev() {
            p.scatter(x.scatter.unwrap_or(Symbol::Reflect(Lobe::Diffuse)));
        }
        p.add(end, v, out);
    }
}
