//! Issue #20, part 6: cancel each method at random points. Every trial returns, keeps what
//! it had (no NaN/Inf or negative pixel; with a sample in every pixel the image is the lit
//! box), and afterwards the engine renders the same image as before (nothing left behind:
//! threads, pools, globals).
//!
//! A trial cancels at event k of an uncancelled render's E events (tiles, progress, the
//! phases' ticks: photon tracing, VPLs, cache fill, bootstrap), k uniform in 0..=E. The
//! issue asks for 100 trials per method; on 2 shared cores that is ~20 s per method, so
//! the default is 24 (a few seconds per method) and `PENUMBRA_CANCEL_TRIALS=100` (used by
//! `make stress`) runs the full count.

mod common;

use common::{cornell, mean_rgb};
use penumbra::render::{RenderOptions, render};
use serde_json::{Value, json};

fn trials() -> usize {
    std::env::var("PENUMBRA_CANCEL_TRIALS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(24)
}

fn opts(method: &str, spp: u32, settings: Value) -> RenderOptions {
    RenderOptions {
        method: method.into(),
        spp: Some(spp),
        width: 16,
        height: 16,
        threads: 2,
        seed: 5,
        settings: {
            // small tiles: more events, so more points to cancel at
            let mut m = settings.as_object().cloned().unwrap_or_default();
            m.insert("tile_size".into(), json!(4));
            m
        },
        ..Default::default()
    }
}

/// A small deterministic generator (the trial points).
struct Lcg(u64);
impl Lcg {
    fn below(&mut self, n: u64) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 33) % n.max(1)
    }
}

fn cancel_anywhere(method: &str, spp: u32, settings: Value) {
    let scene = cornell();
    let o = opts(method, spp, settings);
    let mut events = 0u64;
    let full = render(&scene, &o, &mut |_| {
        events += 1;
        true
    })
    .unwrap_or_else(|e| panic!("{method}: {e}"));
    let full_mean = mean_rgb(&full.rgba);
    let lum = |m: [f64; 3]| m[0] + m[1] + m[2];
    assert!(lum(full_mean) > 0.0, "{method}: black reference");
    let mut rng = Lcg(method.bytes().fold(7, |h, b| h * 31 + b as u64));
    let (mut cancelled, mut with_samples) = (0, 0);
    for trial in 0..trials() {
        let k = rng.below(events + 1);
        let mut seen = 0u64;
        let out = render(&scene, &o, &mut |_| {
            seen += 1;
            seen <= k
        })
        .unwrap_or_else(|e| panic!("{method}, cancel at event {k}: {e}"));
        let r = &out.report;
        let bad = out.rgba.iter().position(|v| !v.is_finite() || *v < 0.0);
        assert!(
            bad.is_none(),
            "{method}, trial {trial} (event {k}): pixel value {bad:?}"
        );
        assert_eq!(out.rgba.len(), 16 * 16 * 4);
        cancelled += r["cancelled"].as_bool().unwrap() as u32;
        if r["spp"].as_u64().unwrap() >= 1 {
            // every pixel has its first samples: the image is the lit box, not black
            with_samples += 1;
            let m = lum(mean_rgb(&out.rgba));
            let f = lum(full_mean);
            assert!(
                m > 0.2 * f && m < 5.0 * f,
                "{method}, trial {trial} (event {k} of {events}): mean {m} against {f} uncancelled"
            );
        }
    }
    // the engine is left as it was: the same image again, bit for bit
    let again = render(&scene, &o, &mut |_| true).unwrap();
    assert!(
        again
            .rgba
            .iter()
            .zip(&full.rgba)
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "{method}: the render after the cancelled ones differs"
    );
    assert!(
        cancelled > 0,
        "{method}: no trial was cancelled ({events} events)"
    );
    eprintln!(
        "{method}: {} trials over {events} events: {cancelled} cancelled, {with_samples} with every pixel sampled",
        trials()
    );
}

#[test]
fn pt() {
    cancel_anywhere("pt", 8, json!({}));
}
#[test]
fn lt() {
    cancel_anywhere("lt", 8, json!({}));
}
#[test]
fn bdpt() {
    cancel_anywhere("bdpt", 4, json!({}));
}
#[test]
fn pm() {
    cancel_anywhere(
        "pm",
        2,
        json!({"photons": 20000, "caustic_photons": 0, "gather_rays": 4}),
    );
}
#[test]
fn ppm() {
    cancel_anywhere("ppm", 4, json!({"photons_per_pass": 5000}));
}
#[test]
fn sppm() {
    cancel_anywhere("sppm", 4, json!({"photons_per_pass": 5000}));
}
#[test]
fn ic() {
    cancel_anywhere("ic", 2, json!({"rays": 64}));
}
#[test]
fn ao_cached() {
    cancel_anywhere("ao", 4, json!({"cache": true}));
}
#[test]
fn pbgi() {
    cancel_anywhere("pbgi", 1, json!({"max_points": 500, "light_samples": 4}));
}
#[test]
fn vpl() {
    cancel_anywhere("vpl", 4, json!({"vpls": 16}));
}
#[test]
fn mlt() {
    cancel_anywhere("mlt", 4, json!({"bootstrap": 2000, "chains": 16}));
}
