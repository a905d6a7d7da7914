//! Light passes of a bidirectional strategy: `t` camera-side vertices joined to `s`
//! light-side ones (light tracing's t = 1 among them). Read from the camera the path is C,
//! the scattering vertices toward the light, and the emitter (L, or B for the environment
//! and lights at infinity). A vertex is labelled by the lobe its subpath sampled there —
//! except the one the camera sees and the two a connection joins, which were not sampled
//! toward their neighbours: their contribution is split between the diffuse lobe and the
//! rest by their shares of f, as `pt` splits its first vertex and its next-event estimates
//! (Cycles' definition of its Diffuse and Glossy passes).

use super::connect::Connection;
use super::vertex::Vertex;
use crate::Rgb;
use crate::bsdf::{Frame, Lobe};
use crate::film::passes::PassSample;
use crate::lpe::{PassSet, PathPasses, Symbol};
use crate::world::RenderScene;

/// One scattering vertex of the path, read from the camera: its label, or the diffuse
/// share of f by which it is split between `Reflect(Diffuse)` and `Reflect(Glossy)`.
enum Step {
    Label(Symbol),
    Split(Rgb),
}

/// Add `value`, the contribution of `camera` (its t vertices, the lens first) joined to
/// `light` (its s vertices, the light first; s = 0: the camera side ends on an emitter),
/// to the passes of `set` it belongs to (`out.values`, cleared first).
pub fn strategy_passes(
    scene: &RenderScene,
    set: &PassSet,
    camera: &[Vertex],
    light: &[Vertex],
    value: Rgb,
    out: &mut PassSample,
) {
    out.clear();
    let (t, s) = (camera.len(), light.len());
    // the path from the camera: camera[0..t], then light[s-1..0]
    let at = |i: usize| {
        if i < t {
            &camera[i]
        } else {
            &light[s - 1 - (i - t)]
        }
    };
    let n = t + s;
    let emitter = at(n - 1);
    let end = if emitter.is_infinite(scene) {
        Symbol::Background
    } else {
        Symbol::Light
    };
    let mut steps = Vec::with_capacity(n);
    for i in 1..n - 1 {
        let v = at(i);
        // walk vertices carry the label of the direction their subpath took on from them
        let walked = if i < t { i + 1 < t } else { i > t };
        if i > 1 && walked {
            steps.push(Step::Label(
                v.scatter_symbol(scene)
                    .unwrap_or(Symbol::Reflect(Lobe::Diffuse)),
            ));
            continue;
        }
        let Some(m) = v.material else {
            return;
        };
        if v.delta {
            // the camera sees a mirror: its sampled (singular) lobe
            steps.push(Step::Label(
                v.scatter_symbol(scene)
                    .unwrap_or(Symbol::Reflect(Lobe::Singular)),
            ));
            continue;
        }
        let (to_camera, to_light) = (at(i - 1), at(i + 1));
        let toward_camera = if i < t {
            v.wo
        } else {
            v.direction_to(scene, to_camera)
        };
        let toward_light = if i < t {
            v.direction_to(scene, to_light)
        } else {
            v.wo
        };
        let frame = Frame::from_normal(v.ns);
        let (wo, wi) = (frame.to_local(toward_camera), frame.to_local(toward_light));
        if wo.z * wi.z < 0.0 {
            steps.push(Step::Label(Symbol::Transmit(Lobe::Glossy)));
            continue;
        }
        let bsdf = scene.bsdf_at(m, v.uv, v.hit);
        steps.push(Step::Split(bsdf.diffuse_share(wo, bsdf.eval(wo, wi))));
    }
    branch(PathPasses::new(set), value, &steps, end, out);
}

/// Every labelling of `steps` (two at each split), each with its share of `value`.
fn branch(p: PathPasses, value: Rgb, steps: &[Step], end: Symbol, out: &mut PassSample) {
    let Some((step, rest)) = steps.split_first() else {
        return p.add(end, value, out);
    };
    match step {
        Step::Label(sym) => {
            let mut q = p;
            q.scatter(*sym);
            branch(q, value, rest, end, out);
        }
        Step::Split(share) => {
            for (lobe, w) in [(Lobe::Diffuse, *share), (Lobe::Glossy, Rgb::ONE - *share)] {
                if w != Rgb::ZERO {
                    let mut q = p;
                    q.scatter(Symbol::Reflect(lobe));
                    branch(q, value * w, rest, end, out);
                }
            }
        }
    }
}

/// [`strategy_passes`] of light tracing: `path[..s]` joined to the lens vertex `lens`.
pub fn joined_to_lens(
    scene: &RenderScene,
    set: &PassSet,
    path: &[Vertex],
    s: usize,
    lens: &Vertex,
    value: Rgb,
    out: &mut PassSample,
) {
    strategy_passes(
        scene,
        set,
        std::slice::from_ref(lens),
        &path[..s],
        value,
        out,
    );
}

/// [`strategy_passes`] of connection `c` of `camera` (its t vertices) and `light` (its s),
/// the vertex the strategy sampled (the lens for t = 1, the light point for s = 1) in place.
pub fn connection_passes(
    scene: &RenderScene,
    set: &PassSet,
    (camera, light): (&[Vertex], &[Vertex]),
    c: &Connection,
    out: &mut PassSample,
) {
    let one = c.sampled.map(|v| [v]);
    let (cs, ls) = match (&one, light.len(), camera.len()) {
        (Some(v), _, 1) => (&v[..], light),
        (Some(v), 1, _) => (camera, &v[..]),
        _ => (camera, light),
    };
    strategy_passes(scene, set, cs, ls, c.value, out);
}
