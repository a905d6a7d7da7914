//! The report's `error_estimate` (two independent half-buffers, no reference):
//! it tracks the true rel_mse, its curve follows the passes, it is
//! deterministic across thread counts, and it does not change the image.

mod common;
use common::*;
use serde_json::json;

/// True rel_mse of a furnace render (every pixel is e / (1 − a)).
fn true_rel_mse(rgba: &[f32], truth: f32) -> f64 {
    let reference: Vec<f32> = rgba
        .chunks_exact(4)
        .flat_map(|_| [truth, truth, truth, 1.0])
        .collect();
    penumbra::metrics::error_metrics(rgba, &reference, 4).unwrap()["rel_mse"]
        .as_f64()
        .unwrap()
}

fn estimate(report: &serde_json::Value) -> f64 {
    report["error_estimate"]["rel_mse"].as_f64().unwrap()
}

/// (mean estimated, mean true) rel_mse over a few seeds.
fn furnace_pt(spp: u32, sobol: bool) -> (f64, f64) {
    furnace_pt_with(spp, json!({"sobol": sobol}))
}

fn furnace_pt_with(spp: u32, settings: serde_json::Value) -> (f64, f64) {
    let (a, e) = (0.5f32, 0.5f32);
    let s = furnace(a, e);
    let (mut est, mut truth) = (0.0, 0.0);
    let seeds = 8;
    for seed in 0..seeds {
        let out = render(&s, "pt", 32, 32, spp, seed, 2, settings.clone());
        est += estimate(&out.report);
        truth += true_rel_mse(&out.rgba, e / (1.0 - a));
    }
    (est / seeds as f64, truth / seeds as f64)
}

/// With independent samples, and with Sobol whose halves draw their own
/// sequences (the default), the two halves are independent renders: the
/// estimate is within ±25 % of the true rel_mse.
#[test]
fn estimate_tracks_true_rel_mse_in_the_furnace() {
    for sobol in [false, true] {
        for spp in [16, 64] {
            let (est, truth) = furnace_pt(spp, sobol);
            eprintln!(
                "pt furnace sobol={sobol} spp={spp}: estimated {est:.4e}, true {truth:.4e}, ratio {:.3}",
                est / truth
            );
            assert!(truth > 0.0 && est > 0.0);
            assert!(
                (est / truth - 1.0).abs() < 0.25,
                "sobol={sobol} spp={spp}: estimated rel_mse {est:.4e} vs true {truth:.4e}"
            );
        }
    }
}

/// With one Sobol sequence over all samples (`sobol_halves` false) the even and
/// odd samples are negatively correlated (together they stratify better than
/// either half): the estimate is conservative, never far below the truth.
#[test]
fn estimate_is_conservative_with_one_sobol_sequence() {
    for spp in [16, 64] {
        let (est, truth) = furnace_pt_with(spp, json!({"sobol": true, "sobol_halves": false}));
        eprintln!(
            "pt furnace sobol=true spp={spp}: estimated {est:.4e}, true {truth:.4e}, ratio {:.3}",
            est / truth
        );
        assert!(
            est >= 0.75 * truth && est < 10.0 * truth,
            "sobol spp={spp}: {est:.4e} vs {truth:.4e}"
        );
    }
}

/// Light tracing splits its splats by light-path parity.
#[test]
fn lt_estimate_tracks_true_rel_mse() {
    let (a, e) = (0.5f32, 0.5f32);
    let s = furnace(a, e);
    let (mut est, mut truth) = (0.0, 0.0);
    for seed in 0..4 {
        let out = render(&s, "lt", 24, 24, 32, seed, 2, json!({"sobol": false}));
        est += estimate(&out.report);
        truth += true_rel_mse(&out.rgba, e / (1.0 - a));
        assert_eq!(out.report["error_estimate"]["kind"], "variance");
    }
    eprintln!(
        "lt furnace spp=32: estimated {:.4e}, true {:.4e}, ratio {:.3}",
        est / 4.0,
        truth / 4.0,
        est / truth
    );
    assert!(
        (est / truth - 1.0).abs() < 0.35,
        "lt: {est:.4e} vs {truth:.4e}"
    );
}

#[test]
fn curve_follows_the_passes_and_threads_do_not_matter() {
    let s = furnace(0.7, 1.0);
    let one = render(&s, "pt", 24, 16, 20, 3, 1, json!({}));
    let two = render(&s, "pt", 24, 16, 20, 3, 2, json!({}));
    // the image and the estimate are the same for any thread count
    assert_eq!(one.rgba, two.rgba);
    let (e1, e2) = (&one.report["error_estimate"], &two.report["error_estimate"]);
    assert_eq!(e1["rel_mse"], e2["rel_mse"]);
    let c1: Vec<_> = e1["curve"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[1].clone(), p[2].clone()))
        .collect();
    let c2: Vec<_> = e2["curve"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p[1].clone(), p[2].clone()))
        .collect();
    assert_eq!(c1, c2);
    assert!(estimate(&one.report) > 0.0);
    assert_eq!(e1["kind"], "variance");
    // one point per pass, spp increasing to the final count, the last point is the final estimate
    let curve = e1["curve"].as_array().unwrap();
    assert_eq!(curve.len() as u64, one.report["passes"].as_u64().unwrap());
    let spp: Vec<u64> = curve.iter().map(|p| p[1].as_u64().unwrap()).collect();
    assert!(spp.windows(2).all(|w| w[0] < w[1]), "{spp:?}");
    assert_eq!(*spp.last().unwrap(), 20);
    assert_eq!(curve.last().unwrap()[2], e1["rel_mse"]);
    // one sample: no second half yet
    assert!(curve[0][2].is_null());
    // seconds do not decrease, the error falls from the first estimate to the last
    let secs: Vec<f64> = curve.iter().map(|p| p[0].as_f64().unwrap()).collect();
    assert!(secs.windows(2).all(|w| w[0] <= w[1]));
    assert!(curve[1][2].as_f64().unwrap() > estimate(&one.report));
}

#[test]
fn biased_methods_say_so() {
    let s = furnace(0.5, 0.5);
    for (m, settings) in [
        ("pt", json!({})),
        ("bdpt", json!({})),
        ("ao", json!({})),
        ("ao", json!({"cache": true})),
        ("pm", json!({})),
        ("sppm", json!({})),
    ] {
        let out = render(&s, m, 16, 16, 4, 1, 2, settings.clone());
        let e = &out.report["error_estimate"];
        let biased = matches!(m, "pm" | "sppm") || settings.get("cache").is_some();
        let kind = if biased {
            "variance only (biased method)"
        } else {
            "variance"
        };
        assert_eq!(e["kind"], kind, "{m} {settings}");
        assert!(!e["curve"].as_array().unwrap().is_empty(), "{m}");
        // what the estimate cannot see is said where the halves share a structure
        assert_eq!(e["note"].is_string(), biased, "{m} {settings}: {e}");
        assert!(e["rel_mse"].as_f64().is_some_and(|x| x >= 0.0), "{m}: {e}");
    }
}
