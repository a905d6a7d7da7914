//! Leaves of a mix with their own shading normals (a Normal Map / Bump feeding one shader of
//! a Mix / Add Shader): at the BSDF level the framed mix samples its own pdf (chi-square),
//! its samples carry its eval / pdf, its eval is each leaf's f times the leaf's own cosine,
//! importance is the adjoint of radiance, and nothing is NaN; at the render level a mix of
//! a bumped leaf with itself is that leaf, a mix of a bumped and a plain leaf is the mean of
//! the two, a white mix of two tilted diffuse leaves never adds energy and is never black,
//! and light tracing through a mix of a tilted leaf with itself is light tracing of that leaf.

mod common;

use common::*;
use glam::{Vec2, Vec3};
use penumbra::bsdf::{
    Bsdf, Conductor, ConductorFresnel, Frame, Ggx, Mix, Principled, PrincipledParams, Transport,
};
use penumbra::sampling::hash::Pcg32;
use penumbra::scene::Scene;
use serde_json::{Value, json};

fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
}

fn leaves() -> [Bsdf; 3] {
    let base = Vec3::new(0.8, 0.5, 0.2);
    [
        Bsdf::Principled(Principled::new(&PrincipledParams {
            base_color: base,
            roughness: 0.4,
            ..Default::default()
        })),
        Bsdf::Conductor(Conductor::new(
            Ggx::from_roughness(0.35, 0.0),
            ConductorFresnel::Schlick { f0: base },
            true,
        )),
        Bsdf::Lambert {
            albedo: Vec3::new(0.6, 0.6, 0.6),
        },
    ]
}

/// Principled in the hit's frame, a rough conductor tilted 35° and a Lambert tilted 25°
/// the other way.
fn framed() -> Bsdf {
    let [p, c, l] = leaves();
    Mix::build_framed([
        (0.4, p, None),
        (0.35, c, Some(dir(35.0, 20.0))),
        (0.25, l, Some(dir(25.0, 200.0))),
    ])
}

/// The same leaves, all in the hit's frame.
fn unframed() -> Bsdf {
    let [p, c, l] = leaves();
    Mix::build([(0.4, p), (0.35, c), (0.25, l)])
}

fn views() -> Vec<Vec3> {
    vec![dir(20.0, 10.0), dir(50.0, 100.0), dir(75.0, 250.0)]
}

#[test]
fn a_framed_mix_samples_its_own_pdf() {
    let b = framed();
    let mut ps = Vec::new();
    for (k, wo) in views().into_iter().enumerate() {
        let mut rc = Pcg32::new(40 + k as u64, 3);
        let p = chi2_sphere(
            200_000,
            16,
            32,
            |u| b.sample(wo, rc.next_f32(), u).map(|s| s.wi),
            |wi| b.pdf(wo, wi) as f64,
            70 + k as u64,
        );
        ps.push((wo, p));
    }
    let alpha = 1.0 - (1.0 - 1e-3f64).powf(1.0 / ps.len() as f64);
    for (wo, p) in &ps {
        assert!(
            *p > alpha,
            "wo = {wo}: chi-square p = {p:.2e} < {alpha:.2e}"
        );
    }
    // the test can fail: the framed mix's samples against the pdf of the same leaves
    // in the hit's frame
    let flat = unframed();
    let wo = views()[1];
    let mut rc = Pcg32::new(1, 3);
    let p = chi2_sphere(
        200_000,
        16,
        32,
        |u| b.sample(wo, rc.next_f32(), u).map(|s| s.wi),
        |wi| flat.pdf(wo, wi) as f64,
        9,
    );
    assert!(p < 1e-6, "frames ignored by the pdf passed: p = {p}");
}

#[test]
fn samples_carry_eval_and_pdf_and_eval_is_each_leafs_own_cosine() {
    let b = framed();
    let Bsdf::Mix(m) = &b else {
        panic!("not a mix")
    };
    let mut rng = Pcg32::new(5, 1);
    let mut checked = 0;
    for wo in views() {
        for _ in 0..2000 {
            let (uc, u) = (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()));
            for mode in [Transport::Radiance, Transport::Importance] {
                let Some(s) = b.sample_mode(wo, uc, u, mode) else {
                    continue;
                };
                let f = b.eval_mode(wo, s.wi, mode);
                let pdf = b.pdf(wo, s.wi);
                assert!((s.f - f).abs().max_element() <= 1e-4 * f.max_element().max(1.0));
                assert!((s.pdf - pdf).abs() <= 1e-4 * pdf.max(1.0));
                checked += 1;
            }
            // f·|cos θ_hit| = Σ w f_leaf(wo', wi')·|cos θ_leaf| (radiance), independently
            // (wi below the hit's horizon too: the leaves' side rule)
            let wi = dir(180.0 * rng.next_f32(), 360.0 * rng.next_f32());
            let lhs = b.eval(wo, wi) * wi.z.abs();
            let mut rhs = Vec3::ZERO;
            for (i, (w, leaf)) in m.parts().iter().enumerate() {
                let fr = Frame::from_normal(m.normal(i).unwrap_or(Vec3::Z));
                let (lo, li) = (fr.to_local(wo), fr.to_local(wi));
                // (a direction across the hit's surface but not the leaf's carries nothing)
                if lo.z * wo.z > 0.0 && li.z * wi.z > 0.0 {
                    rhs += *w * leaf.eval(lo, li) * li.z.abs();
                }
            }
            assert!(
                (lhs - rhs).abs().max_element() <= 1e-4 * rhs.max_element().max(1e-3),
                "{lhs} vs {rhs}"
            );
        }
    }
    assert!(checked > 10_000, "{checked}");
}

#[test]
fn importance_is_the_adjoint_and_nothing_is_nan() {
    let mut rng = Pcg32::new(11, 2);
    let unit = |rng: &mut Pcg32| loop {
        let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - Vec3::ONE;
        if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    };
    for _ in 0..200 {
        // normals up to grazing, directions anywhere (below the hit's horizon too)
        let (n1, n2) = (unit(&mut rng), unit(&mut rng));
        let (n1, n2) = (
            Vec3::new(n1.x, n1.y, n1.z.abs() + 1e-3).normalize(),
            Vec3::new(n2.x, n2.y, n2.z.abs()).normalize_or(Vec3::Z),
        );
        let [p, c, l] = leaves();
        let b = Mix::build_framed([(0.5, p, Some(n1)), (0.3, c, None), (0.6, l, Some(n2))]);
        for _ in 0..50 {
            let (wo, wi) = (unit(&mut rng), unit(&mut rng));
            let wo = if rng.next_f32() < 0.1 {
                Vec3::new(wo.x, wo.y, 0.0).normalize()
            } else {
                wo
            };
            let r = b.eval_mode(wi, wo, Transport::Radiance);
            let i = b.eval_mode(wo, wi, Transport::Importance);
            assert!(r.is_finite() && i.is_finite() && r.min_element() >= 0.0);
            assert!(
                (r - i).abs().max_element() <= 1e-4 * r.max_element().max(1e-3),
                "{r} vs {i} wo {wo} wi {wi} n1 {n1} n2 {n2}"
            );
            let pdf = b.pdf(wo, wi);
            assert!(pdf.is_finite() && pdf >= 0.0);
            for mode in [Transport::Radiance, Transport::Importance] {
                let u = Vec2::new(rng.next_f32(), rng.next_f32());
                if let Some(s) = b.sample_mode(wo, rng.next_f32(), u, mode) {
                    assert!(s.f.is_finite() && s.pdf.is_finite() && s.wi.is_finite());
                    assert!((s.wi.length() - 1.0).abs() < 1e-3);
                }
            }
        }
    }
}

#[test]
fn nested_mixes_compose_their_frames_and_splits_keep_them() {
    let [p, c, _] = leaves();
    let inner = Mix::build_framed([(0.5, p, Some(dir(20.0, 0.0))), (0.5, c, None)]);
    let outer = Mix::build_framed([(1.0, inner, Some(dir(30.0, 90.0)))]);
    let Bsdf::Mix(m) = &outer else { panic!() };
    // the inner principled: 20° about x, then the whole inner mix tilted 30° toward y
    let n0 = m.normal(0).unwrap();
    let expect = Frame::from_normal(dir(30.0, 90.0)).to_world(dir(20.0, 0.0));
    assert!((n0 - expect).length() < 1e-5, "{n0} vs {expect}");
    assert!((m.normal(1).unwrap() - dir(30.0, 90.0)).length() < 1e-5);
    // the diffuse / rest split keeps each leaf's frame: eval = ρ_d/π + rest in every mode
    let b = framed();
    let rest = b.without_diffuse().unwrap();
    let Bsdf::Mix(r) = &rest else { panic!() };
    assert!(r.normal(1).is_some());
    // a mix with no frames has none
    let Bsdf::Mix(u) = &unframed() else { panic!() };
    assert!((0..3).all(|i| u.normal(i).is_none()));
}

// ---- render level ----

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

fn bumped(albedo: f32) -> Value {
    json!({"type": "diffuse", "base_color": [albedo, albedo, albedo],
        "nodes": [
            {"type": "tex_coord"},
            {"type": "tex_noise", "inputs": {"vector": [0, "object"], "scale": 6.0, "detail": 3.0}},
            {"type": "bump", "inputs": {"height": [1, "fac"], "strength": 1.0, "distance": 0.3}},
        ],
        "inputs": {"normal": [2, "normal"]}})
}

/// A diffuse leaf with a constant tangent-space normal map tilted `deg` toward +x.
fn tilted(albedo: f32, deg: f32) -> Value {
    let (s, c) = deg.to_radians().sin_cos();
    json!({"type": "diffuse", "base_color": [albedo, albedo, albedo],
        "nodes": [{"type": "normal_map", "inputs": {"color": [0.5 + 0.5 * s, 0.5, 0.5 + 0.5 * c], "strength": 1.0}}],
        "inputs": {"normal": [0, "normal"]}})
}

fn plain(albedo: f32) -> Value {
    json!({"type": "diffuse", "base_color": [albedo, albedo, albedo]})
}

fn img(mat: Value, method: &str, spp: u32, seed: u64) -> Vec<f32> {
    render(&sky_plane(mat), method, 32, 32, spp, seed, 1, json!({})).rgba
}

fn plane_pixels() -> Vec<usize> {
    let sky = img(plain(0.5), "pt", 4, 1);
    (0..32 * 32).filter(|&i| sky[4 * i] < 0.9).collect()
}

fn mean_over(img: &[f32], px: &[usize]) -> f64 {
    px.iter().map(|&i| img[4 * i] as f64).sum::<f64>() / px.len() as f64
}

#[test]
fn a_mix_of_a_bumped_leaf_with_itself_is_that_leaf() {
    // equal leaves in equal frames: the same directions, the same f and pdf
    let one = img(bumped(0.8), "pt", 8, 3);
    let two = img(
        json!({"type": "mix", "fac": 0.5, "shaders": [bumped(0.8), bumped(0.8)]}),
        "pt",
        8,
        3,
    );
    let flat = img(plain(0.8), "pt", 8, 3);
    let px = plane_pixels();
    assert!(px.len() > 150, "{}", px.len());
    let worst = px
        .iter()
        .map(|&i| (one[4 * i] - two[4 * i]).abs() / one[4 * i].max(1e-2))
        .fold(0.0f32, f32::max);
    eprintln!("mix(X, X) vs X: worst relative pixel difference {worst:.2e}");
    assert!(worst < 1e-3, "worst relative difference {worst}");
    // and the bump is applied (not the hit's normal)
    let diff = px
        .iter()
        .filter(|&&i| (two[4 * i] - flat[4 * i]).abs() > 0.02)
        .count();
    assert!(
        diff > px.len() / 4,
        "only {diff} pixels differ from the plain leaf"
    );
}

#[test]
fn a_mix_of_a_bumped_and_a_plain_leaf_is_their_mean() {
    let px = plane_pixels();
    let (mut d, mut var) = (0.0, 0.0);
    let seeds = 1..=4u64;
    let n = seeds.clone().count() as f64;
    let mut means = Vec::new();
    for seed in seeds {
        let a = mean_over(&img(bumped(0.8), "pt", 16, seed), &px);
        let b = mean_over(&img(plain(0.4), "pt", 16, 100 + seed), &px);
        let m = mean_over(
            &img(
                json!({"type": "mix", "fac": 0.5, "shaders": [bumped(0.8), plain(0.4)]}),
                "pt",
                16,
                200 + seed,
            ),
            &px,
        );
        means.push((a, b, m));
        d += m - 0.5 * (a + b);
    }
    d /= n;
    for (a, b, m) in &means {
        var += (m - 0.5 * (a + b) - d).powi(2);
    }
    let se = (var / (n - 1.0) / n).sqrt().max(1e-4);
    let (a, b, _) = means[0];
    eprintln!("mix − mean of leaves = {d:.5} (se {se:.5}); bumped {a:.4}, plain {b:.4}");
    assert!(
        d.abs() < 4.0 * se + 2e-3,
        "mix − mean of leaves = {d:.5} (se {se:.5}); bumped {a:.4}, plain {b:.4}"
    );
    // the two leaves differ enough for the check to mean something
    assert!((a - b).abs() > 0.05, "{a} {b}");
}

#[test]
fn two_white_tilted_diffuse_leaves_never_add_energy_and_are_never_black() {
    let px = plane_pixels();
    let mix = json!({"type": "add", "shaders": [tilted(0.5, 50.0), tilted(0.5, -70.0)]});
    let im = img(mix, "pt", 64, 7);
    assert!(im.iter().all(|x| x.is_finite()));
    let vals: Vec<f32> = px.iter().map(|&i| im[4 * i]).collect();
    let mean = vals.iter().map(|&x| x as f64).sum::<f64>() / vals.len() as f64;
    let min = vals.iter().cloned().fold(f32::MAX, f32::min);
    // albedo 0.5 + 0.5 under a sky of 1: at most 1 (1 % noise), lit everywhere
    assert!(mean <= 1.01, "mean {mean} adds energy");
    assert!(min > 0.2, "a black pixel: {min}");
    // the tilts matter: a leaf tilted away from the sky reflects less than a flat white one
    let flat = mean_over(&img(plain(1.0), "pt", 64, 7), &px);
    eprintln!("white tilted leaves: mean {mean:.4}, min {min:.4}, flat white {flat:.4}");
    assert!(mean < flat - 0.005, "tilted {mean} vs flat {flat}");
}

#[test]
fn light_tracing_of_a_mix_of_a_tilted_leaf_with_itself_is_that_leaf() {
    // importance transport through a leaf's frame (lt connects each light-path vertex to
    // the camera: the adjoint eval, then the shading correction about the hit's normal)
    // gives what the material's own normal gives: mix(X, X) = X with the same light paths
    for deg in [30.0, 60.0] {
        let one = render(
            &sky_plane(tilted(0.8, deg)),
            "lt",
            16,
            16,
            16,
            5,
            1,
            json!({}),
        )
        .rgba;
        let two = render(
            &sky_plane(
                json!({"type": "mix", "fac": 0.5, "shaders": [tilted(0.8, deg), tilted(0.8, deg)]}),
            ),
            "lt",
            16,
            16,
            16,
            5,
            1,
            json!({}),
        )
        .rgba;
        let (a, b) = (mean_rgb(&one)[0], mean_rgb(&two)[0]);
        let worst = one
            .iter()
            .zip(&two)
            .map(|(x, y)| (x - y).abs() / x.abs().max(1e-2))
            .fold(0.0f32, f32::max);
        eprintln!("lt, tilt {deg}°: X {a:.5}, mix(X, X) {b:.5}, worst pixel {worst:.2e}");
        // (the leaf's view correction reads the hit's 16-bit direction: ~1e-3 differences)
        assert!(
            worst < 1e-2,
            "tilt {deg}: worst relative difference {worst}"
        );
        assert!((a - b).abs() <= 1e-4 * a, "tilt {deg}: means {a} vs {b}");
    }
}

#[test]
fn a_leaf_reading_geometry_inside_a_mix_sees_it() {
    // (before, the shade point filled Geometry / Object Info only for a material's own
    // program: inside a mix the position was 0 and the plane black)
    let x = json!({"type": "diffuse", "base_color": [0.5, 0.5, 0.5],
        "nodes": [{"type": "geometry"},
            {"type": "vector_math", "operation": "absolute", "inputs": {"vector": [0, "position"]}}],
        "inputs": {"base_color": [1, "vector"]}});
    let one = img(x.clone(), "pt", 4, 2);
    let two = img(
        json!({"type": "mix", "fac": 0.5, "shaders": [x.clone(), x]}),
        "pt",
        4,
        2,
    );
    let (a, b) = (mean_rgb(&one), mean_rgb(&two));
    eprintln!("geometry leaf: alone {a:?}, mix(X, X) {b:?}");
    for c in 0..3 {
        assert!(
            (a[c] - b[c]).abs() <= 1e-4 * a[c].max(1e-3),
            "{a:?} vs {b:?}"
        );
    }
}
