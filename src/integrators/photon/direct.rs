//! Direct light at a surface point by next-event estimation: one light
//! chosen by power, one point on it, a shadow ray (light sampling only; no
//! MIS partner, so it is the whole of the direct light from every light
//! type, delta lights included, and emitters hit by later rays must not be
//! counted again).

use crate::Rgb;
use crate::bsdf::{Bsdf, Frame};
use crate::integrators::Stats;
use crate::integrators::pt::direct_light_with;
use crate::render::scene::{Interaction, RenderScene};
use glam::{Vec2, Vec3};

/// L_direct(x → wo) · (one sample), `wo` toward the viewer in world space: `pt`'s next-event
/// estimator with full weight (no MIS partner).
pub fn direct_light(
    scene: &RenderScene,
    si: &Interaction,
    bsdf: &Bsdf,
    wo_world: Vec3,
    ul: f32,
    u: Vec2,
    stats: &mut Stats,
) -> Rgb {
    let frame = Frame::from_normal(si.ns);
    let wo = frame.to_local(wo_world);
    // the viewer must be on the side the shading frame says (no light leaks)
    if wo_world.dot(si.ng) * wo.z <= 0.0 {
        return Rgb::ZERO;
    }
    direct_light_with(scene, si, bsdf, &frame, wo, ul, u, false, stats)
}
