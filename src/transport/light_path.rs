//! The start of a light path: a light chosen by power, a point and direction
//! from its emission sampling, and the ray origin offset off its surface.

use crate::Rgb;
use crate::geometry::offset_ray_origin;
use crate::lights::emit::EmissionSample;
use crate::world::RenderScene;
use glam::{Vec2, Vec3};

/// A light path's first ray.
#[derive(Clone, Copy, Debug)]
pub struct LightStart {
    /// The light, and the probability it was chosen with.
    pub light: u32,
    pub pmf: f32,
    pub es: EmissionSample,
    /// A light at infinity (environment, sun): `es.p` lies on a disk behind the scene.
    pub infinite: bool,
    /// The emitter has a surface at `es.p` (area lights): the ray leaves it.
    pub on_surface: bool,
    /// Ray origin (offset off the light's surface to the side it leaves).
    pub origin: Vec3,
    /// |cos| between the surface normal and the ray (1 without a surface).
    pub cos: f32,
}

impl LightStart {
    /// The ray's throughput: Le · cos / (pmf · pdf_pos · pdf_dir).
    #[inline]
    pub fn beta(&self) -> Rgb {
        self.es.le * (self.cos / (self.pmf * self.es.pdf_pos * self.es.pdf_dir))
    }
}

/// Start a light path from light choice `ul`, position `up` and direction `ud`; None where
/// no light is chosen or the sample carries nothing (zero radiance or a zero density).
pub fn start_light_path(scene: &RenderScene, ul: f32, up: Vec2, ud: Vec2) -> Option<LightStart> {
    let (li, pmf) = scene.lights.choose(ul)?;
    let light = &scene.lights.lights[li as usize];
    let es = scene.sample_light_le(li, up, ud)?;
    if !(es.le.max_element() > 0.0) || !(es.pdf_pos > 0.0) || !(es.pdf_dir > 0.0) {
        return None;
    }
    let infinite = light.is_infinite();
    let on_surface = es.n != Vec3::ZERO && !infinite;
    let (cos, origin) = if on_surface {
        let side = if es.n.dot(es.dir) > 0.0 { es.n } else { -es.n };
        (es.n.dot(es.dir).abs(), offset_ray_origin(es.p, side))
    } else {
        (1.0, es.p)
    };
    Some(LightStart {
        light: li,
        pmf,
        es,
        infinite,
        on_surface,
        origin,
        cos,
    })
}
