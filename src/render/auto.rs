//! `-m auto`: pick a built method from the scene analysis, and say why.

use super::scene::RenderScene;
use crate::integrators::registry;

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
        if delta_lights > 0 && built("sppm") {
            return (
                "sppm",
                "specular surfaces and point-like lights: caustics, also seen through \
                 specular surfaces (L S+ D S* E), which only photon methods render"
                    .into(),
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
