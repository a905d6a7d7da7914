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

/// The image mean of `method` over `seeds` (spp: 32, lt 64).
fn means(s: &Scene, method: &str, seeds: &[u64]) -> Vec<f64> {
    let spp = if method == "lt" { 64 } else { 32 };
    seeds
        .iter()
        .map(|&seed| mean_of(s, method, spp, seed))
        .collect()
}

fn check(s: &Scene, what: &str, methods: &[&str], want: f64, tol: f64) {
    for m in methods {
        // lt's mean moves by up to 1.1 % over seeds 1–3 at 64 spp, the others' by ≤ 0.4 %
        // pbgi's cloud is an approximation of its own: −1.2 % on the Is Diffuse Ray furnace
        let tol = match *m {
            "lt" | "pbgi" => 2.0 * tol,
            _ => tol,
        };
        for l in means(s, m, &[1]) {
            assert!(
                (l / want - 1.0).abs() < tol,
                "{what}, {m}: L = {l}, want {want} (± {:.1} %)",
                100.0 * tol
            );
        }
    }
}

#[test]
fn seen_by_the_camera_reads_the_same_in_every_method() {
    // albedo 0.5 where the camera sees the shell, 0 on every later bounce: L = 1.5 (lt
    // without its camera view of the joined vertex: L = 1; a light path reading depth 0
    // at its first hit: more)
    let s = switched("is_camera_ray", "greater_than", 0.5, 0.0, 0.5);
    let all = ["pt", "bdpt", "lt", "ic", "pm", "vpl", "pbgi", "mlt"];
    check(&s, "Is Camera Ray", &all, 1.5, 0.012);
    let s = switched("ray_depth", "less_than", 0.5, 0.0, 0.5);
    check(&s, "Ray Depth < 0.5", &["bdpt", "lt", "pm"], 1.5, 0.012);
}

#[test]
fn is_diffuse_ray_reads_the_same_in_every_method() {
    // albedo 0.5 at the camera's hit, 0.7 after a diffuse bounce: L = 1 + 0.5 / 0.3
    let s = switched("is_diffuse_ray", "greater_than", 0.5, 0.5, 0.2);
    // (mlt's paths stop at its maximum length: 2.53 here)
    let all = ["pt", "bdpt", "lt", "ic", "pm", "vpl", "pbgi"];
    check(&s, "Is Diffuse Ray", &all, 1.0 + 0.5 / 0.3, 0.012);
}

#[test]
fn depths_are_exact_on_camera_paths() {
    // albedo 0.5 at depths 0 and 1, 0 after: L = 1 + 0.5 (1 + 0.5) = 1.75, for the methods
    // whose shading points all lie on camera paths (pt, ic's final pass and its records'
    // hemisphere walks, vpl's receivers). bdpt joins light vertices, whose camera depth is
    // not known: +0.26 % here (measured over seeds 1–3), lt +0.5–0.9 %, pm +7 %.
    let s = switched("ray_depth", "less_than", 1.5, 0.0, 0.5);
    check(&s, "Ray Depth < 1.5", &["pt", "ic", "vpl"], 1.75, 0.006);
    let s = switched("diffuse_depth", "less_than", 1.5, 0.0, 0.5);
    check(&s, "Diffuse Depth < 1.5", &["pt", "ic"], 1.75, 0.006);
}

/// A black inner sphere of radius 0.5 around the camera, inside the shell; the shell's
/// emission is 0.25 + the Light Path `output` (albedo 0).
fn inner_sphere(output: &str, inner_material: Value) -> Scene {
    let mut s = Scene::new();
    s.add_material(
        "shell",
        &json!({"type": "diffuse", "base_color": [0, 0, 0],
                "nodes": [{"type": "light_path"},
                          {"type": "math", "operation": "add", "inputs": {"value": [0, output], "value_001": 0.25}},
                          {"type": "combine_xyz", "inputs": {"x": [1, "value"], "y": [1, "value"], "z": [1, "value"]}}],
                "inputs": {"emission": [2, "vector"]}}),
    )
    .unwrap();
    s.add_material("inner", &inner_material).unwrap();
    let m = s.add_mesh(uv_sphere("shell", 1.0, 48, 24, true));
    s.add_instance(m, glam::DMat4::IDENTITY, "shell").unwrap();
    let mut inner = uv_sphere("inner", 0.5, 48, 24, true);
    inner.material_ids = vec![1; 48 * 24 * 2];
    let m = s.add_mesh(inner);
    s.add_instance(m, glam::DMat4::IDENTITY, "inner").unwrap();
    s.set_camera(&look_at([0.0, 0.0, 0.0], [1.0, 0.2, 0.1], 70.0))
        .unwrap();
    s
}

#[test]
fn transparent_depth_counts_the_cutouts_passed() {
    // a camera ray passes the inner cut-out (alpha 0.5) with probability 0.5 and sees the
    // shell at Transparent Depth 1: L = 0.5 · 1.25 (0.5 · 0.25 if it were not counted)
    let s = inner_sphere(
        "transparent_depth",
        json!({"type": "diffuse", "base_color": [0, 0, 0], "alpha": 0.5}),
    );
    // (each camera ray passes or not: the mean's own noise is 1.1 %)
    check(&s, "Transparent Depth", &["pt", "bdpt", "lt"], 0.625, 0.03);
}

#[test]
fn is_singular_ray_after_a_delta_bounce() {
    // a smooth lossless glass sheet around the camera (thin-walled: no η² across it):
    // every path reaches the shell after delta bounces only, so it emits 1.25 (0.25 if Is
    // Singular Ray stayed 0)
    let glass = json!({"type": "dielectric", "ior": 1.5, "roughness": 0.0, "thin_walled": true});
    let s = inner_sphere("is_singular_ray", glass);
    check(
        &s,
        "Is Singular Ray, smooth glass",
        &["pt", "bdpt"],
        1.25,
        0.012,
    );
}
