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

/// A pass cut after `j` iterations keeps them: it equals a full pass of `j` iterations
/// (the same photons and powers, `emitted` = j), so a cut pass is normalised by what it did.
#[test]
fn a_cut_pass_equals_a_shorter_pass() {
    use glam::Vec3;
    use penumbra::bsdf::Bsdf;
    use penumbra::integrators::photon::metropolis::MetropolisPhotons;
    use penumbra::integrators::photon::metropolis::visibility::{VisPoint, VisiblePoints};
    use penumbra::photon_map::estimate::SurfacePoint;
    use penumbra::photon_map::trace::TraceOptions;
    use penumbra::scene::RayKind;
    use std::sync::atomic::{AtomicU32, Ordering};
    let scene = cornell();
    let rs = penumbra::world::RenderScene::build(&scene, 16, 16);
    // a visible point on the floor straight below the camera's view of the box's middle
    let target = Vec3::new(0.5, 0.5, 0.0) - rs.camera.origin.as_vec3();
    let hit = rs
        .intersect(
            Vec3::ZERO,
            target.normalize(),
            f32::INFINITY,
            RayKind::Camera,
        )
        .expect("the floor");
    let bsdf = Bsdf::Lambert {
        albedo: penumbra::Rgb::splat(0.5),
    };
    let vis = VisiblePoints::new(vec![VisPoint {
        x: SurfacePoint {
            p: hit.p,
            ng: hit.ng,
            ns: hit.ns,
            wo: -target.normalize(),
            bsdf: &bsdf,
        },
        r: 0.3,
    }]);
    let opts = TraceOptions {
        sampler: penumbra::sampling::sampler::SamplerKind::Independent,
        seed: 5 + base(),
        max_bounces: 8,
        stream: 3,
        history: false,
    };
    // one chain asks `stop` at iterations 0, 256, 512, …: the third call stops it at 512
    let calls = AtomicU32::new(0);
    let stop = || calls.fetch_add(1, Ordering::Relaxed) >= 2;
    let cut = MetropolisPhotons::new(1, 9).trace_pass(&rs, &vis, 1 << 30, &opts, &stop);
    let full = MetropolisPhotons::new(1, 9).trace_pass(&rs, &vis, 512, &opts, &|| false);
    assert_eq!(cut.emitted, 512);
    assert_eq!(full.emitted, 512);
    assert!(
        !full.photons.is_empty(),
        "no visible photon: the test sees nothing"
    );
    assert_eq!(cut.photons.len(), full.photons.len());
    for (a, b) in cut.photons.iter().zip(&full.photons) {
        assert_eq!(a.p, b.p);
        assert_eq!(a.power, b.power);
    }
}

/// `photons_per_pass` 1e9 under a 1 s budget: the Metropolis pass is cut by the deadline
/// and kept (normalised by the iterations done), so the image is not black and the photons
/// emitted are fewer than one pass's.
#[test]
fn a_metropolis_pass_cut_by_the_deadline_is_kept() {
    let settings = json!({"photon_sampler": "metropolis", "chains": 16,
        "photons_per_pass": 1_000_000_000i64, "max_memory": 1_000_000_000_000_000i64});
    let opts = penumbra::render::RenderOptions {
        method: "sppm".into(),
        time: Some(1.0),
        width: 16,
        height: 16,
        seed: 3 + base(),
        threads: 2,
        settings: settings.as_object().cloned().unwrap(),
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let out = penumbra::render::render(&cornell(), &opts, &mut |_| true).unwrap();
    let secs = t0.elapsed().as_secs_f64();
    assert!(out.rgba.iter().all(|v| v.is_finite()));
    let ms = &out.report["method_stats"];
    let emitted = ms["photons_emitted"].as_f64().unwrap();
    let mean = out.rgba.chunks(4).map(lum).sum::<f64>() / 256.0;
    println!("cut Metropolis pass: {secs:.2} s, {emitted} photons emitted, mean {mean:.4}");
    assert!(emitted > 0.0 && emitted < 1e9, "{emitted}: {}", out.report);
    assert!(ms["photons_stored"].as_f64().unwrap() > 0.0);
    assert!(mean > 0.0);
    assert!(secs < 1.0 + 1.0 + 1.5, "asked for 1 s, took {secs:.2} s");
}
