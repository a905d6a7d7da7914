//! First-hit AOVs (depth, shading normal, albedo) of a camera sample.

use crate::film::PixelSample;
use crate::world::{Interaction, RenderScene};
use glam::Vec3;

/// Record the camera ray's first hit `si` in `out`'s AOVs (a holdout leaves it transparent).
#[inline]
pub fn first_hit(scene: &RenderScene, si: &Interaction, out: &mut PixelSample) {
    // a light's own shape is see-through for alpha (as Cycles' lights, which do not occlude)
    let light_shape = si.material.is_none() && si.light.is_some();
    out.transparency = if si.holdout || (light_shape && scene.film.transparent) {
        1.0
    } else {
        0.0
    };
    out.depth = Some(si.t);
    out.normal = si.ns;
    out.albedo = scene.bsdf_ref(si).map_or(Vec3::ZERO, |b| b.albedo());
}

/// A camera ray that escaped: transparent on a transparent film (alpha from camera rays).
#[inline]
pub fn camera_miss(scene: &RenderScene, out: &mut PixelSample) {
    out.transparency = if scene.film.transparent { 1.0 } else { 0.0 };
}
