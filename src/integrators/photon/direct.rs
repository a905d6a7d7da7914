//! Direct light at a surface point by next-event estimation: one light
//! chosen by power, one point on it, a shadow ray (light sampling only; no
//! MIS partner, so it is the whole of the direct light from every light
//! type, delta lights included, and emitters hit by later rays must not be
//! counted again).

use crate::Rgb;
use crate::bsdf::{Bsdf, Frame};
use crate::geometry::offset_ray_origin;
use crate::integrators::Stats;
use crate::render::scene::{Interaction, RenderScene};
use glam::{Vec2, Vec3};

/// L_direct(x → wo) · (one sample), `wo` toward the viewer in world space.
pub fn direct_light(
    scene: &RenderScene,
    si: &Interaction,
    bsdf: &Bsdf,
    wo_world: Vec3,
    ul: f32,
    u: Vec2,
    stats: &mut Stats,
) -> Rgb {
    let Some((li, pmf)) = scene.lights.choose(ul) else {
        return Rgb::ZERO;
    };
    let light = &scene.lights.lights[li as usize];
    let Some(ls) = light.sample_li(si.p, u) else {
        return Rgb::ZERO;
    };
    if !(ls.pdf > 0.0) || !(ls.li.max_element() > 0.0) {
        return Rgb::ZERO;
    }
    let frame = Frame::from_normal(si.ns);
    let wo = frame.to_local(wo_world);
    let wi = frame.to_local(ls.wi);
    if ls.wi.dot(si.ng) * wi.z <= 0.0 || wo_world.dot(si.ng) * wo.z <= 0.0 {
        return Rgb::ZERO;
    }
    let f = bsdf.eval(wo, wi) * wi.z.abs();
    if !(f.max_element() > 0.0) {
        return Rgb::ZERO;
    }
    let origin = si.spawn(ls.wi);
    stats.rays += 1;
    let blocked = if ls.infinite {
        scene.occluded_dir(origin, ls.wi, f32::INFINITY, Some(li))
    } else {
        let target = if ls.n == Vec3::ZERO {
            ls.target
        } else {
            let side = if ls.n.dot(ls.wi) < 0.0 { ls.n } else { -ls.n };
            offset_ray_origin(ls.target, side)
        };
        scene.occluded_to(origin, target, Some(li))
    };
    if blocked {
        return Rgb::ZERO;
    }
    f * ls.li / (pmf * ls.pdf)
}
