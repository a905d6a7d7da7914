//! Light Path outside `pt`: a material whose albedo is switched by Light Path renders the
//! same in every method that traces the paths it reads (pt, bdpt, lt, ic, photon, vpl),
//! in a closed emissive furnace whose value is known: L = 1 + a₀ (1 + a₁ (1 + …)) with aₖ
//! the albedo at camera depth k.

mod common;

use common::*;
use penumbra::scene::Scene;
use serde_json::{Value, json};

/// A closed emissive shell (emission 1, both sides) around the camera whose albedo is the
/// program `nodes` with base colour `base`.
fn shell(nodes: Value, base: Value) -> Scene {
    let mut s = Scene::new();
    s.add_material(
        "shell",
        &json!({"type": "diffuse", "emission": [1, 1, 1], "emission_two_sided": true,
                "nodes": nodes, "inputs": {"base_color": base}}),
    )
    .unwrap();
    let m = s.add_mesh(uv_sphere("shell", 1.0, 48, 24, true));
    s.add_instance(m, glam::DMat4::IDENTITY, "shell").unwrap();
    s.set_camera(&look_at([0.0, 0.0, 0.0], [1.0, 0.2, 0.1], 70.0))
        .unwrap();
    s
}

/// albedo = `lo` + `hi` × (Light Path `output` compared with `edge` by `op`).
fn switched(output: &str, op: &str, edge: f32, lo: f32, hi: f32) -> Scene {
    shell(
        json!([{"type": "light_path"},
               {"type": "math", "operation": op, "inputs": {"value": [0, output], "value_001": edge}},
               {"type": "math", "operation": "multiply_add",
                "inputs": {"value": [1, "value"], "value_001": hi, "value_002": lo}}]),
        json!([2, "value"]),
    )
}

fn mean_of(s: &Scene, method: &str, spp: u32, seed: u64) -> f64 {
    let out = render(s, method, 16, 16, spp, seed, 2, json!({}));
    mean_rgb(&out.rgba)[0]
}

#[test]
fn explore() {
    let cases = [
        ("is_camera_ray", "greater_than", 0.5, 0.0, 0.5, 1.5),
        (
            "is_diffuse_ray",
            "greater_than",
            0.5,
            0.5,
            0.2,
            1.0 + 0.5 / 0.3,
        ),
        ("ray_depth", "less_than", 0.5, 0.0, 0.5, 1.5),
        ("ray_depth", "less_than", 1.5, 0.0, 0.5, 1.75),
        ("diffuse_depth", "less_than", 1.5, 0.0, 0.5, 1.75),
    ];
    for (out, op, e, lo, hi, want) in cases {
        let s = switched(out, op, e, lo, hi);
        for m in ["pt", "bdpt", "lt", "ic", "pm", "vpl", "pbgi", "mlt"] {
            let spp = if m == "lt" { 64 } else { 32 };
            let v: Vec<f64> = (1..=3).map(|seed| mean_of(&s, m, spp, seed)).collect();
            println!("{out} {op} {e}: {m}: {v:?} want {want}");
        }
    }
}
