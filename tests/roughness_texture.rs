//! Roughness textures: the BSDF at each hit uses the texture's roughness (quantised to 1/64).

mod common;

use common::*;
use penumbra::scene::{Scene, texture::Texture};
use serde_json::json;

/// A glossy plane (2 × 2 m, UVs 0..1 along x and y) under a sun, seen obliquely from above.
fn plane_scene(mat: serde_json::Value, texture: Option<(usize, Vec<f32>)>) -> Scene {
    let mut s = Scene::new();
    let mut mat = mat;
    if let Some((w, data)) = texture {
        let t = s.add_texture(Texture::new("rough", w, 1, 1, data, "clamp").unwrap());
        mat["roughness_texture"] = json!(t);
    }
    s.add_material("metal", &mat).unwrap();
    let id = s.add_mesh(uv_quad("plane"));
    s.add_instance(id, glam::DMat4::IDENTITY, "plane").unwrap();
    s.add_light("sun", &json!({"type": "distant", "direction": [0.0, 0.6, -0.8], "irradiance": [3, 3, 3], "angle": 5.0}))
        .unwrap();
    s.set_environment(&json!({"color": [0.2, 0.2, 0.2]}))
        .unwrap();
    s.set_camera(&look_at([0.0, -2.2, 1.6], [0.0, 0.0, 0.0], 50.0))
        .unwrap();
    s
}

fn conductor(r: f32) -> serde_json::Value {
    json!({"type": "conductor", "base_color": [0.9, 0.8, 0.6], "roughness": r})
}

#[test]
fn constant_texture_equals_constant_roughness() {
    for kind in ["conductor", "principled"] {
        let mat = |r: f32| json!({"type": kind, "base_color": [0.9, 0.8, 0.6], "roughness": r});
        // 0.25 = 16/64 is a level exactly: the very same BSDF, the very same image
        let a = render(
            &plane_scene(mat(0.25), None),
            "pt",
            24,
            24,
            8,
            1,
            0,
            json!({}),
        );
        let b = render(
            &plane_scene(mat(0.9), Some((1, vec![0.25]))),
            "pt",
            24,
            24,
            8,
            1,
            0,
            json!({}),
        );
        assert_eq!(a.rgba, b.rgba, "{kind}");
        assert!(mean_rgb(&a.rgba)[0] > 0.01);
    }
}

#[test]
fn texture_varies_roughness_across_the_surface() {
    // u < 1/4 has roughness 0.125 and u > 3/4 roughness 0.75 (a clamped 2 x 1 texture); pixels
    // that see only one of those parts equal the renders with that constant roughness
    let tex = plane_scene(conductor(0.5), Some((2, vec![0.125, 0.75])));
    let img = render(&tex, "pt", 32, 32, 8, 2, 0, json!({})).rgba;
    let lo = render(
        &plane_scene(conductor(0.125), None),
        "pt",
        32,
        32,
        8,
        2,
        0,
        json!({}),
    )
    .rgba;
    let hi = render(
        &plane_scene(conductor(0.75), None),
        "pt",
        32,
        32,
        8,
        2,
        0,
        json!({}),
    )
    .rgba;
    let col_eq = |a: &[f32], b: &[f32], x: usize| {
        (0..32).all(|y| a[(y * 32 + x) * 4..][..3] == b[(y * 32 + x) * 4..][..3])
    };
    // the plane spans the image width; columns 0-3 see u < 1/4 only, 28-31 u > 3/4 only
    // (at the bottom rows the plane is nearer and wider than the view)
    for x in 0..3 {
        assert!(
            col_eq(&img, &lo, x),
            "left column {x} is not the rough-0.125 render"
        );
        assert!(!col_eq(&img, &hi, x));
    }
    for x in 29..32 {
        assert!(
            col_eq(&img, &hi, x),
            "right column {x} is not the rough-0.75 render"
        );
    }
    assert_ne!(lo, hi);
}

#[test]
fn bad_roughness_texture_id_is_an_error() {
    let mut s = plane_scene(conductor(0.5), None);
    s.add_material("bad", &json!({"type": "conductor", "roughness_texture": 7}))
        .unwrap();
    let opts = penumbra::render::RenderOptions {
        method: "pt".into(),
        spp: Some(1),
        width: 8,
        height: 8,
        ..Default::default()
    };
    let e = penumbra::render::render(&s, &opts, &mut |_| true)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("roughness_texture 7 does not exist"), "{e}");
}
