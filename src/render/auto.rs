//! `-m auto`: pick a built method from the scene analysis, and say why.

use super::registry;
use crate::world::RenderScene;

fn built(id: &str) -> bool {
    registry::info(id).is_ok_and(|m| m.built)
}

/// The method for this scene and the reason, in one sentence.
pub fn choose(rs: &RenderScene) -> (&'static str, String) {
    let delta_lights = rs.lights.lights.iter().filter(|l| l.is_delta()).count();
    if rs.lights.is_empty() {
        return (
            "pt",
            "no lights: nothing to choose between (path tracing)".into(),
        );
    }
    if rs.caustic_paths() {
        let behind = rs.lights_behind_specular();
        if behind > 0.5 && built("sppm") {
            return (
                "sppm",
                format!(
                    "{:.0} % of the light leaves through specular surfaces (a lamp in glass): \
                     light arrives by caustics (L S+ D), which photon methods gather best",
                    100.0 * behind
                ),
            );
        }
        let through = rs.specular_views_rough();
        if delta_lights > 0 && through > 0.25 && built("sppm") {
            return (
                "sppm",
                format!(
                    "point-like lights and {:.0} % of the view seen through specular surfaces: \
                     caustics seen through them (L S+ D S+ E) only photon methods render",
                    100.0 * through
                ),
            );
        }
        return (
            "bdpt",
            "specular or transmissive surfaces next to rough ones: caustics (L S+ D) \
             need paths from the lights as well as from the camera"
                .into(),
        );
    }
    (
        "pt",
        "no specular-to-diffuse light paths: path tracing with next-event estimation \
         and MIS is the efficient unbiased choice"
            .into(),
    )
}
