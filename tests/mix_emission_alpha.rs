//! An emitter's transparent share inside a mix (a textured / programmed Alpha on an emitting
//! shader, or a Transparent BSDF mixed with an Emission): the emitter stays opaque to light
//! sampling, its transparent share passes rays straight through, and its emission is
//! weighed by the rest — Cycles' result. A plane of black diffuse emitting Le = 2 at
//! coverage α = 0.3 over a white sky of radiance 1, seen from above: α·Le + (1 − α)·1 = 1.3.

mod common;

use common::*;
use penumbra::scene::Scene;
use serde_json::{Value, json};

fn plane(mat: Value) -> Scene {
    let mut s = Scene::new();
    s.add_material("m", &mat).unwrap();
    let id = s.add_mesh(uv_quad("plane"));
    s.add_instance(
        id,
        glam::DMat4::from_scale(glam::DVec3::splat(4.0)),
        "plane",
    )
    .unwrap();
    s.set_environment(&json!({"color": [1.0, 1.0, 1.0]}))
        .unwrap();
    s.set_camera(&look_at([0.0, 0.0, 2.0], [0.0, 0.0, 0.0], 30.0))
        .unwrap();
    s
}

fn emitter() -> Value {
    json!({"type": "diffuse", "base_color": [0.0, 0.0, 0.0], "emission": [2.0, 2.0, 2.0],
        "emission_two_sided": true})
}

#[test]
fn an_emitters_transparent_share_lets_the_sky_through() {
    let constant =
        json!({"type": "mix", "fac": 0.3, "shaders": [{"type": "transparent"}, emitter()]});
    // the same factor from a program (per hit), as a textured alpha becomes
    let driven = json!({"type": "mix", "fac": 0.3, "shaders": [{"type": "transparent"}, emitter()],
        "nodes": [{"type": "math", "operation": "multiply", "inputs": {"value": 0.3, "value_001": 1.0}}],
        "inputs": {"fac": [0, "value"]}});
    for (name, mat) in [("constant", constant), ("driven", driven)] {
        for method in ["pt", "bdpt"] {
            let img = render(&plane(mat.clone()), method, 16, 16, 16, 2, 1, json!({})).rgba;
            assert!(img.iter().all(|x| x.is_finite()));
            let m = mean_rgb(&img);
            eprintln!("{name} {method}: {m:?} (expected 1.3)");
            for c in m {
                assert!(
                    (c - 1.3).abs() < 0.013,
                    "{name} {method}: {m:?}, expected 1.3"
                );
            }
        }
    }
}
