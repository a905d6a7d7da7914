//! Instant radiosity (`vpl`): against `pt` with clamping off (per-pixel z-test, Cornell box
//! and a glossy box), the clamp's removed energy (0 at clamp 0, growing with the clamp),
//! clamp + compensation against `pt`, lightcuts against the brute-force sum over the same
//! VPLs, determinism over thread counts, the white furnace, no NaN. Images ≤ 24².

mod common;

use common::*;
use penumbra::render::RenderOutput;
use penumbra::scene::Scene;
use serde_json::{Value, json};

fn stat(out: &RenderOutput, k: &str) -> f64 {
    out.report["method_stats"][k].as_f64().unwrap()
}

fn mean(img: &[f32]) -> f64 {
    mean_rgb(img).iter().sum::<f64>() / 3.0
}

fn aov<'a>(out: &'a RenderOutput, name: &str) -> &'a [f32] {
    &out.aovs.iter().find(|a| a.0 == name).unwrap().2
}

fn clean(out: &RenderOutput) {
    assert_eq!(out.report["bad_samples"], 0, "NaN/Inf/negative samples");
    assert!(out.rgba.iter().all(|v| v.is_finite()));
}

/// The Cornell-like box with a rough gold tall block and a glossy Principled short block.
fn glossy_box() -> Scene {
    let gold = json!({"type": "conductor", "base_color": [1.0, 0.8, 0.3], "roughness": 0.35});
    let plastic = json!({"type": "principled", "base_color": [0.2, 0.3, 0.7], "roughness": 0.4});
    cornell_with(&[("gold", gold), ("plastic", plastic)], 5, 4)
}

/// Per-pixel mean and variance of the mean over `seeds` independent renders.
fn per_pixel(
    s: &Scene,
    method: &str,
    w: u32,
    spp: u32,
    seeds: u64,
    set: Value,
) -> (Vec<f64>, Vec<f64>) {
    let n = (w * w * 4) as usize;
    let (mut m, mut m2) = (vec![0.0; n], vec![0.0; n]);
    for seed in 0..seeds {
        let out = render(s, method, w, w, spp, 100 + seed, 0, set.clone());
        clean(&out);
        for (i, v) in out.rgba.iter().enumerate() {
            m[i] += *v as f64;
            m2[i] += (*v as f64).powi(2);
        }
    }
    let k = seeds as f64;
    let var: Vec<f64> = (0..n)
        .map(|i| (m2[i] / k - (m[i] / k).powi(2)).max(0.0) / (k - 1.0))
        .collect();
    (m.iter().map(|x| x / k).collect(), var)
}

/// The share of pixel channels whose |z| exceeds 3.5, and the image means (a, b).
fn z_test(s: &Scene, vpl: Value) -> (f64, f64, f64) {
    let w = 16;
    let (a, va) = per_pixel(s, "vpl", w, 16, 8, vpl);
    let (b, vb) = per_pixel(s, "pt", w, 256, 8, json!({}));
    let (mut bad, mut total) = (0, 0);
    for i in 0..a.len() {
        if i % 4 == 3 {
            continue;
        }
        total += 1;
        let z = (a[i] - b[i]) / (va[i] + vb[i]).sqrt().max(1e-9);
        if z.abs() > 3.5 {
            bad += 1;
        }
    }
    let rgb = |x: &[f64]| {
        x.iter()
            .enumerate()
            .filter(|(i, _)| i % 4 != 3)
            .map(|(_, v)| v)
            .sum::<f64>()
            * 4.0
            / 3.0
            / x.len() as f64
    };
    let (ma, mb) = (rgb(&a), rgb(&b));
    (bad as f64 / total as f64, ma, mb)
}

#[test]
fn unclamped_vpls_match_pt_per_pixel_on_the_cornell_box_and_a_glossy_box() {
    for (name, s) in [("cornell", cornell()), ("glossy", glossy_box())] {
        let (bad, a, b) = z_test(&s, json!({"clamp": 0.0, "light_paths": 32}));
        println!(
            "{name}: |z| > 3.5 in {:.2} % of pixels; means vpl {a:.4} pt {b:.4}",
            bad * 100.0
        );
        assert!(bad < 0.03, "{name}: {bad}");
        assert!((a / b - 1.0).abs() < 0.02, "{name}: {a} vs {b}");
    }
}

#[test]
fn clamped_energy_is_zero_at_clamp_zero_and_grows_with_the_clamp() {
    let s = cornell();
    let mut last = -1.0;
    for c in [0.0, 0.02, 0.05, 0.1, 0.2, 0.4] {
        let out = render(
            &s,
            "vpl",
            16,
            16,
            4,
            3,
            0,
            json!({"clamp": c, "compensate": false, "light_paths": 200}),
        );
        clean(&out);
        let f = stat(&out, "clamped_fraction");
        let aov_sum: f64 = aov(&out, "vpl_clamped").iter().map(|&v| v as f64).sum();
        println!(
            "clamp {c}: clamped fraction {f:.4}, image mean {:.4}",
            mean(&out.rgba)
        );
        if c == 0.0 {
            assert_eq!(f, 0.0);
            assert_eq!(aov_sum, 0.0);
            assert_eq!(out.report["error_estimate"]["kind"], "variance");
        } else {
            assert!(f > last, "clamp {c}: {f} ≤ {last}");
            assert!(aov_sum > 0.0);
            assert_eq!(
                out.report["error_estimate"]["kind"],
                "variance only (biased method)"
            );
        }
        last = f;
    }
}

/// Image means of `seeds` renders: their mean and its standard error.
fn mean_and_error(s: &Scene, method: &str, spp: u32, seeds: u64, set: Value) -> (f64, f64) {
    let v: Vec<f64> = (0..seeds)
        .map(|k| {
            let out = render(s, method, 16, 16, spp, 200 + k, 0, set.clone());
            clean(&out);
            mean(&out.rgba)
        })
        .collect();
    let m = v.iter().sum::<f64>() / seeds as f64;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (seeds as f64 - 1.0);
    (m, (var / seeds as f64).sqrt())
}

/// 64 passes: with 16 the image mean's standard error over 6 seeds (±0.0022) was half the
/// clamp's loss. Measured: pt 0.20016 ± 0.00027, compensated 0.20067 ± 0.00054, clamp only
/// 0.19431 ± 0.00058 (−2.9 %).
#[test]
fn clamping_with_compensation_matches_pt_and_without_it_loses_energy() {
    let s = cornell();
    let (p, ep) = mean_and_error(&s, "pt", 256, 6, json!({}));
    let set = json!({"clamp": 0.3, "light_paths": 32});
    let (c, ec) = mean_and_error(&s, "vpl", 64, 6, set.clone());
    let mut off = set.clone();
    off["compensate"] = json!(false);
    let (u, eu) = mean_and_error(&s, "vpl", 64, 6, off);
    let sigma = (ep * ep + ec * ec).sqrt();
    println!("pt {p:.5}±{ep:.5}, compensated {c:.5}±{ec:.5}, clamped only {u:.5}±{eu:.5}");
    assert!(
        (c - p).abs() < 3.0 * sigma,
        "compensated {c} vs pt {p} (σ {sigma})"
    );
    assert!(
        p - u > 3.0 * (ep * ep + eu * eu).sqrt(),
        "the clamp's bias should show: {u} vs {p}"
    );
}

/// Lightcut against brute force over the same VPLs (one pass, the same camera rays, VPL light
/// only): the sorted per-pixel relative errors, the mean cut size, VPLs.
fn cut_errors(s: &Scene, error_ratio: f64) -> (Vec<f32>, f64, f64) {
    let base = json!({"light_paths": 3000, "clamp": 0.05, "compensate": false, "show_vpls": true});
    let brute = render(s, "vpl", 24, 24, 1, 5, 0, base.clone());
    let mut cut = base.clone();
    cut["lightcuts"] = json!(true);
    cut["error_ratio"] = json!(error_ratio);
    let lc = render(s, "vpl", 24, 24, 1, 5, 0, cut);
    clean(&lc);
    let mut rel = Vec::new();
    for (a, b) in lc.rgba.chunks(4).zip(brute.rgba.chunks(4)) {
        let (la, lb) = (a[0] + a[1] + a[2], b[0] + b[1] + b[2]);
        if lb > 0.0 {
            rel.push((la - lb) / lb);
        }
    }
    rel.sort_by(|a, b| a.total_cmp(b));
    (rel, stat(&lc, "mean_cut_size"), stat(&lc, "vpls_per_pass"))
}

fn share_within(rel: &[f32], e: f32) -> f64 {
    rel.iter().filter(|r| r.abs() <= e).count() as f64 / rel.len() as f64
}

#[test]
fn lightcuts_stay_near_the_brute_force_sum_and_within_max_cut() {
    let s = cornell();
    // Walter's criterion is per node (each cut node's error bound ≤ ratio × estimate): a
    // cut of hundreds of nodes adds their errors, so a pixel's error exceeds the ratio
    let (rel, cut, vpls) = cut_errors(&s, 0.02);
    let q = [
        0,
        rel.len() / 10,
        rel.len() / 2,
        rel.len() * 9 / 10,
        rel.len() - 1,
    ]
    .map(|i| rel[i]);
    println!(
        "error_ratio 0.02: {:.1} % of pixels within 2 %, {:.1} % within 6 %; quantiles {q:?}; mean cut {cut:.1} of {vpls} VPLs",
        100.0 * share_within(&rel, 0.02),
        100.0 * share_within(&rel, 0.06)
    );
    assert!(share_within(&rel, 0.06) >= 0.9);
    assert!(q[2].abs() < 0.01, "median error {}", q[2]);
    assert!(
        cut < 0.1 * vpls,
        "cuts should be much smaller than the VPL count"
    );
    // a tenth of the ratio per node keeps ≥ 99 % of the pixels within 2 %
    let (rel, cut, vpls) = cut_errors(&s, 0.002);
    println!(
        "error_ratio 0.002: {:.1} % of pixels within 2 %; mean cut {cut:.1} of {vpls}",
        100.0 * share_within(&rel, 0.02)
    );
    assert!(share_within(&rel, 0.02) >= 0.99);
    // the largest cut is bounded by max_cut
    let set = json!({"light_paths": 300, "lightcuts": true, "max_cut": 20});
    let small = render(&s, "vpl", 16, 16, 1, 5, 0, set);
    let largest = aov(&small, "vpl_cut")
        .iter()
        .cloned()
        .fold(0.0f32, f32::max);
    assert!(largest <= 20.0 && largest > 1.0, "{largest}");
}

#[test]
fn identical_images_at_one_and_two_threads() {
    let s = glossy_box();
    for set in [
        json!({"lightcuts": true, "light_paths": 100}),
        json!({"clamp": 0.2}),
    ] {
        let a = render(&s, "vpl", 16, 16, 4, 9, 1, set.clone());
        let b = render(&s, "vpl", 16, 16, 4, 9, 2, set.clone());
        assert_eq!(a.rgba, b.rgba, "{set}");
        for (x, y) in a.aovs.iter().zip(&b.aovs) {
            assert_eq!(x, y, "{set}: AOV {}", x.0);
        }
        let (mut ma, mut mb) = (
            a.report["method_stats"].clone(),
            b.report["method_stats"].clone(),
        );
        for m in [&mut ma, &mut mb] {
            let m = m.as_object_mut().unwrap();
            m.retain(|k, _| !k.ends_with("seconds"));
        }
        assert_eq!(ma, mb);
    }
}

#[test]
fn white_furnace_with_vpls() {
    // albedo 0.5, emission 0.5: every pixel converges to 0.5 / (1 − 0.5) = 1
    let s = furnace(0.5, 0.5);
    let out = render(
        &s,
        "vpl",
        8,
        8,
        64,
        1,
        0,
        json!({"clamp": 0.0, "light_paths": 32}),
    );
    clean(&out);
    let m = mean(&out.rgba);
    println!("furnace mean {m:.5}");
    assert!((m - 1.0).abs() < 0.01, "{m}");
}
