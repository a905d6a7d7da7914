//! First-hit AOVs (depth, shading normal, albedo) of a camera sample.

use crate::film::PixelSample;
use crate::world::{Interaction, RenderScene};
use glam::Vec3;

/// Record the camera ray's first hit `si` in `out`'s AOVs.
#[inline]
pub fn first_hit(scene: &RenderScene, si: &Interaction, out: &mut PixelSample) {
    out.depth = Some(si.t);
    out.normal = si.ns;
    out.albedo = scene.bsdf_ref(si).map_or(Vec3::ZERO, |b| b.albedo());
}
