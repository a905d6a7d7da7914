//! Metropolis photon tracing for `sppm` (`photon_sampler = metropolis`): the same image at any
//! thread count, a black image (no NaN) when no photon reaches the visible points, the
//! mutation size adapting toward the acceptance 0.234, and the mean of the image equal to
//! uniform photon tracing's on a scene where little light reaches what the camera sees.
//! (The pool and bathroom scenes: tests/python/test_photon_metropolis.py.)

mod common;

use common::*;
use penumbra::scene::Scene;
use serde_json::{Value, json};

/// Seed offset (`PENUMBRA_SEED_BASE`): the margins below were re-measured over several.
fn base() -> u64 {
    std::env::var("PENUMBRA_SEED_BASE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

fn sppm(
    scene: &Scene,
    w: u32,
    passes: u32,
    seed: u64,
    threads: usize,
    extra: Value,
) -> penumbra::render::RenderOutput {
    let mut settings =
        json!({"photon_sampler": "metropolis", "photons_per_pass": 4000, "chains": 16});
    for (k, v) in extra.as_object().unwrap() {
        settings[k] = v.clone();
    }
    render(
        scene,
        "sppm",
        w,
        w,
        passes,
        seed + base(),
        threads,
        settings,
    )
}

/// The Cornell box seen through a 4° telephoto: the camera sees a small patch of the floor
/// and the short box, which few photon paths reach.
fn narrow_cornell() -> Scene {
    let mut s = cornell();
    s.set_camera(&look_at([0.5, -1.3, 0.5], [0.62, 0.3, 0.1], 4.0))
        .unwrap();
    s
}

fn lum(p: &[f32]) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

#[test]
fn same_image_at_any_thread_count() {
    let s = narrow_cornell();
    let a = sppm(&s, 12, 3, 5, 1, json!({"chains": 7}));
    let b = sppm(&s, 12, 3, 5, 3, json!({"chains": 7}));
    assert_eq!(a.rgba, b.rgba);
    assert_eq!(
        a.report["method_stats"]["metropolis"],
        b.report["method_stats"]["metropolis"]
    );
    let c = sppm(&s, 12, 3, 6, 2, json!({"chains": 7}));
    assert_ne!(a.rgba, c.rgba, "the seed changes the image");
}

#[test]
fn black_not_nan_when_no_photon_reaches_the_visible_points() {
    // the camera inside a closed sphere, the only light outside it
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
    let out = sppm(&dark, 8, 3, 1, 0, json!({}));
    assert!(out.rgba.iter().all(|v| v.is_finite()));
    assert!(out.rgba.chunks(4).all(|p| p[..3] == [0.0; 3]));
    let m = &out.report["method_stats"]["metropolis"];
    assert_eq!(m["visible_fraction"], 0.0, "{m}");
    assert_eq!(m["metropolis_photons"], 0, "{m}");
    assert_eq!(out.report["bad_samples"], 0);
}

#[test]
fn acceptance_converges_near_0234() {
    let out = sppm(
        &narrow_cornell(),
        16,
        6,
        3,
        0,
        json!({"photons_per_pass": 40000, "chains": 4}),
    );
    let m = &out.report["method_stats"]["metropolis"];
    let a = m["acceptance_last_pass"].as_f64().unwrap();
    let v = m["visible_fraction"].as_f64().unwrap();
    println!("narrow Cornell: {m}");
    assert!(v > 0.0 && v < 0.2, "{m}");
    assert!((0.15..=0.35).contains(&a), "{m}");
    assert!(out.rgba.iter().all(|v| v.is_finite()));
}

/// Mean and standard error over seeds of the image's mean luminance.
fn image_means(s: &Scene, sampler: &str, seeds: u64, extra: &Value) -> (f64, f64) {
    let mut set = extra.clone();
    set["photon_sampler"] = json!(sampler);
    let v: Vec<f64> = (0..seeds)
        .map(|k| {
            let out = sppm(s, 16, 4, 100 + k, 0, set.clone());
            assert!(out.rgba.iter().all(|v| v.is_finite()));
            let px = out.rgba.chunks(4).map(lum).sum::<f64>();
            px / (out.rgba.len() / 4) as f64
        })
        .collect();
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

#[test]
fn mean_equals_uniform_photon_tracing() {
    // α = 1 keeps every radius: both samplers then estimate the same blurred image, and
    // any difference in the means is the sampler's
    let s = narrow_cornell();
    let extra = json!({"alpha": 1.0, "photons_per_pass": 4000});
    let (mu, su) = image_means(&s, "uniform", 12, &extra);
    let (mm, sm) = image_means(&s, "metropolis", 12, &extra);
    let z = (mm - mu) / (su * su + sm * sm).sqrt();
    println!(
        "narrow Cornell mean: uniform {mu:.5} ± {su:.5}, metropolis {mm:.5} ± {sm:.5}, z {z:.2}"
    );
    assert!(z.abs() < 3.5, "z {z}");
}
