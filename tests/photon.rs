//! The photon-mapping family: kd-tree queries against brute force, photon
//! energy per light type against the analytic power, the white furnace,
//! determinism across thread counts, settings validation.

mod common;

use common::*;
use glam::{DMat4, Vec3};
use penumbra::photon_map::{Found, KdTree, Keep, PhotonBatch, TraceOptions, trace_photons};
use penumbra::sampling::sampler::SamplerKind;
use penumbra::scene::Scene;
use penumbra::world::RenderScene;
use serde_json::json;

/// A tiny deterministic generator for the point sets.
struct Lcg(u64);
impl Lcg {
    fn f(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }
    fn v(&mut self) -> Vec3 {
        Vec3::new(self.f(), self.f(), self.f())
    }
}

fn point_sets() -> Vec<Vec<Vec3>> {
    let mut r = Lcg(7);
    let uniform: Vec<Vec3> = (0..20000).map(|_| r.v()).collect();
    // clustered on a plane, with exact duplicates
    let mut plane: Vec<Vec3> = (0..10000)
        .map(|_| {
            let v = r.v();
            Vec3::new(v.x * 0.1, v.y, 0.5)
        })
        .collect();
    plane.extend_from_within(..500);
    vec![uniform, plane, vec![Vec3::ONE], Vec::new()]
}

#[test]
fn kdtree_matches_brute_force() {
    let mut r = Lcg(11);
    for pts in point_sets() {
        let tree = KdTree::build(pts.clone());
        assert_eq!(tree.len(), pts.len());
        let items = tree.items().to_vec();
        let mut out = Vec::new();
        for _ in 0..200 {
            let q = r.v() * 1.2 - Vec3::splat(0.1);
            let brute: Vec<Found> = {
                let mut v: Vec<Found> = items
                    .iter()
                    .enumerate()
                    .map(|(i, p)| Found {
                        d2: (*p - q).length_squared(),
                        index: i as u32,
                    })
                    .collect();
                v.sort_unstable();
                v
            };
            for k in [1usize, 7, 50] {
                tree.knn(q, k, f32::INFINITY, &mut out);
                assert_eq!(out, brute[..k.min(brute.len())], "knn k={k} at {q}");
                // with a radius limit
                let rr = 0.05;
                tree.knn(q, k, rr, &mut out);
                let want: Vec<Found> = brute
                    .iter()
                    .filter(|f| f.d2 <= rr * rr)
                    .take(k)
                    .copied()
                    .collect();
                assert_eq!(out, want, "knn k={k} r={rr}");
                // radius searches from a hint give the same set, whatever the hint
                for h in [0.0f32, 1e-4, 0.03, 2.0] {
                    let mut hint = h;
                    tree.knn_hinted(q, k, f32::INFINITY, &mut out, &mut hint);
                    assert_eq!(
                        out,
                        brute[..k.min(brute.len())],
                        "knn_hinted k={k} hint {h}"
                    );
                    let mut hint = h;
                    tree.knn_hinted(q, k, rr, &mut out, &mut hint);
                    assert_eq!(out, want, "knn_hinted k={k} r={rr} hint {h}");
                }
            }
            for rr in [0.0f32, 0.02, 0.1, 0.3] {
                let got = tree.within_sorted(q, rr);
                let want: Vec<Found> = brute.iter().filter(|f| f.d2 <= rr * rr).copied().collect();
                assert_eq!(got, want, "radius {rr}");
            }
        }
    }
}

/// A black (absorbing) inward sphere of radius 2 around the origin.
fn black_box() -> Scene {
    let mut s = Scene::new();
    s.add_material("black", &json!({"base_color": [0.0, 0.0, 0.0]}))
        .unwrap();
    let m = s.add_mesh(uv_sphere("shell", 2.0, 48, 24, true));
    s.add_instance(m, DMat4::IDENTITY, "shell").unwrap();
    s.set_camera(&look_at([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 60.0))
        .unwrap();
    s
}

/// A black square of side 1 in the plane z = 0 (both faces absorb).
fn black_square() -> Scene {
    let mut s = Scene::new();
    s.add_material("black", &json!({"base_color": [0.0, 0.0, 0.0]}))
        .unwrap();
    let m = s.add_mesh(quad("square", 0.5));
    s.add_instance(m, DMat4::IDENTITY, "square").unwrap();
    s.set_camera(&look_at([0.0, -3.0, 1.0], [0.0, 0.0, 0.0], 60.0))
        .unwrap();
    s
}

fn trace(scene: &Scene, n: u64, keep: Keep, seed: u64, sampler: SamplerKind) -> PhotonBatch {
    let rs = RenderScene::build(scene, 16, 16);
    let opts = TraceOptions {
        sampler,
        seed,
        max_bounces: -1,
        stream: 0,
        history: false,
    };
    trace_photons(&rs, 0, n, keep, &opts)
}

/// Absorbed flux per channel and its standard error (photon values are
/// i.i.d. with the independent sampler).
fn absorbed(b: &PhotonBatch) -> ([f64; 3], [f64; 3]) {
    let n = b.emitted as f64;
    let (mut s, mut s2) = ([0.0f64; 3], [0.0f64; 3]);
    for p in &b.photons {
        for c in 0..3 {
            let x = p.power[c] as f64;
            s[c] += x;
            s2[c] += x * x;
        }
    }
    let mean = s.map(|x| x / n);
    let mut se = [0.0; 3];
    for c in 0..3 {
        se[c] = ((s2[c] / n - mean[c] * mean[c]).max(0.0) / n).sqrt();
    }
    (mean, se)
}

#[test]
fn photon_energy_matches_light_power() {
    use std::f64::consts::PI;
    let n = 200_000u64;
    let rot = |m: DMat4| m.transpose().to_cols_array_2d();
    // (name, scene, analytic power per channel)
    let mut cases: Vec<(&str, Scene, [f64; 3])> = Vec::new();
    let i = [1.0, 2.0, 3.0];
    let mut s = black_box();
    s.add_light(
        "l",
        &json!({"type": "point", "position": [0.3, 0.1, -0.2], "intensity": i}),
    )
    .unwrap();
    cases.push(("point", s, i.map(|x| 4.0 * PI * x)));
    let mut s = black_box();
    s.add_light(
        "l",
        &json!({"type": "sphere", "position": [0.0, 0.2, 0.0], "radius": 0.3, "radiance": i}),
    )
    .unwrap();
    cases.push(("sphere", s, i.map(|x| 4.0 * PI * PI * 0.09 * x)));
    let mut s = black_box();
    let t = rot(DMat4::from_rotation_x(0.4) * DMat4::from_translation([0.0, 0.0, 0.5].into()));
    s.add_light(
        "l",
        &json!({"type": "rect", "transform": t, "width": 0.5, "height": 0.8, "radiance": i}),
    )
    .unwrap();
    cases.push(("rect", s, i.map(|x| PI * 0.4 * x)));
    let mut s = black_box();
    s.add_light(
        "l",
        &json!({"type": "disk", "transform": t, "radius": 0.3, "radiance": i, "two_sided": true}),
    )
    .unwrap();
    cases.push(("disk two-sided", s, i.map(|x| 2.0 * PI * PI * 0.09 * x)));
    let mut s = black_box();
    s.add_light(
        "l",
        &json!({"type": "spot", "transform": t, "intensity": i, "cone_angle": 30.0, "blend": 0.0}),
    )
    .unwrap();
    cases.push((
        "spot",
        s,
        i.map(|x| 2.0 * PI * (1.0 - (30.0f64).to_radians().cos()) * x),
    ));
    // an emissive mesh: a 1 x 1 quad emitting upward
    let mut s = black_box();
    let e = s
        .add_material(
            "lamp",
            &json!({"base_color": [0.0, 0.0, 0.0], "emission": i}),
        )
        .unwrap();
    let mut q = quad("lamp", 0.5);
    q.material_ids = vec![e as u32; 2];
    let m = s.add_mesh(q);
    s.add_instance(m, DMat4::IDENTITY, "lamp").unwrap();
    cases.push(("emissive mesh", s, i.map(|x| PI * x)));
    // lights at infinity onto a black unit square: a sun at 30° from the
    // normal gives E cos θ, a uniform environment π L on each face
    let mut s = black_square();
    let d = [0.5f64, 0.0, -(3.0f64).sqrt() / 2.0];
    s.add_light(
        "sun",
        &json!({"type": "distant", "direction": d, "irradiance": i}),
    )
    .unwrap();
    cases.push(("distant", s, i.map(|x| x * (3.0f64).sqrt() / 2.0)));
    let mut s = black_square();
    s.add_light(
        "sun",
        &json!({"type": "distant", "direction": d, "irradiance": i, "angle": 10.0}),
    )
    .unwrap();
    // a disc of angular radius 5°: irradiance E at normal incidence, mean cos over the disc
    let half = 5.0f64.to_radians();
    let mean_cos = (3.0f64).sqrt() / 2.0 * (1.0 + half.cos()) / 2.0;
    cases.push(("sun disc", s, i.map(|x| x * mean_cos)));
    let mut s = black_square();
    s.set_environment(&json!({"color": i})).unwrap();
    cases.push(("environment", s, i.map(|x| 2.0 * PI * x)));
    for (name, scene, want) in &cases {
        let b = trace(scene, n, Keep::All, 1, SamplerKind::Independent);
        let (got, se) = absorbed(&b);
        eprintln!("{name}: absorbed {got:?} ± {se:?}, analytic {want:?}");
        for c in 0..3 {
            let tol = 3.0 * se[c] + 1e-4 * want[c];
            assert!(
                (got[c] - want[c]).abs() <= tol,
                "{name} channel {c}: {} vs {} (3σ = {})",
                got[c],
                want[c],
                3.0 * se[c]
            );
        }
        // Sobol photons: the same flux, and every photon is a first hit
        let bs = trace(scene, n, Keep::All, 1, SamplerKind::Sobol);
        let (gs, _) = absorbed(&bs);
        assert!(bs.photons.iter().all(|p| p.bounces == 0));
        for c in 0..3 {
            assert!(
                (gs[c] - want[c]).abs() <= 3.0 * se[c] + 1e-4 * want[c],
                "{name} sobol: {gs:?}"
            );
        }
    }
}

/// Inside the white furnace (albedo 0.8, emission 0.5) every pixel is 2.5.
#[test]
fn white_furnace() {
    let scene = furnace(0.8, 0.5);
    for (method, settings, tol) in [
        ("sppm", json!({"photons_per_pass": 20000}), 0.02),
        (
            "ppm",
            json!({"photons_per_pass": 20000, "eye_samples": 1}),
            0.02,
        ),
        // scene-relative initial radius (5 % of the bounding sphere)
        (
            "sppm",
            json!({"photons_per_pass": 20000, "initial_radius": 0.05}),
            0.02,
        ),
        ("pm", json!({"photons": 50000, "gather_rays": 4}), 0.02),
        (
            "pm",
            json!({"photons": 50000, "show_global_map": true}),
            0.02,
        ),
    ] {
        let out = render(&scene, method, 16, 16, 16, 1, 0, settings.clone());
        let m = mean_rgb(&out.rgba);
        eprintln!("furnace {method} {settings}: {m:?}");
        for c in m {
            assert!((c / 2.5 - 1.0).abs() < tol, "{method} {settings}: {m:?}");
        }
        assert_eq!(out.report["bad_samples"], 0);
    }
}

/// A diffuse floor, a glass ball, a point light: caustics for every map.
fn glass_ball() -> Scene {
    let mut s = Scene::new();
    s.add_material("floor", &json!({"base_color": [0.7, 0.7, 0.7]}))
        .unwrap();
    s.add_material("glass", &json!({"type": "dielectric", "ior": 1.5}))
        .unwrap();
    let mut f = quad("floor", 3.0);
    f.material_ids = vec![0; 2];
    let id = s.add_mesh(f);
    s.add_instance(id, DMat4::IDENTITY, "floor").unwrap();
    let mut b = uv_sphere("ball", 0.5, 48, 24, false);
    b.material_ids = vec![1; b.indices.len()];
    let id = s.add_mesh(b);
    s.add_instance(id, translate([0.0, 0.0, 0.5]), "ball")
        .unwrap();
    s.add_light(
        "key",
        &json!({"type": "point", "position": [-1.0, -0.3, 2.2], "intensity": [15.0, 15.0, 15.0]}),
    )
    .unwrap();
    s.set_camera(&look_at([0.4, -2.5, 2.0], [0.0, 0.0, 0.3], 45.0))
        .unwrap();
    s
}

#[test]
fn deterministic_finite_and_crop_consistent() {
    let scene = glass_ball();
    for (method, settings) in [
        ("sppm", json!({"photons_per_pass": 5000})),
        ("ppm", json!({"photons_per_pass": 5000, "eye_samples": 2})),
        (
            "pm",
            json!({"photons": 20000, "caustic_photons": 20000, "gather_rays": 2}),
        ),
    ] {
        let a = render(&scene, method, 24, 24, 4, 5, 1, settings.clone());
        let b = render(&scene, method, 24, 24, 4, 5, 2, settings.clone());
        assert_eq!(a.rgba, b.rgba, "{method}: 1 vs 2 threads");
        assert!(a.rgba.iter().all(|v| v.is_finite()), "{method}");
        assert_eq!(a.report["bad_samples"], 0, "{method}");
        assert!(mean_rgb(&a.rgba)[0] > 0.01, "{method}: black");
        // a crop is the crop of the full render
        let opts = penumbra::render::RenderOptions {
            method: method.into(),
            spp: Some(4),
            width: 24,
            height: 24,
            seed: 5,
            crop: Some(penumbra::film::Rect {
                x: 5,
                y: 7,
                w: 10,
                h: 9,
            }),
            settings: settings.as_object().cloned().unwrap(),
            ..Default::default()
        };
        let c = penumbra::render::render(&scene, &opts, &mut |_| true).unwrap();
        for y in 0..9 {
            for x in 0..10 {
                let i = 4 * (y * 10 + x);
                let j = 4 * ((y + 7) * 24 + x + 5);
                assert_eq!(
                    c.rgba[i..i + 4],
                    a.rgba[j..j + 4],
                    "{method}: crop pixel {x},{y}"
                );
            }
        }
    }
}

#[test]
fn settings_are_validated() {
    let scene = glass_ball();
    for (method, settings, word) in [
        ("pm", json!({"kernel": 3}), "kernel"),
        ("sppm", json!({"alpha": 0.0}), "alpha"),
        ("ppm", json!({"eye_samples": 0}), "eye_samples"),
        ("pm", json!({"bogus": 1}), "bogus"),
    ] {
        let opts = penumbra::render::RenderOptions {
            method: method.into(),
            spp: Some(1),
            width: 8,
            height: 8,
            settings: settings.as_object().cloned().unwrap(),
            ..Default::default()
        };
        match penumbra::render::render(&scene, &opts, &mut |_| true) {
            Err(penumbra::Error::Invalid(m)) => assert!(m.contains(word), "{m}"),
            Err(e) => panic!("{method} {settings}: {e:?}"),
            Ok(_) => panic!("{method} {settings}: accepted"),
        }
    }
}

/// `pm`'s `kernel` is a choice: listed by name, set by name or (backward
/// compatibility) by its old index, anything else refused with the names.
#[test]
fn kernel_is_a_choice() {
    use penumbra::integrators::photon::pm::PmParams;
    use penumbra::photon_map::Kernel;
    let methods = penumbra::render::methods();
    let pm = methods
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["id"] == "pm")
        .unwrap();
    let spec = pm["params"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "kernel")
        .unwrap();
    assert_eq!(spec["type"], "choice");
    assert_eq!(spec["default"], "epanechnikov");
    assert_eq!(spec["choices"], json!(["box", "cone", "epanechnikov"]));
    let parse = |v: serde_json::Value| {
        PmParams::from_settings("pm", json!({ "kernel": v }).as_object().unwrap())
    };
    assert_eq!(PmParams::default().kernel, Kernel::Epanechnikov);
    assert_eq!(parse(json!("cone")).unwrap().kernel, Kernel::Cone);
    assert_eq!(parse(json!("box")).unwrap().kernel, Kernel::Box);
    for (i, k) in [Kernel::Box, Kernel::Cone, Kernel::Epanechnikov]
        .into_iter()
        .enumerate()
    {
        assert_eq!(parse(json!(i)).unwrap().kernel, k);
    }
    assert_eq!(parse(json!("cone")).unwrap().to_json()["kernel"], "cone");
    for bad in [json!("gaussian"), json!(3), json!("Cone")] {
        let e = parse(bad.clone()).unwrap_err().to_string();
        assert!(
            e.contains("pm")
                && e.contains("'kernel'")
                && e.contains(&bad.to_string())
                && e.contains("box, cone, epanechnikov"),
            "{e}"
        );
    }
    // the name and the old index render the same image
    let scene = glass_ball();
    let render = |k: serde_json::Value| {
        let opts = penumbra::render::RenderOptions {
            method: "pm".into(),
            spp: Some(1),
            width: 8,
            height: 8,
            settings:
                json!({"kernel": k, "photons": 2000, "caustic_photons": 2000, "gather_rays": 2})
                    .as_object()
                    .cloned()
                    .unwrap(),
            ..Default::default()
        };
        penumbra::render::render(&scene, &opts, &mut |_| true).unwrap()
    };
    let (a, b) = (render(json!("cone")), render(json!(1)));
    assert_eq!(a.rgba, b.rgba);
}
