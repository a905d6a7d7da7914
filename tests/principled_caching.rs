//! The caching methods on Principled materials: a Lambertian-in-effect
//! Principled renders the same image as `diffuse`; in a furnace of a
//! Principled shell (dielectric base with a metallic mix) `ic`, `pm` and
//! `sppm` agree with `pt` (an unbiased method whose BSDFs the chi-square and
//! furnace tests of tests/bsdf.rs check), and `ic` makes and reads records.

mod common;

use common::{mean_rgb, render, uv_sphere};
use penumbra::scene::Scene;
use serde_json::{Value, json};

/// An inward sphere of `material` (with emission 0.5) seen from its centre.
fn furnace_of(material: Value) -> Scene {
    let mut s = Scene::new();
    let mut m = material;
    m["emission"] = json!([0.5, 0.5, 0.5]);
    s.add_material("shell", &m).unwrap();
    let mesh = s.add_mesh(uv_sphere("shell", 1.0, 48, 24, true));
    s.add_instance(mesh, glam::DMat4::IDENTITY, "shell")
        .unwrap();
    s.set_camera(&common::look_at([0.0, 0.0, 0.0], [1.0, 0.2, 0.1], 70.0))
        .unwrap();
    s
}

#[test]
fn lambertian_principled_renders_as_diffuse() {
    let c = [0.7, 0.45, 0.3];
    let diffuse = furnace_of(json!({"type": "diffuse", "base_color": c}));
    let principled = furnace_of(json!({
        "type": "principled", "base_color": c, "roughness": 1.0,
        "specular_ior_level": 0.0, "ior": 1.0,
    }));
    for method in ["pt", "ic"] {
        let a = render(&diffuse, method, 24, 24, 8, 3, 0, json!({}));
        let b = render(&principled, method, 24, 24, 8, 3, 0, json!({}));
        let worst = a
            .rgba
            .iter()
            .zip(&b.rgba)
            .map(|(x, y)| (x - y).abs() / (x.abs() + 1e-3))
            .fold(0.0f32, f32::max);
        assert!(
            worst < 1e-5,
            "{method}: Principled (roughness 1, specular 0, IOR 1) differs from diffuse by {worst}"
        );
    }
}

#[test]
fn caching_methods_agree_with_pt_in_a_principled_furnace() {
    let s = furnace_of(json!({
        "type": "principled", "base_color": [0.8, 0.8, 0.8], "metallic": 0.3,
        "roughness": 0.5,
    }));
    let w = 24;
    let pt = mean_rgb(&render(&s, "pt", w, w, 128, 1, 0, json!({})).rgba)[0];
    // E[L] = e / (1 − a) with a between 0.8 and 1 (the specular layer adds to 0.8)
    assert!(pt > 2.4 && pt < 5.0, "pt furnace {pt}");
    let cases = [
        ("ic", json!({"rays": 256})),
        ("pm", json!({"photons": 100000})),
        ("sppm", json!({"photons_per_pass": 50000})),
    ];
    for (m, set) in cases {
        let out = render(&s, m, w, w, 16, 1, 0, set);
        let v = mean_rgb(&out.rgba)[0];
        println!("{m}: furnace mean {v:.4} vs pt {pt:.4}");
        assert!(
            (v / pt - 1.0).abs() < 0.01,
            "{m}: Principled furnace {v} vs pt {pt}"
        );
        if m == "ic" {
            let recs = out.report["method_stats"]["records"][0].as_u64().unwrap();
            let lookups = out.report["method_stats"]["lookups"].as_u64().unwrap();
            assert!(
                recs > 0 && lookups > 0,
                "ic made {recs} records, {lookups} lookups"
            );
        }
    }
}
