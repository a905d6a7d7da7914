//! Adaptive ray counts of `ic` records (`max_passes`, `record_noise`): a record shoots
//! more passes of its grid where its own noise is large next to the light there (a
//! ceiling corner, lit only indirectly) than where direct light dominates (the floor
//! under the lamp), and the extra passes lower its error against a many-ray record.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use penumbra::integrators::ic::{self, IcParams};
use penumbra::render::RenderScene;

const RAYS: i64 = 128;

fn params(max_passes: i64) -> IcParams {
    IcParams {
        rays: RAYS,
        max_passes,
        record_noise: 0.03,
        ..Default::default()
    }
}

#[test]
fn adaptive_counts_concentrate_rays_where_the_record_is_noisy() {
    let scene = cornell();
    let rs = RenderScene::build(&scene, 32, 32);
    let origin = rs.camera.origin;
    let at = |w: DVec3| (w - origin).as_vec3();
    // the floor between the blocks, under the lamp; a ceiling corner
    let floor = (at(DVec3::new(0.5, 0.5, 0.0)), Vec3::Z);
    let ceiling = (at(DVec3::new(0.9, 0.9, 1.0)), -Vec3::Z);
    let grid = penumbra::cache::hemisphere::Grid::for_rays(RAYS as u32).len() as u64;
    let passes = |(p, n): (Vec3, Vec3), seed| {
        let (_, rays) = ic::record_and_rays_at(&rs, &params(16), p, n, seed).unwrap();
        assert_eq!(rays % grid, 0, "whole passes of the grid");
        rays / grid
    };
    let (mut on_floor, mut on_ceiling) = (0, 0);
    for seed in 1..=4 {
        on_floor += passes(floor, seed);
        on_ceiling += passes(ceiling, seed);
    }
    println!("passes over 4 seeds: floor {on_floor}, ceiling {on_ceiling}");
    // measured: floor 7, ceiling 42
    assert!(
        on_floor <= 10,
        "floor under the lamp: {on_floor} passes over 4 records"
    );
    assert!(
        on_ceiling >= 3 * on_floor,
        "ceiling {on_ceiling} vs floor {on_floor}"
    );
    // one pass: exactly `rays` (well, the grid's M×N)
    let (_, one) = ic::record_and_rays_at(&rs, &params(1), ceiling.0, ceiling.1, 1).unwrap();
    assert_eq!(one, grid);

    // the ceiling record's error against one of 16384 rays, over 6 seeds
    let reference = IcParams {
        rays: 16384,
        ..Default::default()
    };
    let (p, n) = ceiling;
    let e_ref = ic::record_at(&rs, &reference, p, n, 99).unwrap().e.x as f64;
    let err = |max_passes| -> f64 {
        (1..=6)
            .map(|seed| {
                let e = ic::record_at(&rs, &params(max_passes), p, n, seed)
                    .unwrap()
                    .e
                    .x as f64;
                (e / e_ref - 1.0).powi(2)
            })
            .sum::<f64>()
            / 6.0
    };
    let (fixed, adaptive) = (err(1), err(16));
    println!(
        "ceiling E {e_ref:.4}: mean squared relative error one pass {fixed:.3e}, adaptive {adaptive:.3e}"
    );
    assert!(
        adaptive < 0.5 * fixed,
        "adaptive {adaptive} vs one pass {fixed}"
    );
}

#[test]
fn adaptive_counts_are_deterministic_at_any_thread_count() {
    let s = cornell();
    let set = serde_json::json!({"rays": 64, "max_passes": 4, "record_noise": 0.02});
    let a = render(&s, "ic", 24, 24, 2, 1, 1, set.clone());
    let b = render(&s, "ic", 24, 24, 2, 1, 2, set.clone());
    let one = render(&s, "ic", 24, 24, 2, 1, 2, serde_json::json!({"rays": 64}));
    assert_eq!(a.rgba, b.rgba, "1 and 2 threads");
    let rays = |o: &penumbra::render::RenderOutput| {
        o.report["method_stats"]["record_rays"].as_u64().unwrap()
    };
    let per = |o: &penumbra::render::RenderOutput| {
        rays(o) as f64
            / o.report["method_stats"]["fill"][0]["computed"]
                .as_f64()
                .unwrap()
    };
    println!(
        "rays per record: adaptive {:.1}, one pass {:.1}",
        per(&a),
        per(&one)
    );
    assert!(per(&a) > 1.5 * per(&one), "extra passes were shot");
    assert!(a.rgba.iter().all(|v| v.is_finite()));
}
