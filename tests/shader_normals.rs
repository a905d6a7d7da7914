//! Normal Map and Bump: the corrected shading normal keeps the view's reflection above the
//! surface (no black pixels where the geometry is lit), never adds energy (a plane under a
//! uniform sky reflects at most its albedo), and a flat normal map changes nothing.

mod common;

use common::*;
use glam::Vec3;
use penumbra::sampling::hash::Pcg32;
use penumbra::scene::Scene;
use penumbra::shader::{Validity, valid_normal};
use serde_json::{Value, json};

fn unit(rng: &mut Pcg32) -> Vec3 {
    loop {
        let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
        if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

#[test]
fn valid_normal_keeps_the_reflection_above_and_leaves_valid_normals_alone() {
    let mut rng = Pcg32::new(7, 11);
    let mut bent = 0;
    for _ in 0..20000 {
        let ng = unit(&mut rng);
        let wi = unit(&mut rng);
        let n = unit(&mut rng);
        let m = valid_normal(ng, wi, n, Validity::Specular);
        assert!(m.is_finite() && (m.length() - 1.0).abs() < 1e-4);
        let side = if wi.dot(ng) < 0.0 { -ng } else { ng };
        let r = 2.0 * m.dot(wi) * m - wi;
        let threshold = (0.9 * wi.dot(side)).min(0.01);
        assert!(
            r.dot(side) >= threshold - 1e-4,
            "reflection below: {}",
            r.dot(side)
        );
        // returned on the geometric normal's side (the renderer's convention)
        assert!(m.dot(ng) >= -1e-6);
        // a normal already valid for this view (on its side, reflection above) is kept as is
        let mv = if wi.dot(ng) < 0.0 { -n } else { n };
        if mv.dot(side) >= 0.0 && (2.0 * mv.dot(wi) * mv - wi).dot(side) >= threshold {
            assert_eq!(m, n);
        } else {
            bent += 1;
        }
        // the diffuse condition: the viewer inside the shading hemisphere (kept as is when so)
        let d = valid_normal(ng, wi, n, Validity::Diffuse);
        let dv = if wi.dot(ng) < 0.0 { -d } else { d };
        assert!(d.dot(ng) >= -1e-6 && dv.dot(wi) >= threshold - 1e-4);
        if mv.dot(side) >= 0.0 && mv.dot(wi) >= threshold {
            assert_eq!(d, n);
        }
    }
    assert!(
        bent > 1000,
        "the random cases rarely need the correction: {bent}"
    );
}

/// A 2 × 2 m plane of albedo `albedo` under a white sky of radiance 1, seen at a grazing
/// angle (so that bumps face away from the camera).
fn sky_plane(mat: Value) -> Scene {
    let mut s = Scene::new();
    s.add_material("m", &mat).unwrap();
    let id = s.add_mesh(uv_quad("plane"));
    s.add_instance(id, glam::DMat4::IDENTITY, "plane").unwrap();
    s.set_environment(&json!({"color": [1.0, 1.0, 1.0]}))
        .unwrap();
    s.set_camera(&look_at([0.0, -2.4, 0.45], [0.0, 0.0, 0.0], 45.0))
        .unwrap();
    s
}

fn bumped(strength: f32, distance: f32) -> Value {
    json!({"type": "diffuse", "base_color": [0.8, 0.8, 0.8],
        "nodes": [
            {"type": "tex_coord"},
            {"type": "tex_noise", "inputs": {"vector": [0, "object"], "scale": 6.0, "detail": 3.0}},
            {"type": "bump", "inputs": {"height": [1, "fac"], "strength": strength, "distance": distance}},
        ],
        "inputs": {"normal": [2, "normal"]}})
}

fn normal_mapped(color: [f32; 3]) -> Value {
    json!({"type": "diffuse", "base_color": [0.8, 0.8, 0.8],
        "nodes": [{"type": "normal_map", "inputs": {"color": color, "strength": 1.0}}],
        "inputs": {"normal": [0, "normal"]}})
}

#[test]
fn strong_bumps_are_never_black_and_never_add_energy() {
    let plain = render(
        &sky_plane(json!({"base_color": [0.8, 0.8, 0.8]})),
        "pt",
        32,
        32,
        32,
        1,
        0,
        json!({}),
    );
    let plane: Vec<usize> = (0..32 * 32).filter(|&i| plain.rgba[4 * i] < 0.9).collect();
    assert!(plane.len() > 150, "the plane covers {} pixels", plane.len());
    for (strength, distance) in [(1.0, 0.3), (1.0, 3.0)] {
        let img = render(
            &sky_plane(bumped(strength, distance)),
            "pt",
            32,
            32,
            32,
            1,
            0,
            json!({}),
        )
        .rgba;
        assert!(img.iter().all(|x| x.is_finite()));
        let vals: Vec<f32> = plane.iter().map(|&i| img[4 * i]).collect();
        let min = vals.iter().cloned().fold(f32::MAX, f32::min);
        let mean = vals.iter().map(|&x| x as f64).sum::<f64>() / vals.len() as f64;
        let plain_mean =
            plane.iter().map(|&i| plain.rgba[4 * i] as f64).sum::<f64>() / plane.len() as f64;
        // the bumped plane differs from the plain one, stays lit everywhere, and reflects at
        // most its albedo of the sky
        assert!(
            vals.iter()
                .zip(&plane)
                .any(|(v, &i)| (v - plain.rgba[4 * i]).abs() > 0.02)
        );
        assert!(min > 0.1, "distance {distance}: a black pixel ({min})");
        assert!(
            mean <= 0.8 * 1.01,
            "distance {distance}: mean {mean} above the albedo"
        );
        assert!(
            mean <= plain_mean + 0.01,
            "mean {mean} vs plain {plain_mean}"
        );
    }
}

#[test]
fn a_flat_normal_map_changes_nothing_and_a_tilted_one_is_kept_valid() {
    let plain = render(
        &sky_plane(json!({"base_color": [0.8, 0.8, 0.8]})),
        "pt",
        24,
        24,
        8,
        2,
        0,
        json!({}),
    )
    .rgba;
    let flat = render(
        &sky_plane(normal_mapped([0.5, 0.5, 1.0])),
        "pt",
        24,
        24,
        8,
        2,
        0,
        json!({}),
    )
    .rgba;
    for (a, b) in plain.iter().zip(&flat) {
        assert!((a - b).abs() <= 1e-3 * a.abs().max(1e-3), "{a} vs {b}");
    }
    // tilted 80° away from the camera: uncorrected, the grazing view would be below the
    // shading hemisphere (black); corrected, every plane pixel is lit
    let away = [
        0.5,
        0.5 + 0.5 * 80f32.to_radians().sin(),
        0.5 + 0.5 * 80f32.to_radians().cos(),
    ];
    let img = render(
        &sky_plane(normal_mapped(away)),
        "pt",
        24,
        24,
        8,
        2,
        0,
        json!({}),
    )
    .rgba;
    let min = (0..24 * 24)
        .filter(|&i| plain[4 * i] < 0.9)
        .map(|i| img[4 * i])
        .fold(f32::MAX, f32::min);
    assert!(min > 0.05, "a black pixel: {min}");
}
