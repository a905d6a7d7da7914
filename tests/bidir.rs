//! Light tracing and BDPT: MIS weights sum to 1, stored densities agree with
//! an independent evaluation, and lt / bdpt converge to the same answers as
//! pt (furnace, analytic direct light, Cornell-like box).

mod common;

use common::*;
use glam::{DMat4, Vec2};
use penumbra::integrators::Stats;
use penumbra::render::RenderScene;
use penumbra::sampling::sampler::{PixelSampler, SamplerKind};
use penumbra::scene::{Mesh, Scene};
use penumbra::subpath::{
    Heuristic, Limits, RouletteScale, Strategies, Strategy, Vertex, VertexKind, camera_subpath,
    mis_weight, mis_weight_over,
};
use serde_json::json;

/// A closed diffuse room with a lamp quad under the ceiling facing up and a
/// point light: light arrives indirectly, every vertex kind occurs.
fn light_box() -> Scene {
    let mut s = Scene::new();
    s.add_material("wall", &json!({"base_color": [0.7, 0.7, 0.7]}))
        .unwrap();
    s.add_material("lamp", &json!({"base_color": [0.0, 0.0, 0.0], "emission": [20.0, 20.0, 20.0], "emission_two_sided": false})).unwrap();
    s.add_material("red", &json!({"base_color": [0.8, 0.2, 0.2]}))
        .unwrap();
    let room = uv_sphere("room", 1.0, 24, 12, true); // an inward polyhedron as the room
    let m = s.add_mesh(room);
    s.add_instance(
        m,
        DMat4::from_scale(glam::DVec3::new(2.5, 2.0, 1.5)),
        "room",
    )
    .unwrap();
    let p = [
        -0.3f32, -0.3, 0.0, 0.3, -0.3, 0.0, 0.3, 0.3, 0.0, -0.3, 0.3, 0.0,
    ];
    let lamp = Mesh::new("lamp", &p, &[0, 1, 2, 0, 2, 3], None, None, Some(&[1, 1])).unwrap();
    let lm = s.add_mesh(lamp);
    s.add_instance(lm, translate([0.0, 0.0, 1.1]), "lamp")
        .unwrap();
    let ball = uv_sphere("ball", 0.4, 16, 8, false);
    let mut ball = ball;
    ball.material_ids = vec![2; ball.indices.len()];
    let bm = s.add_mesh(ball);
    s.add_instance(bm, translate([0.5, 0.3, -0.8]), "ball")
        .unwrap();
    s.add_light(
        "pt",
        &json!({"type": "point", "position": [-1.0, 0.5, 0.5], "intensity": [2, 2, 2]}),
    )
    .unwrap();
    s.add_light("sph", &json!({"type": "sphere", "position": [1.0, -0.8, 0.6], "radius": 0.15, "radiance": [8, 8, 8]})).unwrap();
    s.set_camera(&look_at([-1.2, -0.8, 0.2], [0.5, 0.3, -0.5], 70.0))
        .unwrap();
    s
}

fn check_split(rs: &RenderScene, path: &[Vertex]) {
    let n = path.len();
    // the light-side view of the same path
    let mut light: Vec<Vertex> = path.iter().rev().copied().collect();
    for (k, v) in light.iter_mut().enumerate() {
        let j = n - 1 - k;
        v.pdf_fwd = path[j].pdf_rev;
        v.pdf_rev = path[j].pdf_fwd;
        v.delta = if j >= 1 { path[j - 1].delta } else { false };
    }
    let mut origin = light[0];
    origin.kind = VertexKind::Light;
    origin.pdf_fwd = origin.pdf_light_origin(rs, &light[1]);
    light[0] = origin;
    light[1].pdf_fwd = light[0].pdf_light(rs, &light[1]);
    // every strategy once, and a subset (no general connections past 3 segments, light
    // subpaths in 40 % of the samples): the weights of the strategies used sum to 1
    let subset = Strategies {
        max_connection_length: 3,
        light_paths: 0.4,
        light_choice_by_place: false,
    };
    // s = 1 choosing its light by where the camera vertex is (bdpt's default)
    let by_place = Strategies {
        light_choice_by_place: true,
        ..subset
    };
    let all_by_place = Strategies {
        light_choice_by_place: true,
        ..Strategies::ALL
    };
    for (h, set) in [
        (Heuristic::Balance, Strategies::ALL),
        (Heuristic::Power, Strategies::ALL),
        (Heuristic::Balance, subset),
        (Heuristic::Power, subset),
        (Heuristic::Balance, by_place),
        (Heuristic::Power, by_place),
        (Heuristic::Power, all_by_place),
    ] {
        let mut sum = 0.0f64;
        let mut ws = Vec::new();
        for s in 0..=n {
            let t = n - s;
            if t == 0 || !set.has(s, t, path[n - 2].connectible(rs)) {
                continue;
            }
            let sampled = if s == 1 {
                Some(&light[0])
            } else if t == 1 {
                Some(&path[0])
            } else {
                None
            };
            let w = if set == Strategies::ALL {
                mis_weight(rs, &light[..s], &path[..t], sampled, s, t, h)
            } else {
                let st = Strategy { s, t };
                mis_weight_over(rs, &light[..s], &path[..t], sampled, st, h, set)
            };
            assert!((0.0..=1.0 + 1e-5).contains(&w), "weight {w} for ({s}, {t})");
            ws.push((s, t, w));
            sum += w as f64;
        }
        // a subset leaves the end strategies of a long path, whose density ratio is a
        // product over every vertex (single precision: measured ≤ 6.7e-3 off at 9 vertices,
        // where the full set is ≤ 5e-4 off)
        let full = set.max_connection_length == usize::MAX && set.light_paths == 1.0;
        let tol = if full { 1e-3 } else { 1e-2 };
        assert!(
            (sum - 1.0).abs() < tol,
            "{h:?} {set:?}: weights of a {n}-vertex path sum to {sum}: {ws:?}"
        );
    }
}

/// Split a camera path ending on an emitter into every (s, t) and check that
/// the MIS weights of all strategies sum to 1.
#[test]
fn mis_weights_of_all_strategies_sum_to_one() {
    let scene = light_box();
    let rs = RenderScene::build(&scene, 32, 24);
    let mut checked = 0;
    let mut stats = Stats::default();
    let mut path = Vec::new();
    for i in 0..20000u32 {
        let mut sampler = PixelSampler::new(SamplerKind::Independent, 7, i, 1);
        camera_subpath(
            &rs,
            Vec2::new(16.0, 12.0),
            &mut sampler,
            Limits {
                max_vertices: 9,
                rr_depth: 1000,
                rr_scale: RouletteScale::Absolute,
            },
            &mut path,
            &mut stats,
        );
        for n in 2..=path.len() {
            if !path[n - 1].is_emitter(&rs) || path[n - 1].kind == VertexKind::Environment {
                continue;
            }
            check_split(&rs, &path[..n]);
            checked += 1;
        }
        if checked > 300 {
            break;
        }
    }
    assert!(
        checked > 100,
        "only {checked} emitter-terminated paths were checked"
    );
}

/// pdf_fwd / pdf_rev stored by the walk equal an independent evaluation.
#[test]
fn stored_densities_agree_with_independent_evaluation() {
    let scene = light_box();
    let rs = RenderScene::build(&scene, 32, 24);
    let mut stats = Stats::default();
    let mut path = Vec::new();
    let mut compared = 0;
    let mut off = 0;
    for i in 0..2000u32 {
        let mut sampler = PixelSampler::new(SamplerKind::Sobol, 3, i, 2);
        camera_subpath(
            &rs,
            Vec2::new(5.0 + (i % 20) as f32, 7.0),
            &mut sampler,
            Limits {
                max_vertices: 8,
                rr_depth: 1000,
                rr_scale: RouletteScale::Absolute,
            },
            &mut path,
            &mut stats,
        );
        for k in 1..path.len() {
            if path[k].kind == VertexKind::Environment {
                continue;
            }
            let prev2 = if k >= 2 { Some(&path[k - 2]) } else { None };
            let fwd = path[k - 1].pdf(&rs, prev2, &path[k]);
            let rel = (fwd - path[k].pdf_fwd).abs() / fwd.max(1e-12);
            // the stored density uses the sampled direction, the independent one the
            // direction between the (offset) points: they differ where vertices are
            // very close together (corners)
            assert!(
                fwd.is_finite() && path[k].pdf_fwd.is_finite(),
                "vertex {k}: non-finite density"
            );
            if rel > 1e-2 {
                off += 1;
            }
            compared += 1;
            if k + 1 < path.len()
                && k >= 1
                && path[k].kind == VertexKind::Surface
                && path[k - 1].kind == VertexKind::Surface
                && !path[k].delta
            {
                let next = if k + 2 <= path.len() {
                    Some(&path[k + 1])
                } else {
                    None
                };
                if let Some(nx) = next {
                    let rev = path[k].pdf(&rs, Some(nx), &path[k - 1]);
                    let rel = (rev - path[k - 1].pdf_rev).abs() / rev.max(1e-12);
                    if rel > 1e-2 {
                        off += 1;
                    }
                }
            }
        }
    }
    assert!(compared > 1000);
    eprintln!("{off} of {compared} densities differ by > 1 %");
    assert!(
        (off as f64) < 0.005 * compared as f64,
        "{off} of {compared} densities differ by > 1 %"
    );
}

fn mean_of(
    s: &Scene,
    method: &str,
    w: u32,
    h: u32,
    spp: u32,
    seed: u64,
    settings: serde_json::Value,
) -> [f64; 3] {
    mean_rgb(&render(s, method, w, h, spp, seed, 0, settings).rgba)
}

#[test]
fn furnace_lt_and_bdpt_within_one_percent() {
    let s = furnace(0.8, 0.5);
    for m in ["lt", "bdpt"] {
        let v = mean_of(&s, m, 16, 16, 64, 1, json!({}))[0];
        assert!((v / 2.5 - 1.0).abs() < 0.01, "{m}: furnace {v} vs 2.5");
    }
}

#[test]
fn direct_light_on_a_floor_agrees_across_methods() {
    // floor lit by a point light and a sphere light; lt, bdpt and pt agree
    let mut s = Scene::new();
    s.add_material("floor", &json!({"base_color": [0.5, 0.5, 0.5]}))
        .unwrap();
    let m = s.add_mesh(quad("floor", 2.0));
    s.add_instance(m, DMat4::IDENTITY, "floor").unwrap();
    s.add_light(
        "p",
        &json!({"type": "point", "position": [0.3, 0.0, 1.0], "intensity": [4, 4, 4]}),
    )
    .unwrap();
    s.add_light("s", &json!({"type": "sphere", "position": [-0.5, 0.2, 0.8], "radius": 0.2, "radiance": [3, 3, 3]})).unwrap();
    s.set_camera(&json!({"type": "pinhole", "fov": 50.0, "transform": [[1,0,0,0],[0,1,0,0],[0,0,1,2.0],[0,0,0,1]]})).unwrap();
    let pt = mean_of(&s, "pt", 32, 32, 256, 1, json!({}))[0];
    for m in ["lt", "bdpt"] {
        let v = mean_of(&s, m, 32, 32, 256, 2, json!({}))[0];
        assert!((v / pt - 1.0).abs() < 0.01, "{m}: {v} vs pt {pt}");
    }
}

#[test]
fn light_box_lt_bdpt_pt_agree() {
    let s = light_box();
    let pt = mean_of(&s, "pt", 32, 24, 256, 1, json!({}));
    for m in ["bdpt", "lt"] {
        let v = mean_of(&s, m, 32, 24, 256, 2, json!({}));
        for c in 0..3 {
            assert!(
                (v[c] / pt[c] - 1.0).abs() < 0.015,
                "{m} channel {c}: {} vs pt {}",
                v[c],
                pt[c]
            );
        }
    }
    // balance heuristic too
    let v = mean_of(&s, "bdpt", 32, 24, 256, 3, json!({"balance": true}));
    assert!((v[0] / pt[0] - 1.0).abs() < 0.02);
}

/// bdpt's cost settings (issue #19) stay unbiased: a light subpath in a quarter of the
/// samples with no general connections past 2 segments, and Veach's full set with the old
/// absolute light roulette, both agree with pt on the light box.
#[test]
fn bdpt_cost_settings_agree_with_pt() {
    let base: u64 = std::env::var("PENUMBRA_SEED_BASE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let s = light_box();
    let pt = mean_of(&s, "pt", 32, 24, 256, base + 11, json!({}));
    for st in [
        json!({"light_paths": 0.25, "connection_length": 2}),
        json!({"light_paths": 1.0, "connection_length": -1, "light_roulette": false}),
    ] {
        let v = mean_of(&s, "bdpt", 32, 24, 256, base + 12, st.clone());
        for c in 0..3 {
            let r = v[c] / pt[c] - 1.0;
            eprintln!("{st}: channel {c} bdpt / pt - 1 = {r:.4}");
            assert!(r.abs() < 0.02, "{st} channel {c}: {} vs pt {}", v[c], pt[c]);
        }
    }
}

#[test]
fn lt_is_deterministic_and_crops_exactly() {
    let s = light_box();
    let a = render(&s, "lt", 30, 20, 4, 9, 1, json!({}));
    let b = render(&s, "lt", 30, 20, 4, 9, 2, json!({}));
    assert!(a.rgba == b.rgba, "lt differs between 1 and 2 threads");
    let c = render(&s, "bdpt", 30, 20, 4, 9, 1, json!({}));
    let d = render(&s, "bdpt", 30, 20, 4, 9, 3, json!({}));
    assert!(c.rgba == d.rgba, "bdpt differs between 1 and 3 threads");
    let crop = penumbra::film::Rect {
        x: 5,
        y: 4,
        w: 11,
        h: 9,
    };
    let opts = penumbra::render::RenderOptions {
        method: "lt".into(),
        spp: Some(4),
        width: 30,
        height: 20,
        crop: Some(crop),
        seed: 9,
        ..Default::default()
    };
    let part = penumbra::render::render(&s, &opts, &mut |_| true).unwrap();
    for y in 0..crop.h {
        for x in 0..crop.w {
            let p = &part.rgba[((y * crop.w + x) * 4) as usize..][..4];
            let f = &a.rgba[(((y + crop.y) * 30 + x + crop.x) * 4) as usize..][..4];
            assert_eq!(p, f, "lt crop pixel ({x},{y})");
        }
    }
    assert!(part.rgba.iter().all(|v| v.is_finite()));
}

#[test]
fn lt_refuses_orthographic_cameras() {
    let mut s = light_box();
    s.set_camera(&json!({"type": "orthographic", "ortho_size": 2.0}))
        .unwrap();
    let opts = penumbra::render::RenderOptions {
        method: "lt".into(),
        spp: Some(1),
        width: 8,
        height: 8,
        ..Default::default()
    };
    let e = penumbra::render::render(&s, &opts, &mut |_| true)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("orthographic"), "{e}");
    // bdpt works with it (no t = 1 strategies)
    let opts = penumbra::render::RenderOptions {
        method: "bdpt".into(),
        spp: Some(2),
        width: 8,
        height: 8,
        ..Default::default()
    };
    assert!(penumbra::render::render(&s, &opts, &mut |_| true).is_ok());
}

/// Issue scene `light-box`: a 5 × 4 × 3 m diffuse room lit only by a quad
/// 30 cm under the ceiling facing up (its back black): all visible light has
/// bounced at least once.
fn issue_light_box() -> Scene {
    let mut s = Scene::new();
    s.add_material("wall", &json!({"base_color": [0.75, 0.75, 0.75]}))
        .unwrap();
    s.add_material(
        "lamp",
        &json!({"base_color": [0.0, 0.0, 0.0], "emission": [40.0, 40.0, 40.0]}),
    )
    .unwrap();
    let (x, y, z) = (2.5f32, 2.0f32, 3.0f32);
    // a box, faces CCW seen from inside
    let p = [
        -x, -y, 0.0, x, -y, 0.0, x, y, 0.0, -x, y, 0.0, -x, -y, z, x, -y, z, x, y, z, -x, y, z,
    ];
    let idx = [
        0, 1, 2, 0, 2, 3, // floor (normal +z)
        4, 6, 5, 4, 7, 6, // ceiling (-z)
        0, 4, 5, 0, 5, 1, // y = -y wall (+y)
        3, 2, 6, 3, 6, 7, // y = +y wall (-y)
        0, 3, 7, 0, 7, 4, // x = -x wall (+x)
        1, 5, 6, 1, 6, 2, // x = +x wall (-x)
    ];
    let room = Mesh::new("room", &p, &idx, None, None, None).unwrap();
    let m = s.add_mesh(room);
    s.add_instance(m, DMat4::IDENTITY, "room").unwrap();
    let q = [
        -0.25f32, -0.25, 0.0, 0.25, -0.25, 0.0, 0.25, 0.25, 0.0, -0.25, 0.25, 0.0,
    ];
    let lamp = Mesh::new("lamp", &q, &[0, 1, 2, 0, 2, 3], None, None, Some(&[1, 1])).unwrap();
    let lm = s.add_mesh(lamp);
    s.add_instance(lm, translate([0.0, 0.0, 2.7]), "lamp")
        .unwrap();
    s.set_camera(&look_at([-2.0, -1.5, 1.2], [1.0, 1.0, 1.0], 75.0))
        .unwrap();
    s
}

#[test]
fn bdpt_beats_pt_on_the_light_box_at_equal_paths() {
    let s = issue_light_box();
    let (w, h) = (24u32, 16u32);
    let r1 = render(&s, "bdpt", w, h, 1024, 100, 0, json!({}));
    let r2 = render(&s, "pt", w, h, 1024, 101, 0, json!({}));
    let reference: Vec<f32> = r1
        .rgba
        .iter()
        .zip(&r2.rgba)
        .map(|(a, b)| 0.5 * (a + b))
        .collect();
    let rel = |img: &[f32]| -> f64 {
        let mut acc = 0.0;
        for (x, y) in img.chunks_exact(4).zip(reference.chunks_exact(4)) {
            for c in 0..3 {
                let (x, y) = (x[c] as f64, y[c] as f64);
                acc += (x - y).powi(2) / (y * y + 0.01);
            }
        }
        acc / (3 * w * h) as f64
    };
    let (mut e_pt, mut e_bd) = (0.0, 0.0);
    for seed in 0..4 {
        e_pt += rel(&render(&s, "pt", w, h, 32, seed, 0, json!({})).rgba);
        e_bd += rel(&render(&s, "bdpt", w, h, 32, seed, 0, json!({})).rgba);
    }
    eprintln!(
        "light-box rel_mse at 32 spp: pt {e_pt:.4e}, bdpt {e_bd:.4e}, ratio {:.2}",
        e_pt / e_bd
    );
    assert!(
        e_pt / e_bd >= 1.5,
        "bdpt must beat pt by >= 1.5x: pt {e_pt:.3e} vs bdpt {e_bd:.3e}"
    );
}

#[test]
fn thin_lens_lt_bdpt_agree_with_pt() {
    // depth of field: light tracing must sample the lens (W_e over the lens area)
    let mut s = light_box();
    let mut cam = look_at([-1.2, -0.8, 0.2], [0.5, 0.3, -0.5], 60.0);
    cam["type"] = json!("thin_lens");
    cam["focal_length"] = json!(0.05);
    cam["fstop"] = json!(0.5);
    cam["focus_distance"] = json!(1.5);
    s.set_camera(&cam).unwrap();
    let pt = mean_of(&s, "pt", 24, 16, 256, 1, json!({}));
    let lt = mean_of(&s, "lt", 24, 16, 256, 2, json!({}));
    let bd = mean_of(&s, "bdpt", 24, 16, 128, 3, json!({}));
    for c in 0..3 {
        assert!(
            (lt[c] / pt[c] - 1.0).abs() < 0.02,
            "thin lens lt {:?} vs pt {:?}",
            lt,
            pt
        );
        assert!(
            (bd[c] / pt[c] - 1.0).abs() < 0.02,
            "thin lens bdpt {:?} vs pt {:?}",
            bd,
            pt
        );
    }
}
