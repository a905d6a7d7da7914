//! Emission a node program drives (#18): an image-textured emissive quad seen by the camera
//! and lighting a diffuse floor. The camera sees texture × strength at the pixel centres;
//! the floor's radiance matches an independent quadrature of the textured emitter; next-event
//! estimation and BSDF sampling agree point by point (same radiance, same density: MIS is
//! exact); pt, bdpt and lt agree; a per-hit Mix Shader factor over an emissive leaf weighs
//! its emission; no emitter the program may light gets probability 0.

mod common;

use common::*;
use glam::{DMat4, DVec3, Vec2, Vec3};
use penumbra::scene::Scene;
use penumbra::texture::Texture;
use penumbra::world::RenderScene;
use serde_json::{Value, json};

/// Emission strength of the textured lamp.
const STRENGTH: f32 = 2.5;
/// Albedo of the lamp over the floor (its underside sends the floor's light back: indirect
/// light for the photon and VPL methods).
const LAMP_ALBEDO: f32 = 0.6;

/// A 4 × 4 RGB texture with strong contrast (a black texel included).
fn lamp_texture() -> Texture {
    let mut d = Vec::new();
    for j in 0..4 {
        for i in 0..4 {
            let k = (i + 4 * j) as f32;
            d.extend_from_slice(&[
                (k * 0.37).fract() * 1.5,
                ((k + 3.0) * 0.61).fract(),
                if (i + j) % 3 == 0 {
                    0.0
                } else {
                    0.2 + 0.05 * k
                },
            ]);
        }
    }
    d[0..3].copy_from_slice(&[0.0, 0.0, 0.0]);
    Texture::new("lamp", 4, 4, 3, d, "clamp").unwrap()
}

/// The lamp's material: Emission(Color = image, Strength = STRENGTH) on a diffuse of albedo
/// `base`.
fn lamp_material(t: usize, base: f32) -> Value {
    json!({"type": "diffuse", "base_color": [base, base, base],
        "nodes": [{"type": "tex_image", "texture": t},
                  {"type": "vector_math", "operation": "multiply",
                   "inputs": {"vector": [0, "color"], "vector_001": [STRENGTH, STRENGTH, STRENGTH]}}],
        "inputs": {"emission": [1, "vector"]}})
}

fn ortho_down(z: f64, size: f64) -> Value {
    let mut c = look_at([0.0, 0.0, z], [0.0, 0.0, z - 1.0], 40.0);
    c["type"] = json!("orthographic");
    c["ortho_size"] = json!(size);
    c
}

/// World (x, y) of pixel (i, j)'s centre for `ortho_down(_, size)` at `n` × `n`.
fn pixel_xy(i: usize, j: usize, n: usize, size: f32) -> Vec2 {
    let h = size * 0.5;
    Vec2::new(
        (-1.0 + 2.0 * (i as f32 + 0.5) / n as f32) * h,
        (1.0 - 2.0 * (j as f32 + 0.5) / n as f32) * h,
    )
}

#[test]
fn camera_sees_texture_times_strength() {
    let tex = lamp_texture();
    let mut s = Scene::new();
    let t = s.add_texture(tex.clone());
    s.add_material("lamp", &lamp_material(t, 0.0)).unwrap();
    let m = s.add_mesh(uv_quad("lamp"));
    s.add_instance(m, DMat4::IDENTITY, "lamp").unwrap();
    s.set_camera(&ortho_down(1.0, 2.0)).unwrap();
    s.set_film(&json!({"filter": "box", "filter_width": 1e-4}))
        .unwrap();
    let n = 32;
    let out = render(&s, "pt", n as u32, n as u32, 1, 3, 0, json!({}));
    let mut worst = 0.0f32;
    for j in 0..n {
        for i in 0..n {
            let xy = pixel_xy(i, j, n, 2.0);
            let uv = (xy + Vec2::ONE) * 0.5;
            let want = tex.eval(uv) * STRENGTH;
            let px = &out.rgba[(j * n + i) * 4..(j * n + i) * 4 + 3];
            for c in 0..3 {
                assert!(px[c].is_finite());
                worst = worst.max((px[c] - want[c]).abs() / (want[c] + 0.05));
            }
        }
    }
    assert!(worst < 2e-3, "worst relative error {worst}");
}

/// The lamp (1 × 1 m, centred at height 1, facing down, albedo [`LAMP_ALBEDO`]; UV u along
/// +x, v along −y) over a diffuse floor of albedo 0.5; `baked`: instead, `baked` × `baked` constant-emission
/// sub-quads with the texture's mean over each.
fn lamp_over_floor(baked: Option<usize>) -> (Scene, Texture) {
    let tex = lamp_texture();
    let mut s = Scene::new();
    let t = s.add_texture(tex.clone());
    s.add_material(
        "floor",
        &json!({"type": "diffuse", "base_color": [0.5, 0.5, 0.5]}),
    )
    .unwrap();
    let f = s.add_mesh(quad("floor", 2.0));
    s.add_instance(f, DMat4::IDENTITY, "floor").unwrap();
    // facing down: local (x, y, 0) -> (x, -y, 1)
    let down = DMat4::from_translation(DVec3::new(0.0, 0.0, 1.0))
        * DMat4::from_rotation_x(std::f64::consts::PI)
        * DMat4::from_scale(DVec3::splat(0.5));
    match baked {
        None => {
            s.add_material("lamp", &lamp_material(t, LAMP_ALBEDO))
                .unwrap();
            let mut q = uv_quad("lamp");
            q.material_ids = vec![1; 2];
            let m = s.add_mesh(q);
            s.add_instance(m, down, "lamp").unwrap();
        }
        Some(k) => {
            let mut quads = Vec::new();
            for b in 0..k {
                for a in 0..k {
                    let (u0, v0, du) = (a as f32 / k as f32, b as f32 / k as f32, 1.0 / k as f32);
                    let e = texture_mean(&tex, u0, v0, du) * STRENGTH;
                    let mat = s
                        .add_material(
                            &format!("lamp{a}_{b}"),
                            &json!({"type": "diffuse",
                                    "base_color": [LAMP_ALBEDO, LAMP_ALBEDO, LAMP_ALBEDO],
                                    "emission": [e.x, e.y, e.z]}),
                        )
                        .unwrap();
                    let (x0, y0, x1, y1) = (
                        -1.0 + 2.0 * u0,
                        -1.0 + 2.0 * v0,
                        -1.0 + 2.0 * (u0 + du),
                        -1.0 + 2.0 * (v0 + du),
                    );
                    quads.push((
                        [[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]],
                        mat as u32,
                    ));
                }
            }
            let q: Vec<[[f32; 3]; 4]> = quads.iter().map(|q| q.0).collect();
            let mut mesh = quads_mesh("lamp", &q);
            mesh.material_ids = quads.iter().flat_map(|q| [q.1, q.1]).collect();
            let m = s.add_mesh(mesh);
            s.add_instance(m, down, "lamp").unwrap();
        }
    }
    (s, tex)
}

/// Mean of the texture over the UV square [u0, u0 + d] × [v0, v0 + d] (8 × 8 midpoints).
fn texture_mean(tex: &Texture, u0: f32, v0: f32, d: f32) -> Vec3 {
    let mut sum = Vec3::ZERO;
    for b in 0..8 {
        for a in 0..8 {
            sum += tex.eval(Vec2::new(
                u0 + d * (a as f32 + 0.5) / 8.0,
                v0 + d * (b as f32 + 0.5) / 8.0,
            ));
        }
    }
    sum / 64.0
}

/// Radiance of the floor at (x, y, 0): albedo/π × ∫ L cosθ cosθ' / r² dA over the lamp
/// (midpoint rule, `g` × `g` cells).
fn floor_radiance(tex: &Texture, x: f32, y: f32, g: usize) -> Vec3 {
    let mut e = Vec3::ZERO;
    let da = 1.0 / (g * g) as f32;
    for b in 0..g {
        for a in 0..g {
            let (u, v) = ((a as f32 + 0.5) / g as f32, (b as f32 + 0.5) / g as f32);
            // lamp point: local (2u − 1, 2v − 1) · 0.5 -> world (u − 0.5, 0.5 − v, 1)
            let (px, py) = (u - 0.5, 0.5 - v);
            let d = Vec3::new(px - x, py - y, 1.0);
            let r2 = d.length_squared();
            let c = 1.0 / r2.sqrt();
            e += tex.eval(Vec2::new(u, v)) * STRENGTH * (c * c / r2) * da;
        }
    }
    e * (0.5 / std::f32::consts::PI)
}

#[test]
fn floor_radiance_matches_quadrature() {
    let (mut s, tex) = lamp_over_floor(None);
    s.set_camera(&ortho_down(0.5, 2.0)).unwrap();
    let n = 16;
    let spp = 256;
    let out = render(
        &s,
        "pt",
        n as u32,
        n as u32,
        spp,
        7,
        0,
        json!({"max_depth": 2}),
    );
    // per pixel: the camera ray hits the floor at pixel_xy (box filter 1 px: average the
    // quadrature over the pixel, 4 × 4 points)
    let (mut sum_err2, mut sum_ref2, mut z_max) = (0.0f64, 0.0f64, 0.0f64);
    let mut tot = [0.0f64; 2];
    for j in 0..n {
        for i in 0..n {
            let c = pixel_xy(i, j, n, 2.0);
            let w = 2.0 / n as f32;
            let mut want = Vec3::ZERO;
            for b in 0..4 {
                for a in 0..4 {
                    let off =
                        Vec2::new((a as f32 + 0.5) / 4.0 - 0.5, (b as f32 + 0.5) / 4.0 - 0.5) * w;
                    want += floor_radiance(&tex, c.x + off.x, c.y + off.y, 48) / 16.0;
                }
            }
            let px = &out.rgba[(j * n + i) * 4..(j * n + i) * 4 + 3];
            for ch in 0..3 {
                assert!(px[ch].is_finite());
                let d = (px[ch] - want[ch]) as f64;
                sum_err2 += d * d;
                sum_ref2 += (want[ch] as f64).powi(2);
                tot[0] += px[ch] as f64;
                tot[1] += want[ch] as f64;
            }
            let _ = &mut z_max;
        }
    }
    let rel = (sum_err2 / sum_ref2).sqrt();
    let mean_rel = tot[0] / tot[1] - 1.0;
    println!("floor vs quadrature: relative RMS {rel:.4}, mean {mean_rel:+.5}");
    assert!(rel < 0.03, "relative RMS error {rel}");
    assert!(mean_rel.abs() < 0.005, "mean relative error {mean_rel}");
}

/// Per-region means (4 × 4 blocks) of an image and their standard errors from the
/// between-seed spread.
fn block_means(imgs: &[Vec<f32>], n: usize) -> (Vec<f64>, Vec<f64>) {
    let k = imgs.len() as f64;
    let blocks = 4;
    let bs = n / blocks;
    let mut mean = vec![0.0; blocks * blocks];
    let mut var = vec![0.0; blocks * blocks];
    let per: Vec<Vec<f64>> = imgs
        .iter()
        .map(|img| {
            let mut v = vec![0.0; blocks * blocks];
            for j in 0..n {
                for i in 0..n {
                    let p = &img[(j * n + i) * 4..(j * n + i) * 4 + 3];
                    v[(j / bs) * blocks + i / bs] +=
                        (p[0] + p[1] + p[2]) as f64 / (3 * bs * bs) as f64;
                }
            }
            v
        })
        .collect();
    for b in 0..blocks * blocks {
        mean[b] = per.iter().map(|v| v[b]).sum::<f64>() / k;
        var[b] = per.iter().map(|v| (v[b] - mean[b]).powi(2)).sum::<f64>() / (k - 1.0) / k;
    }
    (mean, var.iter().map(|v| v.sqrt()).collect())
}

#[test]
fn pt_bdpt_lt_and_baked_emitter_agree() {
    // a pinhole view of the floor and the lamp's dark back; pt, bdpt and lt of the textured
    // lamp, and pt of the lamp baked into 16 × 16 constant sub-quads: region means agree
    // within 4.5 standard errors (from 4 seeds each) plus 1.5 % (the baking's own error)
    let n = 32;
    let cam = look_at([0.3, -2.6, 1.6], [0.0, 0.0, 0.3], 50.0);
    let run = |baked: Option<usize>, method: &str, spp: u32| {
        let (mut s, _) = lamp_over_floor(baked);
        s.set_camera(&cam).unwrap();
        let imgs: Vec<Vec<f32>> = (0..4)
            .map(|seed| {
                let out = render(
                    &s,
                    method,
                    n as u32,
                    n as u32,
                    spp,
                    11 + seed,
                    0,
                    json!({"max_depth": 3}),
                );
                assert!(out.rgba.iter().all(|x| x.is_finite()), "{method}: NaN/Inf");
                out.rgba
            })
            .collect();
        block_means(&imgs, n)
    };
    let (pt, pt_se) = run(None, "pt", 48);
    for (name, (m, se), slack) in [
        ("bdpt", run(None, "bdpt", 24), 0.0),
        ("lt", run(None, "lt", 48), 0.0),
        ("baked pt", run(Some(16), "pt", 48), 0.015),
    ] {
        for b in 0..pt.len() {
            let sd = (pt_se[b].powi(2) + se[b].powi(2)).sqrt();
            let d = (m[b] - pt[b]).abs();
            assert!(
                d <= 4.5 * sd + slack * pt[b] + 1e-4,
                "{name} block {b}: {} vs pt {} (se {sd})",
                m[b],
                pt[b]
            );
        }
        let tot: f64 = m.iter().sum::<f64>() / pt.iter().sum::<f64>() - 1.0;
        println!("{name} / pt − 1 over the image: {tot:+.4}");
    }
}

/// A small deterministic generator for the service-level checks.
fn lcg(state: &mut u64) -> f32 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*state >> 40) as f32 / (1u64 << 24) as f32
}

#[test]
fn light_sample_and_hit_see_the_same_radiance_and_density() {
    // MIS is exact when a point sampled by next-event estimation and the same point hit by
    // a BSDF ray get the same radiance and the same density (light choice × point)
    let (mut s, _) = lamp_over_floor(None);
    s.set_camera(&ortho_down(0.5, 2.0)).unwrap();
    let rs = RenderScene::build(&s, 8, 8);
    assert_eq!(rs.lights.shaded.len(), 2);
    assert_eq!(rs.analysis()["emissive_triangles_per_point"], 2);
    let mut st = 5u64;
    let mut checked = 0;
    let (mut nee, mut bsdf) = (Vec3::ZERO, Vec3::ZERO);
    let x = Vec3::new(0.2, -0.1, 0.0) - rs.camera.origin.as_vec3();
    let nx = Vec3::Z;
    let samples = 120000;
    for _ in 0..samples {
        let ul = lcg(&mut st);
        let u = Vec2::new(lcg(&mut st), lcg(&mut st));
        // next-event estimation
        if let Some((li, pmf)) = rs.lights.choose_at(x, nx, ul)
            && let Some(ls) = rs.sample_light_li(li, x, u)
        {
            let cos = ls.wi.dot(nx).max(0.0);
            nee += ls.li * (cos / (pmf * ls.pdf));
            // the BSDF ray toward the same point
            let o = x + nx * 1e-4;
            let d = (ls.target - o).normalize();
            let h = rs
                .intersect(o, d, f32::INFINITY, penumbra::scene::RayKind::Diffuse)
                .expect("the lamp is hit");
            assert_eq!(h.light, Some(li));
            let le = rs.light_le(li, h.p, h.ng, -d, None);
            let light = &rs.lights.lights[li as usize];
            let pdf_hit =
                rs.lights.pmf_at(x, nx, li) * light.pdf_li(x, ls.wi, h.p, h.ng, (h.p - x).length());
            assert!((pmf - rs.lights.pmf_at(x, nx, li)).abs() <= 1e-6 * pmf);
            assert!(
                (pdf_hit / (pmf * ls.pdf) - 1.0).abs() < 2e-3,
                "{pdf_hit} vs {}",
                pmf * ls.pdf
            );
            assert!(
                (le - ls.li).abs().max_element() <= 2e-4 * (ls.li.max_element() + 0.01),
                "{le} vs {}",
                ls.li
            );
            checked += 1;
        }
        // BSDF (cosine) sampling alone
        let (u1, u2) = (lcg(&mut st), lcg(&mut st));
        let r = u1.sqrt();
        let phi = std::f32::consts::TAU * u2;
        let w = Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt());
        if let Some(h) = rs.intersect(
            x + nx * 1e-4,
            w,
            f32::INFINITY,
            penumbra::scene::RayKind::Diffuse,
        ) && let Some(li) = h.light
        {
            // cos / pdf = π for cosine sampling
            bsdf += rs.light_le(li, h.p, h.ng, -w, None) * std::f32::consts::PI;
        }
    }
    assert!(checked > samples / 2, "{checked}");
    let (nee, bsdf) = (nee / samples as f32, bsdf / samples as f32);
    println!("irradiance: NEE {nee}, BSDF {bsdf}");
    for c in 0..3 {
        assert!(
            (nee[c] / bsdf[c] - 1.0).abs() < 0.04,
            "NEE {nee} vs BSDF {bsdf}"
        );
    }
}

#[test]
fn no_emitter_the_program_may_light_gets_probability_zero() {
    // emission only in the strip u > 0.99, which the fixed estimate points miss: both
    // triangles can still emit, so both keep a share of the choice
    let mut s = Scene::new();
    s.add_material(
        "lamp",
        &json!({"type": "diffuse", "base_color": [0, 0, 0],
            "nodes": [{"type": "tex_coord"},
                      {"type": "separate_xyz", "inputs": {"vector": [0, "uv"]}},
                      {"type": "math", "operation": "greater_than", "inputs": {"value": [1, "x"], "value_001": 0.99}},
                      {"type": "math", "operation": "multiply", "inputs": {"value": [2, "value"], "value_001": 5.0}}],
            "inputs": {"emission": [3, "value"]}}),
    )
    .unwrap();
    let m = s.add_mesh(uv_quad("lamp"));
    s.add_instance(m, DMat4::IDENTITY, "lamp").unwrap();
    s.set_camera(&ortho_down(1.0, 2.0)).unwrap();
    let rs = RenderScene::build(&s, 8, 8);
    let p: Vec<f32> = rs.lights.shaded.iter().map(|&l| rs.lights.pmf(l)).collect();
    println!("pmfs {p:?}");
    assert!(p.iter().all(|&x| x > 0.0), "{p:?}");
    assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-5);
}

#[test]
fn driven_mix_weighs_the_emissive_leaf() {
    // mix(fac = a grey image, black diffuse, Emission 3): the camera sees 3 · fac
    let fac = Texture::new("fac", 4, 1, 1, vec![0.0, 0.25, 0.5, 1.0], "clamp").unwrap();
    let mut s = Scene::new();
    let t = s.add_texture(fac.clone());
    s.add_material(
        "mix",
        &json!({"type": "mix", "shaders": [{"type": "diffuse", "base_color": [0, 0, 0]},
                {"type": "diffuse", "base_color": [0, 0, 0], "emission": [3, 3, 3]}],
            "nodes": [{"type": "tex_image", "texture": t}], "inputs": {"fac": [0, "color"]}}),
    )
    .unwrap();
    let m = s.add_mesh(uv_quad("mix"));
    s.add_instance(m, DMat4::IDENTITY, "mix").unwrap();
    s.set_camera(&ortho_down(1.0, 2.0)).unwrap();
    s.set_film(&json!({"filter": "box", "filter_width": 1e-4}))
        .unwrap();
    let n = 16;
    for method in ["pt", "bdpt"] {
        let out = render(&s, method, n as u32, n as u32, 1, 3, 0, json!({}));
        for j in 0..n {
            for i in 0..n {
                let uv = (pixel_xy(i, j, n, 2.0) + Vec2::ONE) * 0.5;
                let want = 3.0 * fac.eval(uv).x;
                let got = out.rgba[(j * n + i) * 4];
                assert!(
                    (got - want).abs() < 2e-3 * (want + 0.1),
                    "{method} pixel {i},{j}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn renders_do_not_depend_on_the_thread_count() {
    let (mut s, _) = lamp_over_floor(None);
    s.set_camera(&look_at([0.3, -2.6, 1.6], [0.0, 0.0, 0.3], 50.0))
        .unwrap();
    for method in ["pt", "bdpt"] {
        let a = render(&s, method, 16, 16, 4, 9, 1, json!({}));
        let b = render(&s, method, 16, 16, 4, 9, 2, json!({}));
        assert!(a.rgba == b.rgba, "{method}: 1 vs 2 threads differ");
    }
}

#[test]
fn every_method_reads_the_program_emission() {
    // the lamp over the floor through every method: finite, and the image mean near pt's
    // (biased methods within 12 %): a method reading the estimate instead of the program,
    // or no emission, is far off (the lamp's top is dark: its back faces the camera)
    let (mut s, _) = lamp_over_floor(None);
    s.set_camera(&look_at([0.3, -2.6, 1.6], [0.0, 0.0, 0.3], 50.0))
        .unwrap();
    let mean = |m: &str, spp: u32| {
        let out = render(&s, m, 24, 24, spp, 4, 0, json!({}));
        assert!(out.rgba.iter().all(|x| x.is_finite()), "{m}: NaN/Inf");
        let v = mean_rgb(&out.rgba);
        (v[0] + v[1] + v[2]) / 3.0
    };
    let pt = mean("pt", 64);
    for (m, spp) in [
        ("bdpt", 16),
        ("lt", 32),
        ("pm", 8),
        ("ppm", 8),
        ("sppm", 8),
        ("vpl", 8),
        ("ic", 8),
        ("pbgi", 8),
        ("mlt", 16),
    ] {
        let v = mean(m, spp);
        println!("{m}: mean {v:.5} / pt {pt:.5} − 1 = {:+.4}", v / pt - 1.0);
        assert!((v / pt - 1.0).abs() < 0.12, "{m}: mean {v} vs pt {pt}");
    }
}
