//! Metropolis light transport: the closed-sphere test of pbrt-v4 (radiance 1 everywhere),
//! the normalisation b against the path tracer's image mean, agreement with bdpt per pixel
//! block on the Cornell box, determinism over thread counts, and a black image (no NaN)
//! when no light reaches the camera.

mod common;

use common::*;
use penumbra::scene::Scene;
use serde_json::{Value, json};

/// Inside a closed sphere (radius 1, albedo 0.5) with a point light of intensity π at its
/// centre, every radiance is a·I / (π r² (1 − a)) = 1 (pbrt-v4's MLT test; truncated at
/// max_depth D segments: 1 − 0.5^(D−1)).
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

fn mlt(
    scene: &Scene,
    w: u32,
    mpp: u32,
    seed: u64,
    threads: usize,
    extra: Value,
) -> penumbra::render::RenderOutput {
    let mut settings = json!({"bootstrap": 2000, "chains": 64});
    for (k, v) in extra.as_object().unwrap() {
        settings[k] = v.clone();
    }
    render(scene, "mlt", w, w, mpp, seed + base(), threads, settings)
}

/// Seed offset (`PENUMBRA_SEED_BASE`): the margins below were re-measured over several.
fn base() -> u64 {
    std::env::var("PENUMBRA_SEED_BASE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

fn lum(p: [f64; 3]) -> f64 {
    0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]
}

#[test]
fn closed_sphere_radiance_is_one() {
    let s = closed_sphere();
    for mutation in ["mmlt", "pssmlt"] {
        // the image mean is b: enough bootstrap samples that its error is ~0.5 %
        let boot = if mutation == "mmlt" { 20000 } else { 1000 };
        let set = json!({"mutation": mutation, "max_depth": 12, "bootstrap": boot});
        let out = mlt(&s, 16, 64, 1, 0, set);
        let m = mean_rgb(&out.rgba);
        eprintln!("{mutation}: {m:?} {}", out.report["method_stats"]);
        for c in m {
            assert!((c - 1.0).abs() < 0.025, "{mutation}: mean {m:?}");
        }
    }
}

/// Mean and standard error over seeds of each 4×4 block's channels.
fn block_stats(images: &[Vec<f32>], w: usize) -> Vec<(f64, f64)> {
    let bw = w / 4;
    let mut per: Vec<Vec<f64>> = vec![Vec::new(); 16 * 3];
    for img in images {
        let mut sums = vec![0.0f64; 16 * 3];
        for y in 0..w {
            for x in 0..w {
                let b = (y / bw) * 4 + x / bw;
                for c in 0..3 {
                    sums[b * 3 + c] += img[(y * w + x) * 4 + c] as f64 / (bw * bw) as f64;
                }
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

fn renders(
    scene: &Scene,
    method: &str,
    spp: u32,
    seeds: std::ops::Range<u64>,
    settings: Value,
) -> Vec<Vec<f32>> {
    seeds
        .map(|seed| {
            if method == "mlt" {
                mlt(scene, 16, spp, seed, 0, settings.clone()).rgba
            } else {
                render(
                    scene,
                    method,
                    16,
                    16,
                    spp,
                    seed + base(),
                    0,
                    settings.clone(),
                )
                .rgba
            }
        })
        .collect()
}

#[test]
fn b_agrees_with_the_path_tracer_image_mean() {
    let s = cornell();
    let pt = renders(&s, "pt", 64, 0..6, json!({"max_depth": 8}));
    let means: Vec<f64> = pt.iter().map(|i| lum(mean_rgb(i))).collect();
    let n = means.len() as f64;
    let m = means.iter().sum::<f64>() / n;
    let se_pt = (means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    for mutation in ["mmlt", "pssmlt"] {
        let out = mlt(
            &s,
            16,
            4,
            1,
            0,
            json!({"mutation": mutation, "max_depth": 8, "bootstrap": 4000}),
        );
        let st = &out.report["method_stats"];
        let (b, se) = (
            st["b"].as_f64().unwrap(),
            st["b_std_error"].as_f64().unwrap(),
        );
        let z = (b - m) / (se * se + se_pt * se_pt).sqrt();
        eprintln!("{mutation}: b {b} ± {se}, pt {m} ± {se_pt}, z {z:.2}");
        assert!(
            z.abs() < 3.0,
            "{mutation}: b {b} ± {se} vs pt {m} ± {se_pt}"
        );
        // the image's mean luminance is b by construction
        assert!((lum(mean_rgb(&out.rgba)) / b - 1.0).abs() < 1e-4);
    }
}

/// Per 4×4 block of the luminance: mlt's mean over 12 seeds against bdpt's over 4 (at 256
/// spp) by a z-test with the standard errors measured over the seeds. The seeds' variance
/// has 11 degrees of freedom (heavy tails: a t-statistic of 5 is a 4·10⁻⁴ event), and the
/// blocks share each seed's b; both bounds were measured over 6 seed bases (worst |z| up
/// to 4.2, mean z² up to 1.8; with the chains' random streams correlated, the bug this
/// caught, mean z² was 4–9).
#[test]
fn mean_over_seeds_agrees_with_bdpt_per_block() {
    let s = cornell();
    let lum_img = |v: Vec<Vec<f32>>| -> Vec<Vec<f32>> {
        v.into_iter()
            .map(|i| {
                i.chunks(4)
                    .flat_map(|p| {
                        let l = lum([p[0] as f64, p[1] as f64, p[2] as f64]) as f32;
                        [l, l, l, 1.0]
                    })
                    .collect()
            })
            .collect()
    };
    let bd = block_stats(
        &lum_img(renders(&s, "bdpt", 256, 0..4, json!({"max_depth": 8}))),
        16,
    );
    for mutation in ["mmlt", "pssmlt"] {
        let ml = block_stats(
            &lum_img(renders(
                &s,
                "mlt",
                128,
                0..12,
                json!({"mutation": mutation, "max_depth": 8}),
            )),
            16,
        );
        let z: Vec<f64> = ml
            .iter()
            .zip(&bd)
            .step_by(3)
            .map(|(a, b)| (a.0 - b.0) / (a.1 * a.1 + b.1 * b.1).sqrt())
            .collect();
        let worst = z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
        let mean_z2 = z.iter().map(|z| z * z).sum::<f64>() / z.len() as f64;
        eprintln!("{mutation}: worst |z| {worst:.2}, mean z² {mean_z2:.2} over 16 blocks");
        assert!(worst < 5.0, "{mutation}: worst |z| {worst} ({z:?})");
        assert!(mean_z2 < 3.0, "{mutation}: mean z² {mean_z2} ({z:?})");
    }
}

#[test]
fn same_image_at_any_thread_count() {
    let s = cornell();
    for mutation in ["mmlt", "pssmlt"] {
        let set = json!({"mutation": mutation, "max_depth": 6, "bootstrap": 500, "chains": 37});
        let a = mlt(&s, 12, 8, 5, 1, set.clone()).rgba;
        let b = mlt(&s, 12, 8, 5, 3, set.clone()).rgba;
        assert_eq!(a, b, "{mutation}");
        let c = mlt(&s, 12, 8, 6, 2, set).rgba;
        assert_ne!(a, c, "{mutation}: the seed changes the image");
    }
}

#[test]
fn no_nan_when_nothing_reaches_the_camera() {
    // the point light outside the closed sphere: every contribution is 0, b = 0
    let mut s = closed_sphere();
    s.add_light(
        "outside",
        &json!({"type": "point", "position": [3.0, 0.0, 0.0], "intensity": [5.0, 5.0, 5.0]}),
    )
    .unwrap();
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
    for mutation in ["mmlt", "pssmlt"] {
        let out = mlt(
            &dark,
            8,
            4,
            1,
            0,
            json!({"mutation": mutation, "max_depth": 4, "bootstrap": 200}),
        );
        assert!(out.rgba.iter().all(|v| v.is_finite()), "{mutation}");
        assert!(out.rgba.chunks(4).all(|p| p[..3] == [0.0; 3]), "{mutation}");
        assert_eq!(out.report["method_stats"]["b"], 0.0);
        // mostly-zero contributions (one light blocked, one lighting): finite, positive
        let out = mlt(
            &s,
            8,
            4,
            1,
            0,
            json!({"mutation": mutation, "max_depth": 4, "bootstrap": 200}),
        );
        assert!(out.rgba.iter().all(|v| v.is_finite()), "{mutation}");
        assert!(lum(mean_rgb(&out.rgba)) > 0.0);
    }
}
