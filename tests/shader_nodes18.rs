//! Light Path's Ray Length and depths on pt's camera paths, and the hit data of Texture
//! Coordinate / Geometry (Camera, Window, Parametric, Random Per Island) at real hits.
//! (Against Cycles: tests/blender/test_nodes18_cycles.py.)

mod common;

use common::*;
use penumbra::scene::Scene;
use serde_json::{Value, json};

/// A closed emissive shell (emission 1, both sides) around the camera whose albedo is the
/// program `nodes` / `inputs`: L = 1 + a₀ (1 + a₁ (1 + …)).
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

fn mean_of(s: &Scene, seed: u64) -> f64 {
    let out = render(s, "pt", 16, 16, 64, seed, 2, json!({}));
    mean_rgb(&out.rgba)[0]
}

/// albedo = `scale` × (output < 0.5): 0.5 at the camera ray's hit only → L = 1 + 0.5 = 1.5
/// (an output that stayed 0 would give the furnace 1 / (1 − 0.5) = 2).
fn first_bounce_only(output: &str) -> Scene {
    shell(
        json!([{"type": "light_path"},
               {"type": "math", "operation": "less_than", "inputs": {"value": [0, output], "value_001": 0.5}},
               {"type": "math", "operation": "multiply", "inputs": {"value": [1, "value"], "value_001": 0.5}}]),
        json!([2, "value"]),
    )
}

#[test]
fn ray_depth_and_diffuse_depth_count_pt_bounces() {
    for output in ["ray_depth", "diffuse_depth"] {
        for seed in [1, 2] {
            let l = mean_of(&first_bounce_only(output), seed);
            assert!(
                (l - 1.5).abs() < 0.03,
                "{output}, seed {seed}: L = {l}, want 1.5"
            );
        }
    }
    // glossy / transmission depths stay 0 on diffuse bounces: the furnace sees albedo 0.5
    // everywhere, L = 2
    for output in ["glossy_depth", "transmission_depth"] {
        let l = mean_of(&first_bounce_only(output), 1);
        assert!((l - 2.0).abs() < 0.06, "{output}: L = {l}, want 2");
    }
}

#[test]
fn ray_length_is_the_hit_distance() {
    // albedo 0.5 · length at the first hit (the camera at the centre of a unit shell:
    // length ∈ [cos(π/24), 1]), 0 after: L = 1 + 0.5 · length ≈ 1.497
    let s = shell(
        json!([{"type": "light_path"},
               {"type": "math", "operation": "less_than", "inputs": {"value": [0, "ray_depth"], "value_001": 0.5}},
               {"type": "math", "operation": "multiply", "inputs": {"value": [0, "ray_length"], "value_001": [1, "value"]}},
               {"type": "math", "operation": "multiply", "inputs": {"value": [2, "value"], "value_001": 0.5}}]),
        json!([3, "value"]),
    );
    let l = mean_of(&s, 3);
    assert!((l - 1.497).abs() < 0.03, "L = {l}, want 1.497");
}

/// The albedo AOV (the program at each camera ray's first hit) of one pt sample.
fn albedo(s: &Scene, w: u32, h: u32) -> Vec<f32> {
    let out = render(s, "pt", w, h, 1, 1, 1, json!({}));
    out.aovs
        .iter()
        .find(|a| a.0 == "albedo")
        .map(|a| a.2.clone())
        .unwrap()
}

#[test]
fn window_and_camera_coordinates_at_hits() {
    // a quad filling more than the frame, seen head-on from z = 2 by a 90° camera: Window
    // is the pixel centre's position in [0, 1]², Camera's z the distance 2, x/y = 2·ndc
    let mut s = Scene::new();
    s.add_material(
        "m",
        &json!({"type": "diffuse",
                "nodes": [{"type": "tex_coord"},
                          {"type": "separate_xyz", "inputs": {"vector": [0, "camera"]}},
                          {"type": "math", "operation": "multiply", "inputs": {"value": [1, "z"], "value_001": 0.25}},
                          {"type": "separate_xyz", "inputs": {"vector": [0, "window"]}},
                          {"type": "combine_xyz", "inputs": {"x": [3, "x"], "y": [2, "value"], "z": [3, "y"]}}],
                "inputs": {"base_color": [4, "vector"]}}),
    )
    .unwrap();
    let m = s.add_mesh(quad("q", 5.0));
    s.add_instance(m, glam::DMat4::IDENTITY, "q").unwrap();
    s.set_camera(&look_at([0.0, 0.0, 2.0], [0.0, 0.0, 0.0], 90.0))
        .unwrap();
    // samples at the pixel centres
    s.set_film(&json!({"filter": "box", "filter_width": 0.01}))
        .unwrap();
    let (w, h) = (8, 8);
    let a = albedo(&s, w, h);
    for y in 0..h {
        for x in 0..w {
            let p = &a[((y * w + x) * 3) as usize..][..3];
            let wx = (x as f32 + 0.5) / w as f32;
            let wy = 1.0 - (y as f32 + 0.5) / h as f32;
            let want = [wx, 0.5, wy];
            for c in 0..3 {
                assert!(
                    (p[c] - want[c]).abs() < 1e-3,
                    "pixel {x},{y}: (window x, camera z / 4, window y) = {p:?}, want {want:?}"
                );
            }
        }
    }
}
