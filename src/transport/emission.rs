//! Emitted radiance that a path finds by itself — lights at infinity along
//! an escaping ray, an emitter it hits — with the MIS weight against the
//! next-event estimation made at the previous vertex (power heuristic).

use crate::Rgb;
use crate::sampling::warp::power_heuristic;
use crate::scene::RayKind;
use crate::world::{Interaction, RenderScene};
use glam::Vec3;

/// The previous scattering vertex of a path, for MIS on emitters it hits; None for camera rays.
pub type PrevVertex = Option<Prev>;

/// A scattering vertex as next-event estimation saw it: position and geometric normal (where
/// the light choice was made, [`crate::lights::LightSet::choose_at`]), the BSDF pdf of the
/// direction taken, and whether that was a delta lobe.
#[derive(Clone, Copy, Debug)]
pub struct Prev {
    pub p: Vec3,
    pub n: Vec3,
    pub pdf: f32,
    pub delta: bool,
}

/// Radiance from lights at infinity (environment, sun discs) along a ray (o, d) that escaped,
/// MIS-weighted against next-event estimation at `prev` (power heuristic). A camera ray
/// (`prev` None) finds nothing on a transparent film.
pub fn escaped_radiance(scene: &RenderScene, o: Vec3, d: Vec3, prev: PrevVertex) -> Rgb {
    if prev.is_none() && scene.film.transparent {
        return Rgb::ZERO;
    }
    let lights = &scene.lights;
    let mut l = Rgb::ZERO;
    for &e in &lights.infinite {
        let light = &lights.lights[e as usize];
        if !found_by_path(scene, e, prev)
            || (prev.is_none() && !lights.options[e as usize].rays.sees(RayKind::Camera))
        {
            continue;
        }
        let le = light.le(Vec3::ZERO, -d);
        if le.max_element() <= 0.0 {
            continue;
        }
        let w = match prev {
            None | Some(Prev { delta: true, .. }) => 1.0,
            Some(Prev { n, pdf, .. }) => power_heuristic(
                pdf,
                lights.pmf_at(o, n, e) * light.pdf_li(o, d, Vec3::ZERO, Vec3::ZERO, 0.0),
            ),
        };
        l += le * w;
    }
    l
}

/// Radiance emitted by the light at hit `si` toward the ray's origin (direction `d`),
/// MIS-weighted against next-event estimation at `prev`; zero if `si` is no emitter.
pub fn emitted_radiance(scene: &RenderScene, si: &Interaction, d: Vec3, prev: PrevVertex) -> Rgb {
    emitted_radiance_after(scene, si, d, prev, None)
}

/// [`emitted_radiance`] for a path that has scattered `scatterings` times (lights' Max
/// Bounces: the last scattering was bounce `scatterings − 1`); None: not counted.
pub fn emitted_radiance_after(
    scene: &RenderScene,
    si: &Interaction,
    d: Vec3,
    prev: PrevVertex,
    scatterings: Option<u32>,
) -> Rgb {
    let Some(li) = si.light else {
        return Rgb::ZERO;
    };
    let lights = &scene.lights;
    let light = &lights.lights[li as usize];
    if !found_by_path(scene, li, prev) {
        return Rgb::ZERO;
    }
    if let (Some(n), Some(max)) = (scatterings, lights.options[li as usize].max_bounces)
        && n > 0
        && n - 1 > max
    {
        return Rgb::ZERO;
    }
    let origin = prev.map_or(si.p - d * si.t, |v| v.p);
    let le = scene.light_le(li, si.p, si.ng, -d, Some(&si.hit)) * lights.falloff(li, origin);
    if le.max_element() <= 0.0 {
        return Rgb::ZERO;
    }
    let w = match prev {
        None | Some(Prev { delta: true, .. }) => 1.0,
        Some(Prev { p: pp, n, pdf, .. }) => power_heuristic(
            pdf,
            lights.pmf_at(pp, n, li) * light.pdf_li(pp, d, si.p, si.ng, si.t),
        ),
    };
    le * w
}

/// May a path that scattered at `prev` count light `li`'s emission? Not when the light is
/// excluded from multiple importance sampling (then next-event estimation alone reaches it);
/// camera rays always may (what they see is filtered by the ray-visibility masks).
#[inline]
fn found_by_path(scene: &RenderScene, li: u32, prev: PrevVertex) -> bool {
    prev.is_none() || scene.lights.options[li as usize].mis
}

/// Emission seen without MIS (a partner strategy never samples it): lights
/// at infinity along an escaping ray (o, d) when `si` is None, else the
/// emitter at `si`. For photon methods' camera paths through specular chains.
pub fn unweighted_emission(scene: &RenderScene, si: Option<&Interaction>, d: Vec3) -> Rgb {
    let lights = &scene.lights;
    match si {
        None => {
            let mut l = Rgb::ZERO;
            for &e in &lights.infinite {
                l += lights.lights[e as usize].le(Vec3::ZERO, -d);
            }
            l
        }
        Some(si) => si.light.map_or(Rgb::ZERO, |li| {
            scene.light_le(li, si.p, si.ng, -d, Some(&si.hit))
        }),
    }
}
