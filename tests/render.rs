//! Whole renders: furnace, analytic direct lighting for every light type,
//! determinism across thread counts, crop = crop of full, AO, cancellation,
//! NaN/Inf never in the image, bad input refused.

#![allow(clippy::needless_range_loop)]

mod common;

use common::*;
use glam::{DMat4, Vec3};
use penumbra::integrators::Event;
use penumbra::render::{RenderOptions, render as engine_render};
use penumbra::scene::{Mesh, Scene};
use serde_json::json;
use std::f64::consts::PI;

#[test]
fn white_furnace_pt_within_one_percent() {
    // L = e / (1 - a) everywhere
    for (a, e) in [(0.8f32, 0.5f32), (0.5, 1.0)] {
        let s = furnace(a, e);
        let out = render(&s, "pt", 16, 16, 64, 1, 0, json!({}));
        let expect = (e / (1.0 - a)) as f64;
        let m = mean_rgb(&out.rgba);
        for c in 0..3 {
            assert!(
                (m[c] / expect - 1.0).abs() < 0.01,
                "furnace a={a}: mean {} vs {expect}",
                m[c]
            );
        }
        assert_eq!(out.report["bad_samples"], 0);
    }
}

/// A 4 m diffuse floor (albedo ρ) seen from above; direct light only
/// (max_depth = 2). Each light's analytic irradiance E at the centre
/// gives L = ρ E / π.
fn floor_scene(albedo: f32) -> Scene {
    let mut s = Scene::new();
    s.add_material("floor", &json!({"base_color": [albedo, albedo, albedo]}))
        .unwrap();
    let m = s.add_mesh(quad("floor", 2.0));
    s.add_instance(m, DMat4::IDENTITY, "floor").unwrap();
    // camera straight down from 1 m (below every test light), narrow fov: sees the floor centre
    s.set_camera(&json!({"type": "pinhole", "fov": 2.0, "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,1.0],[0,0,0,1]]})).unwrap();
    s
}

fn centre_radiance(s: &Scene, spp: u32) -> f64 {
    let out = render(s, "pt", 8, 8, spp, 3, 0, json!({"max_depth": 2}));
    mean_rgb(&out.rgba)[0]
}

#[test]
fn direct_light_matches_analytic_irradiance_for_every_light_type() {
    let rho = 0.5f32;
    let h = 1.5f64;
    let cases: Vec<(&str, serde_json::Value, f64)> = vec![
        // point light, intensity I at height h: E = I / h²
        (
            "point",
            json!({"type": "point", "position": [0, 0, h], "intensity": [10, 10, 10]}),
            10.0 / (h * h),
        ),
        // sphere of radiance L, radius r, centre at height h: E = π L r² / h²
        (
            "sphere",
            json!({"type": "sphere", "position": [0, 0, h], "radius": 0.3, "radiance": [5, 5, 5]}),
            PI * 5.0 * 0.09 / (h * h),
        ),
        // downward-facing disk of radius R at height h: E = π L R² / (h² + R²)
        (
            "disk",
            json!({"type": "disk", "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,h],[0,0,0,1]], "radius": 0.5, "radiance": [4, 4, 4]}),
            PI * 4.0 * 0.25 / (h * h + 0.25),
        ),
        // downward-facing square of side 2a: E = 4 L (a/√(a²+h²)) atan(a/√(a²+h²)) ... via form factor
        (
            "rect",
            json!({"type": "rect", "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,h],[0,0,0,1]], "width": 1.0, "height": 1.0, "radiance": [4, 4, 4]}),
            {
                // irradiance at distance h below the centre of an a×b rectangle (a=b=0.5 half sides):
                // E = L · 4 [ (a/√(a²+h²)) atan(b/√(a²+h²)) + (b/√(b²+h²)) atan(a/√(b²+h²)) ] / 2
                let (a, b) = (0.5f64, 0.5f64);
                let x = (a * a + h * h).sqrt();
                let y = (b * b + h * h).sqrt();
                4.0 * 4.0 * 0.5 * ((a / x) * (b / x).atan() + (b / y) * (a / y).atan())
            },
        ),
    ];
    for (name, light, e) in cases {
        let mut s = floor_scene(rho);
        s.add_light(name, &light).unwrap();
        let l = centre_radiance(&s, 256);
        let expect = rho as f64 * e / PI;
        // the camera sees a 0.1 m patch: irradiance varies < 0.5% there
        assert!(
            (l / expect - 1.0).abs() < 0.015,
            "{name}: L = {l}, analytic {expect}"
        );
    }
    // an emissive triangle pair (quad) facing down, as the rect: same answer
    let mut s = floor_scene(rho);
    s.add_material(
        "lamp",
        &json!({"base_color": [0, 0, 0], "emission": [4, 4, 4]}),
    )
    .unwrap();
    let p = [
        -0.5f32, -0.5, 0.0, 0.5, -0.5, 0.0, 0.5, 0.5, 0.0, -0.5, 0.5, 0.0,
    ];
    // CCW seen from below: normal points down
    let lamp = Mesh::new("lamp", &p, &[0, 2, 1, 0, 3, 2], None, None, Some(&[1, 1])).unwrap();
    let m = s.add_mesh(lamp);
    s.add_instance(m, translate([0.0, 0.0, h]), "lamp").unwrap();
    let (a, x) = (0.5f64, (0.25 + h * h).sqrt());
    let expect = rho as f64 * (4.0 * 4.0 * (a / x) * (a / x).atan()) / PI;
    let l = centre_radiance(&s, 256);
    assert!(
        (l / expect - 1.0).abs() < 0.015,
        "emissive quad: L = {l}, analytic {expect}"
    );
    // flipped (facing up, one-sided): no light reaches the floor
    let mut s2 = floor_scene(rho);
    s2.add_material(
        "lamp",
        &json!({"base_color": [0, 0, 0], "emission": [4, 4, 4]}),
    )
    .unwrap();
    let up = Mesh::new("lamp", &p, &[0, 1, 2, 0, 2, 3], None, None, Some(&[1, 1])).unwrap();
    let m = s2.add_mesh(up);
    s2.add_instance(m, translate([0.0, 0.0, h]), "lamp")
        .unwrap();
    assert_eq!(centre_radiance(&s2, 16), 0.0);
}

#[test]
fn mis_strategies_agree_with_nee_only_on_a_big_area_light() {
    // a large emitter close to the floor: BSDF sampling matters; the image
    // with max_depth = 2 must match the analytic answer too
    let mut s = floor_scene(0.8);
    s.add_light("big", &json!({"type": "rect", "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,0.2],[0,0,0,1]], "width": 6.0, "height": 6.0, "radiance": [1, 1, 1]})).unwrap();
    // the camera must be below the light
    s.set_camera(&json!({"type": "pinhole", "fov": 2.0, "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,0.1],[0,0,0,1]]})).unwrap();
    let (a, h) = (3.0f64, 0.2f64);
    let x = (a * a + h * h).sqrt();
    let e = 4.0 * 1.0 * (a / x) * (a / x).atan();
    let expect = 0.8 * e / PI;
    let l = centre_radiance(&s, 256);
    assert!(
        (l / expect - 1.0).abs() < 0.01,
        "big rect: L = {l}, analytic {expect}"
    );
}

#[test]
fn environment_lights_an_open_plane() {
    // constant environment L over a diffuse plane: L_out = ρ L (upper hemisphere)
    let mut s = floor_scene(0.6);
    s.set_environment(&json!({"color": [2.0, 2.0, 2.0]}))
        .unwrap();
    let l = centre_radiance(&s, 256);
    assert!((l / 1.2 - 1.0).abs() < 0.01, "environment: {l} vs 1.2");
}

#[test]
fn same_seed_same_image_at_any_thread_count() {
    let s = furnace(0.7, 1.0);
    let a = render(&s, "pt", 37, 23, 8, 5, 1, json!({}));
    for threads in [2, 3, 7] {
        let b = render(&s, "pt", 37, 23, 8, 5, threads, json!({}));
        assert!(a.rgba == b.rgba, "{threads} threads differ from 1 thread");
        assert_eq!(a.report["rays"]["total"], b.report["rays"]["total"]);
    }
    let c = render(&s, "pt", 37, 23, 8, 6, 2, json!({}));
    assert!(a.rgba != c.rgba, "a different seed must change the image");
    let d = render(&s, "pt", 37, 23, 8, 5, 2, json!({"sobol": false}));
    assert!(a.rgba != d.rgba);
}

#[test]
fn crop_equals_crop_of_full_render() {
    let mut s = floor_scene(0.5);
    s.add_light(
        "p",
        &json!({"type": "point", "position": [0.3, 0.2, 1.0], "intensity": [3, 3, 3]}),
    )
    .unwrap();
    s.set_camera(&json!({"type": "pinhole", "fov": 60.0, "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,2.0],[0,0,0,1]]})).unwrap();
    let (w, h) = (40u32, 30u32);
    let full = render(&s, "pt", w, h, 4, 2, 0, json!({}));
    let crop = penumbra::film::Rect {
        x: 7,
        y: 5,
        w: 19,
        h: 13,
    };
    let opts = RenderOptions {
        method: "pt".into(),
        spp: Some(4),
        width: w,
        height: h,
        crop: Some(crop),
        seed: 2,
        ..Default::default()
    };
    let part = engine_render(&s, &opts, &mut |_| true).unwrap();
    assert_eq!((part.width, part.height), (19, 13));
    for y in 0..crop.h {
        for x in 0..crop.w {
            let a = &part.rgba[((y * crop.w + x) * 4) as usize..][..4];
            let b = &full.rgba[(((y + crop.y) * w + x + crop.x) * 4) as usize..][..4];
            assert_eq!(a, b, "pixel ({x}, {y}) of the crop");
        }
    }
}

#[test]
fn ao_is_one_on_an_open_plane_and_lower_in_a_corner() {
    let mut s = floor_scene(0.5);
    s.set_camera(&json!({"type": "pinhole", "fov": 30.0, "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,2.0],[0,0,0,1]]})).unwrap();
    let out = render(&s, "ao", 16, 16, 16, 0, 0, json!({"samples": 4}));
    for p in out.rgba.chunks_exact(4) {
        assert_eq!(p[0], 1.0, "open plane must be unoccluded");
    }
    // a wall standing on the plane: AO at its foot drops to about 1/2 of the
    // hemisphere (cosine-weighted: a vertical wall blocks exactly 1/2)
    let wall = Mesh::new(
        "wall",
        &[
            0.0f32, -2.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0, 4.0, 0.0, -2.0, 4.0,
        ],
        &[0, 1, 2, 0, 2, 3],
        None,
        None,
        None,
    )
    .unwrap();
    let m = s.add_mesh(wall);
    s.add_instance(m, DMat4::IDENTITY, "wall").unwrap();
    // camera 2 cm from the wall, its rays never cross the wall plane
    s.set_camera(&json!({"type": "pinhole", "fov": 0.2, "transform": [[1,0,0,0.02],[0,1,0,0],[0,0,1,2.0],[0,0,0,1]]})).unwrap();
    let out = render(&s, "ao", 4, 4, 256, 0, 0, json!({"samples": 4}));
    let a = mean_rgb(&out.rgba)[0];
    assert!(
        (a - 0.5).abs() < 0.03,
        "AO at the foot of a wall = {a}, expected ~0.5"
    );
    // with a short max distance the wall is out of reach except close to it
    let out = render(&s, "ao", 4, 4, 64, 0, 0, json!({"max_distance": 1e-4}));
    assert!(mean_rgb(&out.rgba)[0] > 0.9);
}

#[test]
fn no_nan_or_inf_reaches_the_image() {
    // zero-area lights, a light inside geometry, grazing cameras, huge emission
    let mut s = furnace(0.9, 1e30);
    s.add_light(
        "zero",
        &json!({"type": "rect", "width": 0.0, "height": 0.0, "radiance": [1, 1, 1]}),
    )
    .unwrap();
    s.add_light("tiny", &json!({"type": "sphere", "position": [0.1, 0, 0], "radius": 1e-20, "intensity": [1, 1, 1]})).unwrap();
    s.add_light(
        "pt",
        &json!({"type": "point", "position": [0, 0, 0], "intensity": [1, 1, 1]}),
    )
    .unwrap();
    let out = render(&s, "pt", 16, 16, 8, 0, 0, json!({}));
    assert!(out.rgba.iter().all(|x| x.is_finite()), "non-finite pixel");
    for (_, _, d) in &out.aovs {
        assert!(d.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn cancelled_render_returns_what_it_has() {
    let s = furnace(0.8, 0.5);
    let opts = RenderOptions {
        method: "pt".into(),
        spp: Some(10_000),
        width: 64,
        height: 64,
        seed: 0,
        ..Default::default()
    };
    let mut tiles = 0;
    let out = engine_render(&s, &opts, &mut |ev| {
        if let Event::Tile { .. } = ev {
            tiles += 1;
        }
        tiles < 6
    })
    .unwrap();
    assert_eq!(out.report["cancelled"], true);
    let spp = out.report["spp_max"].as_u64().unwrap();
    assert!((1..10_000).contains(&spp), "spp_max = {spp}");
    // pixels that were rendered are right (furnace: 2.5), none are NaN
    let lit: Vec<f32> = out
        .rgba
        .chunks_exact(4)
        .map(|p| p[0])
        .filter(|&v| v > 0.0)
        .collect();
    assert!(!lit.is_empty());
    let m = lit.iter().map(|&v| v as f64).sum::<f64>() / lit.len() as f64;
    assert!((m / 2.5 - 1.0).abs() < 0.1, "cancelled image mean {m}");
}

#[test]
fn time_budget_is_respected() {
    let s = furnace(0.8, 0.5);
    let opts = RenderOptions {
        method: "pt".into(),
        time: Some(0.5),
        width: 32,
        height: 32,
        ..Default::default()
    };
    let out = engine_render(&s, &opts, &mut |_| true).unwrap();
    let secs = out.report["seconds"]["render"].as_f64().unwrap();
    assert!(secs < 1.5, "took {secs} s for a 0.5 s budget");
    assert!(out.report["spp"].as_u64().unwrap() >= 1);
}

#[test]
fn bad_input_is_refused_with_a_clear_error() {
    let s = furnace(0.8, 0.5);
    let run = |o: RenderOptions| {
        engine_render(&s, &o, &mut |_| true)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let big = run(RenderOptions {
        width: 100_000,
        height: 100_000,
        ..Default::default()
    });
    assert!(big.contains("100000x100000"), "{big}");
    let e = run(RenderOptions {
        method: "nope".into(),
        ..Default::default()
    });
    assert!(e.contains("unknown method 'nope'"), "{e}");
    let mut veach = serde_json::Map::new();
    veach.insert("mutation".into(), json!("veach"));
    // every method and option is built but veach's light passes
    let e = run(RenderOptions {
        method: "mlt".into(),
        settings: veach,
        light_passes: true,
        ..Default::default()
    });
    assert!(e.contains("not built yet"), "{e}");
    let mut settings = serde_json::Map::new();
    settings.insert("max_dept".into(), json!(3));
    let e = run(RenderOptions {
        settings,
        ..Default::default()
    });
    assert!(
        e.contains("unknown setting 'max_dept'") && e.contains("max_depth"),
        "{e}"
    );
    let mut settings = serde_json::Map::new();
    settings.insert("max_depth".into(), json!(-5));
    let e = run(RenderOptions {
        settings,
        ..Default::default()
    });
    assert!(e.contains("out of range"), "{e}");
    let e = run(RenderOptions {
        crop: Some(penumbra::film::Rect {
            x: 60,
            y: 0,
            w: 10,
            h: 10,
        }),
        ..Default::default()
    });
    assert!(e.contains("crop"), "{e}");
    // scene validation names the object
    let mut sc = Scene::new();
    assert!(
        sc.add_material("m", &json!({"base_colour": [1, 0, 0]}))
            .unwrap_err()
            .to_string()
            .contains("unknown key 'base_colour'")
    );
    assert!(
        sc.add_light("l", &json!({"type": "laser"}))
            .unwrap_err()
            .to_string()
            .contains("light \"l\"")
    );
    assert!(
        Mesh::new("m", &[0.0, f32::NAN, 0.0], &[0, 0, 0], None, None, None)
            .unwrap_err()
            .to_string()
            .contains("mesh \"m\"")
    );
    assert!(
        Mesh::new("m", &[0.0; 9], &[0, 1, 3], None, None, None)
            .unwrap_err()
            .to_string()
            .contains("out of range")
    );
    let m = sc.add_mesh(
        Mesh::new(
            "m",
            &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            &[0, 1, 2],
            None,
            None,
            Some(&[3]),
        )
        .unwrap(),
    );
    sc.add_instance(m, DMat4::IDENTITY, "i").unwrap();
    let e = engine_render(&sc, &RenderOptions::default(), &mut |_| true)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("mesh \"m\"") && e.contains("material id 3"),
        "{e}"
    );
}

#[test]
fn no_lights_gives_black_and_a_warning() {
    let mut s = floor_scene(0.5);
    s.set_camera(&json!({"type": "pinhole", "fov": 30.0, "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,2.0],[0,0,0,1]]})).unwrap();
    let out = render(&s, "pt", 8, 8, 2, 0, 0, json!({}));
    assert!(out.rgba.chunks_exact(4).all(|p| p[0] == 0.0 && p[3] == 1.0));
    assert!(
        out.report["warnings"][0]
            .as_str()
            .unwrap()
            .contains("no lights")
    );
}

#[test]
fn far_from_origin_renders_like_at_origin() {
    // the same lit floor at the origin and 10^6 m away: camera-relative
    // rendering gives the same image (no acne, same brightness)
    let build = |off: f64| {
        let mut s = Scene::new();
        s.add_material("floor", &json!({"base_color": [0.5, 0.5, 0.5]}))
            .unwrap();
        let m = s.add_mesh(quad("floor", 2.0));
        s.add_instance(m, translate([off, off, 0.0]), "floor")
            .unwrap();
        s.add_light(
            "p",
            &json!({"type": "point", "position": [off + 0.3, off, 1.0], "intensity": [3, 3, 3]}),
        )
        .unwrap();
        s.set_camera(&json!({"type": "pinhole", "fov": 60.0, "transform": [[1,0,0,off],[0,1,0,off],[0,0,1,2.0],[0,0,0,1]]})).unwrap();
        s
    };
    let a = render(&build(0.0), "pt", 24, 24, 16, 0, 0, json!({}));
    let b = render(&build(1e6), "pt", 24, 24, 16, 0, 0, json!({}));
    let (ma, mb) = (mean_rgb(&a.rgba)[0], mean_rgb(&b.rgba)[0]);
    assert!((ma / mb - 1.0).abs() < 1e-3, "origin {ma} vs far {mb}");
}

#[test]
fn methods_list_every_id_with_params_from_the_structs() {
    let m = penumbra::render::methods();
    let ids: Vec<&str> = m
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["id"].as_str().unwrap())
        .collect();
    assert_eq!(
        ids,
        [
            "pt", "lt", "bdpt", "pm", "ppm", "sppm", "ic", "ao", "pbgi", "vpl", "mlt"
        ]
    );
    let pt = &m[0];
    assert_eq!(pt["built"], true);
    let p = &pt["params"][0];
    assert_eq!(p["name"], "max_depth");
    assert_eq!(p["default"], -1);
    assert!(p["doc"].as_str().unwrap().contains("Mitsuba"));
}

#[test]
fn thin_lens_and_orthographic_cameras() {
    let mut s = floor_scene(0.5);
    s.add_light(
        "p",
        &json!({"type": "point", "position": [0.0, 0.0, 1.0], "intensity": [3, 3, 3]}),
    )
    .unwrap();
    // orthographic 1 m wide from 2 m: every pixel sees the floor at distance 2
    s.set_camera(&json!({"type": "orthographic", "ortho_size": 1.0, "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,2.0],[0,0,0,1]]})).unwrap();
    let out = render(&s, "ao", 8, 8, 4, 0, 0, json!({}));
    let depth = &out.aovs.iter().find(|a| a.0 == "depth").unwrap().2;
    assert!(depth.iter().all(|&d| (d - 2.0).abs() < 1e-4));
    // thin lens focused on the floor gives the pinhole image there (within noise)
    s.set_camera(&json!({"type": "pinhole", "fov": 40.0, "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,2.0],[0,0,0,1]]})).unwrap();
    let a = render(&s, "pt", 16, 16, 64, 0, 0, json!({"max_depth": 2}));
    s.set_camera(&json!({"type": "thin_lens", "fov": 40.0, "focal_length": 0.05, "fstop": 1.0, "focus_distance": 2.0, "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,2.0],[0,0,0,1]]})).unwrap();
    let b = render(&s, "pt", 16, 16, 64, 0, 0, json!({"max_depth": 2}));
    let (ma, mb) = (mean_rgb(&a.rgba)[0], mean_rgb(&b.rgba)[0]);
    assert!((ma / mb - 1.0).abs() < 0.01, "{ma} vs {mb}");
    let _ = Vec3::ZERO;
}
