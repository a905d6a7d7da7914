//! Light tracing through a view-dependent shading normal: a normal map bent back toward
//! the geometric normal for its viewer (`valid_normal`) must be bent for the viewer of the
//! radiance — the camera a light vertex is joined to — not for the light's ray that reached
//! the vertex. Under a uniform sky, a plane with a strongly tilted normal map seen at a
//! grazing angle: lt and bdpt agree with pt (before: lt read −37 %).

mod common;

use common::*;
use penumbra::scene::Scene;
use serde_json::{Value, json};

/// A 2 × 2 m plane under a white sky of radiance 1, seen at a grazing angle.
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

/// A diffuse plane with a constant tangent-space normal map tilted `deg` along u.
fn tilted(albedo: f32, deg: f32) -> Value {
    let (s, c) = deg.to_radians().sin_cos();
    json!({"type": "diffuse", "base_color": [albedo, albedo, albedo],
        "nodes": [{"type": "normal_map", "inputs": {"color": [0.5 + 0.5 * s, 0.5, 0.5 + 0.5 * c], "strength": 1.0}}],
        "inputs": {"normal": [0, "normal"]}})
}

const N: u32 = 32;

fn img(mat: Value, method: &str, spp: u32, seed: u64) -> Vec<f32> {
    render(&sky_plane(mat), method, N, N, spp, seed, 2, json!({})).rgba
}

/// Pixels wholly on the plane (a black plane's pixel and its 8 neighbours are black):
/// lt cannot see the sky, so pixels covering some of it are left out.
fn interior() -> Vec<usize> {
    let black = img(
        json!({"type": "diffuse", "base_color": [0.0, 0.0, 0.0]}),
        "pt",
        4,
        1,
    );
    let on = |x: i32, y: i32| {
        (0..N as i32).contains(&x)
            && (0..N as i32).contains(&y)
            && black[4 * (y * N as i32 + x) as usize] < 1e-4
    };
    (0..(N * N) as usize)
        .filter(|&i| {
            let (x, y) = ((i as u32 % N) as i32, (i as u32 / N) as i32);
            (-1..=1).all(|dy| (-1..=1).all(|dx| on(x + dx, y + dy)))
        })
        .collect()
}

fn mean_over(img: &[f32], px: &[usize]) -> f64 {
    px.iter().map(|&i| img[4 * i] as f64).sum::<f64>() / px.len() as f64
}

#[test]
fn light_tracing_sees_a_normal_map_bent_for_the_camera() {
    let px = interior();
    assert!(px.len() > 80, "{} interior pixels", px.len());
    let mat = tilted(0.5, 60.0);
    let pt = mean_over(&img(mat.clone(), "pt", 16, 1), &px);
    let lt: Vec<f64> = (1..=6u64)
        .map(|seed| mean_over(&img(mat.clone(), "lt", 64, seed), &px))
        .collect();
    let n = lt.len() as f64;
    let m = lt.iter().sum::<f64>() / n;
    let se = (lt.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    let bdpt = mean_over(&img(mat, "bdpt", 16, 1), &px);
    eprintln!("pt {pt:.4}, lt {m:.4} ± {se:.4} (per seed {lt:.3?}), bdpt {bdpt:.4}");
    assert!((m / pt - 1.0).abs() < 0.08, "lt {m} vs pt {pt}");
    assert!(
        (m - pt).abs() < 4.0 * se + 0.01 * pt,
        "lt {m} ± {se} vs pt {pt}"
    );
    // bdpt joins light vertices the same way (its other strategies dominate here)
    assert!((bdpt / pt - 1.0).abs() < 0.03, "bdpt {bdpt} vs pt {pt}");
}
