//! Alpha cut-outs: a ray passes a surface of coverage α with probability 1 − α, for camera
//! rays, bounces and shadow rays alike, deterministically (a hash of the ray).

mod common;

use common::*;
use glam::DMat4;
use penumbra::scene::{Scene, texture::Texture};
use serde_json::json;

/// An orthographic camera at height 3 looking straight down at a 2 × 2 m view.
fn down_camera(s: &mut Scene, x: f64) {
    let m = [
        [1.0, 0.0, 0.0, x],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 3.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    s.set_camera(&json!({"type": "orthographic", "transform": m, "ortho_size": 2.0}))
        .unwrap();
}

/// A black quad filling the view at height 1, with UVs (0,0)…(1,1), under a white sky.
fn quad_in_front(alpha: f32, alpha_texture: Option<usize>, s: &mut Scene) {
    let mut mat = json!({"type": "diffuse", "base_color": [0.0, 0.0, 0.0], "alpha": alpha});
    if let Some(t) = alpha_texture {
        mat["alpha_texture"] = json!(t);
    }
    s.add_material("leaf", &mat).unwrap();
    let id = s.add_mesh(uv_quad("leaf"));
    s.add_instance(id, translate([0.0, 0.0, 1.0]), "leaf")
        .unwrap();
    s.set_environment(&json!({"color": [1.0, 1.0, 1.0]}))
        .unwrap();
    down_camera(s, 0.0);
}

fn mean(img: &[f32]) -> f64 {
    mean_rgb(img).iter().sum::<f64>() / 3.0
}

#[test]
fn camera_rays_pass_with_probability_one_minus_alpha() {
    // 32 x 32 x 64 Bernoulli samples: standard error 0.0036; margin 0.015 (> 4 sigma)
    for alpha in [0.0f32, 0.3, 0.75, 1.0] {
        let mut s = Scene::new();
        quad_in_front(alpha, None, &mut s);
        for method in ["pt", "bdpt"] {
            let out = render(&s, method, 32, 32, 64, 1, 0, json!({}));
            let m = mean(&out.rgba);
            assert!(
                (m - (1.0 - alpha as f64)).abs() < 0.015,
                "{method} alpha {alpha}: mean {m}"
            );
        }
    }
}

#[test]
fn alpha_texture_multiplies_coverage() {
    // a 2 x 1 mask [1, 0], clamped: coverage 1 for u < 1/4, 0 beyond 3/4, linear between;
    // mean coverage over the quad 1/2, and the left quarter is opaque
    let mut s = Scene::new();
    let t = s.add_texture(Texture::new("mask", 2, 1, 1, vec![1.0, 0.0], "clamp").unwrap());
    quad_in_front(1.0, Some(t), &mut s);
    let out = render(&s, "pt", 32, 32, 64, 2, 0, json!({}));
    let m = mean(&out.rgba);
    assert!((m - 0.5).abs() < 0.015, "mean {m}");
    let left: f64 = (0..32)
        .flat_map(|y| (0..6).map(move |x| (y, x)))
        .map(|(y, x)| out.rgba[(y * 32 + x) * 4] as f64)
        .sum::<f64>()
        / (32.0 * 6.0);
    let right: f64 = (0..32)
        .flat_map(|y| (26..32).map(move |x| (y, x)))
        .map(|(y, x)| out.rgba[(y * 32 + x) * 4] as f64)
        .sum::<f64>()
        / (32.0 * 6.0);
    assert!(left < 0.01 && right > 0.99, "left {left}, right {right}");
}

#[test]
fn shadows_through_a_cutout_are_partial() {
    // a sun at 45° and a quad outside the view whose shadow covers the viewed floor:
    // the floor's radiance is (1 − alpha) of the unshadowed one
    let floor_radiance = |alpha: Option<f32>| {
        let mut s = Scene::new();
        s.add_material(
            "floor",
            &json!({"type": "diffuse", "base_color": [0.5, 0.5, 0.5]}),
        )
        .unwrap();
        let f = s.add_mesh(quad("floor", 5.0));
        s.add_instance(f, DMat4::IDENTITY, "floor").unwrap();
        if let Some(a) = alpha {
            s.add_material(
                "screen",
                &json!({"type": "diffuse", "base_color": [0.5, 0.5, 0.5], "alpha": a}),
            )
            .unwrap();
            let mut q = quad("screen", 1.5);
            q.material_ids = vec![1; 2];
            let id = s.add_mesh(q);
            s.add_instance(id, translate([-2.0, 0.0, 2.0]), "screen")
                .unwrap();
        }
        let d = std::f64::consts::FRAC_1_SQRT_2;
        s.add_light(
            "sun",
            &json!({"type": "distant", "direction": [d, 0.0, -d], "irradiance": [3.0, 3.0, 3.0]}),
        )
        .unwrap();
        let m = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.5],
            [0.0, 0.0, 0.0, 1.0],
        ];
        s.set_camera(&json!({"type": "orthographic", "transform": m, "ortho_size": 1.0}))
            .unwrap();
        mean(&render(&s, "pt", 32, 32, 64, 3, 0, json!({"max_depth": 2})).rgba)
    };
    let lit = floor_radiance(None);
    // direct only: 0.5/π · 3 · cos 45°
    let expect = 0.5 / std::f64::consts::PI * 3.0 * std::f64::consts::FRAC_1_SQRT_2;
    assert!(
        (lit / expect - 1.0).abs() < 1e-3,
        "lit {lit}, expected {expect}"
    );
    for a in [0.25f32, 0.6, 1.0] {
        let r = floor_radiance(Some(a)) / lit;
        assert!((r - (1.0 - a as f64)).abs() < 0.015, "alpha {a}: ratio {r}");
    }
}

#[test]
fn cutouts_are_deterministic_across_threads() {
    let mut s = Scene::new();
    quad_in_front(0.5, None, &mut s);
    let a = render(&s, "pt", 16, 16, 8, 4, 1, json!({}));
    let b = render(&s, "pt", 16, 16, 8, 4, 2, json!({}));
    assert_eq!(a.rgba, b.rgba);
}

#[test]
fn emissive_materials_ignore_alpha() {
    let mut s = Scene::new();
    s.add_material("glow", &json!({"type": "diffuse", "base_color": [0.0, 0.0, 0.0], "emission": [2.0, 2.0, 2.0], "alpha": 0.0}))
        .unwrap();
    let id = s.add_mesh(quad("glow", 1.0));
    s.add_instance(id, translate([0.0, 0.0, 1.0]), "glow")
        .unwrap();
    down_camera(&mut s, 0.0);
    let m = mean(&render(&s, "pt", 16, 16, 4, 0, 0, json!({})).rgba);
    assert!((m - 2.0).abs() < 1e-4, "mean {m}");
}
