//! Veach's path-space mutations (`mlt` with `mutation=veach`): the densities a path's
//! vertices give each strategy against the walks' own (connect's unweighted contribution),
//! detailed balance of every mutation type on proposed pairs, the large step's density
//! against b, pbrt-v4's closed sphere, agreement with bdpt per block on the Cornell box,
//! determinism over thread counts and no NaN when nothing reaches the camera.

mod common;

use common::*;
use penumbra::integrators::mlt::veach::check;
use penumbra::scene::Scene;
use serde_json::{Value, json};

fn base() -> u64 {
    std::env::var("PENUMBRA_SEED_BASE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

fn lum(p: [f64; 3]) -> f64 {
    0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]
}

/// The Cornell box with a glass tall block and a mirror short block: specular chains for
/// the perturbations.
fn specular_cornell() -> Scene {
    cornell_with(
        &[
            ("glass", json!({"type": "dielectric", "ior": 1.5})),
            (
                "mirror",
                json!({"type": "conductor", "roughness": 0.0, "base_color": [0.9, 0.9, 0.9]}),
            ),
        ],
        5,
        4,
    )
}

fn closed_sphere() -> Scene {
    let mut s = Scene::new();
    s.add_material(
        "shell",
        &json!({"type": "diffuse", "base_color": [0.5, 0.5, 0.5]}),
    )
    .unwrap();
    let m = s.add_mesh(uv_sphere("shell", 1.0, 64, 32, true));
    s.add_instance(m, glam::DMat4::IDENTITY, "shell").unwrap();
    let pi = std::f64::consts::PI;
    s.add_light(
        "centre",
        &json!({"type": "point", "position": [0.0, 0.0, 0.0], "intensity": [pi, pi, pi]}),
    )
    .unwrap();
    s.set_camera(&look_at([0.0, 0.0, 0.0], [1.0, 0.2, 0.1], 70.0))
        .unwrap();
    s
}

fn veach(
    scene: &Scene,
    w: u32,
    mpp: u32,
    seed: u64,
    threads: usize,
    extra: Value,
) -> penumbra::render::RenderOutput {
    let mut settings = json!({"mutation": "veach", "bootstrap": 2000, "chains": 64});
    for (k, v) in extra.as_object().unwrap() {
        settings[k] = v.clone();
    }
    render(scene, "mlt", w, w, mpp, seed + base(), threads, settings)
}

#[test]
fn path_densities_give_the_walks_unweighted_contributions() {
    for (name, s) in [
        ("cornell", cornell()),
        ("specular", specular_cornell()),
        ("sphere", closed_sphere()),
    ] {
        let (n, worst, mean) = check::strategy_densities(&s, 16, 6, 300, 7 + base());
        eprintln!("{name}: {n} paths, relative difference worst {worst:.2e}, mean {mean:.2e}");
        assert!(n >= 100, "{name}: only {n} paths");
        // single precision through glass (directions recomputed from positions): measured
        // over 6 seed bases worst 7e-3, mean 5e-5 on the specular box, 1e-6 / 2e-7 elsewhere
        // (before the refraction Jacobian in the light-side densities: worst 0.48)
        assert!(
            worst < 2e-2,
            "{name}: f / p_st differs from connect by {worst}"
        );
        assert!(
            mean < 2e-4,
            "{name}: f / p_st differs from connect by {mean} on average"
        );
    }
}

#[test]
fn detailed_balance_of_every_mutation() {
    for (name, s) in [("cornell", cornell()), ("specular", specular_cornell())] {
        for b in check::detailed_balance(&s, 16, 6, 300, 3 + base()) {
            eprintln!("{name}: {b:?}");
            assert!(b.max_rel_error < 1e-9, "{name}: {b:?}");
            // a perturbation or a large step can always be undone
            if b.kind != "bidirectional" {
                assert_eq!(
                    b.no_reverse, 0,
                    "{name}: a proposal without its reverse: {b:?}"
                );
            }
            // every mutation type is exercised on the specular box
            if name == "specular" {
                assert!(b.pairs >= 5, "{name}: {b:?}");
            }
        }
    }
}

#[test]
fn large_step_density_gives_b() {
    // E[f / T] over fresh paths is b = ∫ f: the large step's density against the
    // multiplexed bootstrap's b
    let s = cornell();
    let (m, se) = check::large_step_b(&s, 16, 6, 40000, 11 + base());
    let out = veach(&s, 16, 1, 1, 0, json!({"max_depth": 6, "bootstrap": 20000}));
    let st = &out.report["method_stats"];
    let (b, b_se) = (
        st["b"].as_f64().unwrap(),
        st["b_std_error"].as_f64().unwrap(),
    );
    let z = (m - b) / (se * se + b_se * b_se).sqrt();
    eprintln!("large steps {m} ± {se}, bootstrap b {b} ± {b_se}, z {z:.2}");
    assert!(z.abs() < 3.5, "large steps {m} ± {se} vs b {b} ± {b_se}");
}

#[test]
fn veach_closed_sphere_radiance_is_one() {
    let s = closed_sphere();
    // many short chains: a chain's states are correlated, few long ones leave blotches
    let set = json!({"max_depth": 12, "bootstrap": 20000, "chains": 1024});
    let out = veach(&s, 16, 64, 1, 0, set);
    let m = mean_rgb(&out.rgba);
    eprintln!("veach: {m:?} {}", out.report["method_stats"]);
    for c in m {
        assert!((c - 1.0).abs() < 0.025, "veach: mean {m:?}");
    }
    // the mean is b by construction; the blocks show that the chains spread it right
    let worst = block_stats(std::slice::from_ref(&out.rgba), 16)
        .iter()
        .fold(0.0f64, |w, b| w.max((b.0 - 1.0).abs()));
    eprintln!("veach: worst 4×4 block off by {worst:.3}");
    assert!(worst < BLOCK_BOUND, "veach: a 4×4 block off by {worst}");
}

/// Closed sphere, 16², 64 mutations per pixel over 1024 chains: the worst 4×4 block's
/// deviation from 1 measured 0.19–0.35 over seed bases 0–500 (the counting noise of
/// correlated chains, ~12 % per block); a spatial error (a block at 0 or 2) fails it.
const BLOCK_BOUND: f64 = 0.5;

/// Mean and standard error over the images of each 4×4 block's luminance.
fn block_stats(images: &[Vec<f32>], w: usize) -> Vec<(f64, f64)> {
    let bw = w / 4;
    let mut per: Vec<Vec<f64>> = vec![Vec::new(); 16];
    for img in images {
        let mut sums = [0.0f64; 16];
        for y in 0..w {
            for x in 0..w {
                let p = &img[(y * w + x) * 4..][..3];
                let l = lum([p[0] as f64, p[1] as f64, p[2] as f64]);
                sums[(y / bw) * 4 + x / bw] += l / (bw * bw) as f64;
            }
        }
        for (k, v) in sums.into_iter().enumerate() {
            per[k].push(v);
        }
    }
    per.iter()
        .map(|v| {
            let n = v.len() as f64;
            let m = v.iter().sum::<f64>() / n;
            let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
            (m, (var / n).sqrt())
        })
        .collect()
}

/// Per 4×4 block of the luminance: veach's mean over 12 seeds against bdpt's over 4 (256
/// spp), z-tests with the standard errors measured over the seeds (bounds as the mmlt test's,
/// re-measured over several seed bases: see the notes).
#[test]
fn veach_mean_over_seeds_agrees_with_bdpt_per_block() {
    for (name, s) in [("cornell", cornell()), ("specular", specular_cornell())] {
        let bd: Vec<Vec<f32>> = (0..4)
            .map(|seed| {
                render(
                    &s,
                    "bdpt",
                    16,
                    16,
                    256,
                    seed + base(),
                    0,
                    json!({"max_depth": 8}),
                )
                .rgba
            })
            .collect();
        let bd = block_stats(&bd, 16);
        let ml: Vec<Vec<f32>> = (0..12)
            .map(|seed| veach(&s, 16, 128, seed, 0, json!({"max_depth": 8})).rgba)
            .collect();
        let ml = block_stats(&ml, 16);
        let z: Vec<f64> = ml
            .iter()
            .zip(&bd)
            .map(|(a, b)| (a.0 - b.0) / (a.1 * a.1 + b.1 * b.1).sqrt())
            .collect();
        let worst = z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
        let mean_z2 = z.iter().map(|z| z * z).sum::<f64>() / z.len() as f64;
        eprintln!("{name}: worst |z| {worst:.2}, mean z² {mean_z2:.2} over 16 blocks");
        assert!(worst < 5.0, "{name}: worst |z| {worst} ({z:?})");
        assert!(mean_z2 < 3.0, "{name}: mean z² {mean_z2} ({z:?})");
    }
}

#[test]
fn veach_same_image_at_any_thread_count() {
    let s = specular_cornell();
    let set = json!({"max_depth": 6, "bootstrap": 500, "chains": 37});
    let a = veach(&s, 12, 8, 5, 1, set.clone());
    let b = veach(&s, 12, 8, 5, 3, set.clone());
    assert_eq!(a.rgba, b.rgba);
    assert_eq!(
        a.report["method_stats"]["acceptance"],
        b.report["method_stats"]["acceptance"]
    );
    let c = veach(&s, 12, 8, 6, 2, set);
    assert_ne!(a.rgba, c.rgba, "the seed changes the image");
    // every mutation type was proposed and reported
    let a = veach(&s, 16, 64, 5, 0, json!({"max_depth": 6, "bootstrap": 500}));
    let st = &a.report["method_stats"];
    let acc = &st["acceptance"];
    eprintln!("{acc}");
    // the large steps refine b: its standard error falls below the bootstrap's
    let (se, se0) = (
        st["b_std_error"].as_f64().unwrap(),
        st["b_bootstrap_std_error"].as_f64().unwrap(),
    );
    eprintln!(
        "b {} ± {se}, bootstrap {} ± {se0}",
        st["b"], st["b_bootstrap"]
    );
    assert!(se < se0, "b ± {se}, bootstrap ± {se0}");
    for k in [
        "large_step",
        "bidirectional",
        "lens",
        "caustic",
        "multi_chain",
    ] {
        assert!(acc["proposed"][k].as_u64().unwrap() > 0, "{k}: {acc}");
        let r = acc[k].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&r), "{k}: {acc}");
    }
}

#[test]
fn veach_no_nan_when_nothing_reaches_the_camera() {
    let mut dark = Scene::new();
    dark.add_material("shell", &json!({"base_color": [0.5, 0.5, 0.5]}))
        .unwrap();
    let m = dark.add_mesh(uv_sphere("shell", 1.0, 16, 8, true));
    dark.add_instance(m, glam::DMat4::IDENTITY, "shell")
        .unwrap();
    dark.add_light(
        "outside",
        &json!({"type": "point", "position": [3.0, 0.0, 0.0], "intensity": [5.0, 5.0, 5.0]}),
    )
    .unwrap();
    dark.set_camera(&look_at([0.0, 0.0, 0.0], [1.0, 0.2, 0.1], 70.0))
        .unwrap();
    let out = veach(&dark, 8, 4, 1, 0, json!({"max_depth": 4, "bootstrap": 200}));
    assert!(out.rgba.iter().all(|v| v.is_finite()));
    assert!(out.rgba.chunks(4).all(|p| p[..3] == [0.0; 3]));
    assert_eq!(out.report["method_stats"]["b"], 0.0);
    // mostly-zero contributions (a second light blocked): finite and positive
    let mut s = closed_sphere();
    s.add_light(
        "outside",
        &json!({"type": "point", "position": [3.0, 0.0, 0.0], "intensity": [5.0, 5.0, 5.0]}),
    )
    .unwrap();
    let out = veach(&s, 8, 4, 1, 0, json!({"max_depth": 4, "bootstrap": 200}));
    assert!(out.rgba.iter().all(|v| v.is_finite()));
    assert!(lum(mean_rgb(&out.rgba)) > 0.0);
}

#[test]
fn veach_refuses_what_is_not_built() {
    let opts = penumbra::render::RenderOptions {
        method: "mlt".into(),
        spp: Some(1),
        width: 4,
        height: 4,
        settings: json!({"mutation": "veach"}).as_object().cloned().unwrap(),
        light_passes: true,
        ..Default::default()
    };
    let Err(e) = penumbra::render::render(&cornell(), &opts, &mut |_| true) else {
        panic!("veach rendered light passes");
    };
    assert!(e.to_string().contains("not built yet"), "{e}");
    let zero = json!({"mutation": "veach", "veach_large_step": 0.0, "veach_bidirectional": 0.0,
                      "veach_lens": 0.0, "veach_caustic": 0.0, "veach_multi_chain": 0.0});
    let opts = penumbra::render::RenderOptions {
        settings: zero.as_object().cloned().unwrap(),
        light_passes: false,
        ..opts
    };
    assert!(penumbra::render::render(&cornell(), &opts, &mut |_| true).is_err());
}
