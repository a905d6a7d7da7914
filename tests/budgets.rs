//! Issue #20: budgets that hold. The memory budget refuses what does not fit before it is
//! allocated (photon maps, VPL sets, the bootstrap, the point cloud, the film); a time
//! budget holds inside long phases (photon tracing, VPL generation, cache filling, the
//! bootstrap); progress events reach the caller during those phases.

mod common;

use common::cornell;
use penumbra::integrators::Event;
use penumbra::render::{RenderOptions, render};
use serde_json::{Value, json};
use std::time::Instant;

/// One test at a time: the memory budget counts every live allocation of the process, and
/// the time budgets are measured on a machine the other tests would load.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn opts(method: &str, settings: Value) -> RenderOptions {
    RenderOptions {
        method: method.into(),
        spp: Some(1),
        width: 16,
        height: 16,
        threads: 2,
        settings: settings.as_object().cloned().unwrap_or_default(),
        ..Default::default()
    }
}

fn refused(method: &str, settings: Value, names: &[&str]) {
    let t = Instant::now();
    let e = render(&cornell(), &opts(method, settings), &mut |_| true)
        .err()
        .unwrap_or_else(|| panic!("{method}: not refused"))
        .to_string();
    for n in names {
        assert!(e.contains(n), "{method}: '{n}' not in: {e}");
    }
    // refused up front: no full trace ran (a probe of one chunk at most)
    assert!(
        t.elapsed().as_secs_f64() < 20.0,
        "{method}: {:?}",
        t.elapsed()
    );
}

#[test]
fn a_billion_photons_is_refused_not_an_abort() {
    let _one = serial();
    // the repro at the default budget (75 % of physical memory)
    refused(
        "pm",
        json!({"photons": 1_000_000_000i64}),
        &["max_memory", "global photon map", "photons", "GB"],
    );
    refused(
        "sppm",
        json!({"photons_per_pass": 1_000_000_000i64}),
        &["max_memory", "photons_per_pass"],
    );
}

#[test]
fn a_small_max_memory_refuses_each_structure() {
    let _one = serial();
    let mb = |n: i64| n * 1_000_000;
    // the engine holds a few MB already (scene, BVH): budgets just above that
    let held = penumbra::alloc::current_bytes() as i64;
    let small = held + mb(4);
    refused(
        "pm",
        json!({"photons": 400000, "max_memory": small}),
        &[
            "max_memory = ",
            "pm: the global photon map",
            "stored photons per path",
        ],
    );
    refused(
        "vpl",
        json!({"light_paths": 1_000_000, "max_memory": small}),
        &["max_memory", "light_paths", "VPLs per path"],
    );
    refused(
        "mlt",
        json!({"bootstrap": 1_000_000, "max_memory": small}),
        &["max_memory", "bootstrap"],
    );
    refused(
        "pbgi",
        json!({"max_points": 10_000_000, "max_memory": small}),
        &["max_memory", "max_points"],
    );
    refused(
        "ic",
        json!({"secondary": "photon", "photons": 400000, "max_memory": small}),
        &["max_memory", "ic: the photon map"],
    );
    // the film of a 16384 x 8192 image (~37 GB with the halves) at a 1 GB budget
    let mut o = opts("pt", json!({"max_memory": mb(1000)}));
    (o.width, o.height) = (16384, 8192);
    let e = render(&cornell(), &o, &mut |_| true)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("the film") && e.contains("16384x8192"), "{e}");
    // the same settings fit the default budget
    let ok = render(
        &cornell(),
        &opts("pm", json!({"photons": 20000})),
        &mut |_| true,
    );
    assert!(ok.is_ok());
}

/// Seconds a render asked for `t` seconds took, and its report.
fn timed(method: &str, t: f64, settings: Value) -> (f64, Value, f64) {
    let mut o = opts(method, settings);
    o.spp = None;
    o.time = Some(t);
    let t0 = Instant::now();
    let out = render(&cornell(), &o, &mut |_| true).unwrap_or_else(|e| panic!("{method}: {e}"));
    assert!(
        out.rgba.iter().all(|v| v.is_finite()),
        "{method}: NaN/Inf pixel"
    );
    let mean = out.rgba.iter().map(|&v| v as f64).sum::<f64>() / out.rgba.len() as f64;
    (t0.elapsed().as_secs_f64(), out.report, mean)
}

/// The bound, T + max(1 s, 10 %), plus 1.5 s for a loaded 2-core machine (the
/// phases stop within one chunk; the first pixel pass always runs).
fn bound(t: f64) -> f64 {
    t + (0.1 * t).max(1.0) + 1.5
}

#[test]
fn time_budgets_hold_inside_long_phases() {
    let _one = serial();
    // no memory limit: the deadline, not the budget, must stop these
    let huge = 1_000_000_000_000_000i64;
    let cases = [
        (
            "sppm",
            json!({"photons_per_pass": 1_000_000_000i64, "max_memory": huge}),
        ),
        (
            "ppm",
            json!({"photons_per_pass": 1_000_000_000i64, "max_memory": huge}),
        ),
        (
            "pm",
            json!({"photons": 1_000_000_000i64, "caustic_photons": 0, "max_memory": huge}),
        ),
        (
            "vpl",
            json!({"light_paths": 100_000_000i64, "max_memory": huge}),
        ),
        (
            "mlt",
            json!({"bootstrap": 1_000_000_000i64, "max_memory": huge}),
        ),
        ("ic", json!({"rays": 5000, "max_memory": huge})),
    ];
    for (m, s) in cases {
        let (secs, report, mean) = timed(m, 1.0, s);
        // the phases leave time for an image (mlt's bootstrap cut short keeps the first
        // samples of every path length alike, so b stays unbiased)
        assert!(mean > 0.0, "{m}: black image: {report}");
        if m == "mlt" {
            let n = report["method_stats"]["bootstrap_samples"]
                .as_f64()
                .unwrap_or(0.0);
            assert!(n > 0.0 && n < 1e9, "{m}: bootstrap samples {n}: {report}");
        }
        assert!(secs < bound(1.0), "{m}: asked for 1 s, took {secs:.2} s");
        eprintln!("{m}: 1 s budget returned after {secs:.2} s");
    }
}

#[test]
fn progress_reaches_the_caller_during_a_photon_phase() {
    let _one = serial();
    // 300k photon paths and their irradiance take seconds here; the caller must hear from
    // both phases
    let mut o = opts("pm", json!({"photons": 300_000, "caustic_photons": 0}));
    o.spp = Some(1);
    let t0 = Instant::now();
    let mut phase_events = 0;
    let mut first: Option<f64> = None;
    let out = render(&cornell(), &o, &mut |ev| {
        if let Event::Progress { info, .. } = &ev
            && info["phase"]
                .as_str()
                .is_some_and(|p| p.starts_with("pm: "))
            && info["done"].is_u64()
        {
            phase_events += 1;
            first.get_or_insert(t0.elapsed().as_secs_f64());
        }
        true
    })
    .unwrap();
    let photon_secs = out.report["method_stats"]["photon_seconds"]
        .as_f64()
        .unwrap();
    assert!(
        phase_events >= 2,
        "{phase_events} events in {photon_secs:.2} s of photons"
    );
    // one at least every ~50 ms (ticks are rate-limited to that): allow 4x
    assert!(
        phase_events as f64 >= photon_secs / 0.2 - 1.0,
        "{phase_events} events in {photon_secs:.2} s"
    );
}

#[test]
fn cancel_inside_a_photon_phase_returns_promptly() {
    let _one = serial();
    let mut o = opts(
        "pm",
        json!({"photons": 1_000_000_000i64, "max_memory": 1_000_000_000_000_000i64}),
    );
    o.spp = Some(1);
    let t0 = Instant::now();
    let out = render(&cornell(), &o, &mut |_| t0.elapsed().as_secs_f64() < 0.5).unwrap();
    let secs = t0.elapsed().as_secs_f64();
    assert!(out.report["cancelled"].as_bool().unwrap());
    assert!(secs < 3.0, "cancelled at 0.5 s, returned after {secs:.2} s");
    assert!(out.rgba.iter().all(|v| v.is_finite()));
}

#[test]
fn a_fine_point_cloud_raster_keeps_the_budget() {
    // found by tests/python/test_fuzz_ingest.py: pbgi with raster_res 80 took 5 s of 0.5 s
    let _one = serial();
    let (secs, _, mean) = timed("pbgi", 1.0, json!({"raster_res": 80}));
    assert!(secs < bound(1.0), "pbgi: asked for 1 s, took {secs:.2} s");
    assert!(mean.is_finite());
}

#[test]
fn photons_bouncing_a_thousand_times_keep_the_budget() {
    // a closed box of albedo 1: photons survive every bounce up to the 1024-bounce cap, so
    // a photon map of 20 000 paths holds ~20M photons (found by tests/stress.rs: pm 283 s)
    let _one = serial();
    let mut s = common::furnace(1.0, 0.0);
    s.add_light(
        "bulb",
        &json!({"type": "point", "position": [0.1, 0, 0], "intensity": [1, 1, 1]}),
    )
    .unwrap();
    for (m, set) in [
        (
            "pm",
            json!({"photons": 20000, "caustic_photons": 20000, "gather_rays": 4}),
        ),
        ("sppm", json!({"photons_per_pass": 5000})),
    ] {
        let mut o = opts(m, set);
        (o.width, o.height, o.spp, o.time) = (8, 8, Some(4), Some(3.0));
        let t0 = Instant::now();
        let out = render(&s, &o, &mut |_| true).unwrap();
        let secs = t0.elapsed().as_secs_f64();
        assert!(out.rgba.iter().all(|v| v.is_finite()));
        eprintln!(
            "{m}: 3 s budget returned after {secs:.2} s, spp {}",
            out.report["spp"]
        );
        assert!(secs < bound(3.0), "{m}: asked for 3 s, took {secs:.2} s");
    }
}

#[test]
fn progress_never_goes_back() {
    // sppm's photon passes tick with fraction 0 (no time budget): the caller still sees a
    // progress that only grows
    let _one = serial();
    let mut o = opts("sppm", json!({"photons_per_pass": 200000}));
    o.spp = Some(6);
    let mut fractions = Vec::new();
    render(&cornell(), &o, &mut |ev| {
        if let Event::Progress { fraction, .. } = ev {
            fractions.push(fraction);
        }
        true
    })
    .unwrap();
    assert!(fractions.len() > 6);
    assert!(fractions.windows(2).all(|w| w[1] >= w[0]), "{fractions:?}");
    assert!(*fractions.last().unwrap() > 0.9);
}

/// The Cornell box with a wavy grid of 2·n² triangles under the ceiling (a BVH build of
/// seconds at n = 1000), seen through the default camera; `shared` instances it twice (a
/// per-mesh BVH) instead of baking it.
fn cornell_with_grid(n: usize, shared: bool) -> penumbra::scene::Scene {
    let mut s = cornell();
    let mut p = Vec::with_capacity((n + 1) * (n + 1) * 3);
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            p.extend([u, v, 0.9 + 0.02 * (40.0 * u).sin() * (40.0 * v).cos()]);
        }
    }
    let mut idx = Vec::with_capacity(n * n * 6);
    for j in 0..n as u32 {
        for i in 0..n as u32 {
            let a = j * (n as u32 + 1) + i;
            let b = a + n as u32 + 1;
            idx.extend([a, a + 1, b + 1, a, b + 1, b]);
        }
    }
    let mesh = penumbra::scene::Mesh::new("grid", &p, &idx, None, None, None).unwrap();
    let m = s.add_mesh(mesh);
    s.add_instance(m, glam::DMat4::IDENTITY, "grid").unwrap();
    if shared {
        let t = glam::DMat4::from_translation(glam::DVec3::new(0.0, 0.0, -0.05));
        s.add_instance(m, t, "grid2").unwrap();
    }
    s
}

/// A render asked for T seconds returns within T + max(1 s, 10 %) when the BVH build is
/// the long part: the build is probed and refused (an error naming the mesh and `time`),
/// or built and the render gets what is left. Without a budget the same build takes
/// seconds (printed), so the check is what keeps the bound.
#[test]
fn a_huge_mesh_keeps_the_time_budget() {
    let _one = serial();
    let huge = 1_000_000_000_000_000i64;
    // 1.1M triangles: past the probe threshold (2^20), a build of 2–3 s here
    for shared in [false, true] {
        let scene = cornell_with_grid(750, shared);
        let mut o = opts("pt", json!({"max_memory": huge}));
        if !shared {
            let t0 = Instant::now();
            let free = render(&scene, &o, &mut |_| true).unwrap();
            let build = free.report["seconds"]["build"].as_f64().unwrap();
            let total = t0.elapsed().as_secs_f64();
            eprintln!("no budget: built in {build:.2} s (total {total:.2} s)");
        }
        let budgets: &[f64] = if shared { &[0.3] } else { &[0.3, 5.0] };
        for &t in budgets {
            o.spp = None;
            o.time = Some(t);
            let t0 = Instant::now();
            let r = render(&scene, &o, &mut |_| true);
            let secs = t0.elapsed().as_secs_f64();
            match &r {
                Ok(out) => assert!(out.rgba.iter().all(|v| v.is_finite())),
                Err(e) => {
                    // refused up front by the probe (naming the mesh and its size), or, when
                    // the probe let it start, stopped between the build's pieces
                    let e = e.to_string();
                    let words: &[&str] = if e.contains("ran out") {
                        &["BVH", "`time`"]
                    } else {
                        &["BVH", "mesh 'grid'", "`time`", "triangles"]
                    };
                    for w in words {
                        assert!(e.contains(w), "'{w}' not in: {e}");
                    }
                }
            }
            let what = r
                .as_ref()
                .map_or_else(|e| e.to_string(), |_| "an image".into());
            eprintln!("shared {shared}, time {t}: {what} after {secs:.2} s");
            assert!(secs < bound(t), "asked for {t} s, took {secs:.2} s");
        }
    }
}

/// Cancelling during the BVH build (the sink returns false on the build's first progress
/// event) returns an empty image marked cancelled, not an error, and the next render works.
#[test]
fn cancel_during_the_bvh_build_returns_an_empty_cancelled_image() {
    let _one = serial();
    let scene = cornell_with_grid(750, true);
    let o = opts("pt", json!({"max_memory": 1_000_000_000_000_000i64}));
    let mut phases = Vec::new();
    let t0 = Instant::now();
    let out = render(&scene, &o, &mut |ev| {
        if let Event::Progress { info, .. } = &ev {
            phases.push(info["phase"].as_str().unwrap_or("").to_string());
        }
        false
    })
    .unwrap();
    eprintln!(
        "cancelled in the build after {:.2} s",
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(
        phases.first().map(|s| s.as_str()),
        Some("bvh"),
        "{phases:?}"
    );
    assert_eq!(out.report["cancelled"], json!(true));
    assert_eq!(out.report["spp"], json!(0));
    assert_eq!(out.rgba.len(), 16 * 16 * 4);
    assert!(out.rgba.iter().all(|&v| v == 0.0));
    let again = render(&cornell(), &opts("pt", json!({})), &mut |_| true).unwrap();
    assert!(again.rgba.iter().any(|&v| v > 0.0));
}

/// A huge environment map's sampling table (8192x4096 here, a build of seconds) is timed
/// on its first rows and refused under a budget it would overrun, as a huge BVH is.
#[test]
fn a_huge_environment_map_keeps_the_time_budget() {
    let _one = serial();
    let (w, h) = (8192, 4096);
    let mut s = cornell();
    let tex = penumbra::texture::Texture::new("sky", w, h, 3, vec![0.5f32; w * h * 3], "repeat");
    let t = s.add_texture(tex.unwrap());
    s.set_environment(&json!({"color": [1, 1, 1], "texture": t}))
        .unwrap();
    let mut o = opts("pt", json!({"max_memory": 1_000_000_000_000_000i64}));
    let t0 = Instant::now();
    let free = render(&s, &o, &mut |_| true).unwrap();
    let build = free.report["seconds"]["build"].as_f64().unwrap();
    eprintln!(
        "no budget: built in {build:.2} s (total {:.2} s)",
        t0.elapsed().as_secs_f64()
    );
    o.spp = None;
    o.time = Some(0.3);
    let t0 = Instant::now();
    let r = render(&s, &o, &mut |_| true);
    let secs = t0.elapsed().as_secs_f64();
    if let Err(e) = &r {
        let e = e.to_string();
        for w in ["environment map", "8192x4096", "`time`"] {
            assert!(e.contains(w), "'{w}' not in: {e}");
        }
    }
    let what = r
        .as_ref()
        .map_or_else(|e| e.to_string(), |_| "an image".into());
    eprintln!("time 0.3: {what} after {secs:.2} s");
    assert!(secs < bound(0.3), "asked for 0.3 s, took {secs:.2} s");
}
