//! The shadow catcher (`pt`, Cycles' approximate composite): a catcher floor with nothing on
//! it vanishes into the world exactly; under a blocker its Shadow Catcher pass darkens and the
//! image there is the world times the pass's mean; on a transparent film the shadow is alpha
//! over black; the same on any thread count; other methods say they do not render catchers.

mod common;

use common::*;
use glam::DMat4;
use penumbra::scene::Scene;
use serde_json::{Value, json};

const N: u32 = 32;
const SKY: f32 = 0.3;

/// A catcher floor (z = 0, 4 × 4 m) under a blocker (z = 1, 1 × 1 m) lit by a point light off
/// to the side and a constant sky; camera above.
fn scene(blocker: bool, transparent: bool) -> Scene {
    let mut s = Scene::new();
    s.add_material("white", &json!({"base_color": [0.8, 0.8, 0.8]}))
        .unwrap();
    let floor = s.add_mesh(quad("floor", 2.0));
    let id = s.add_instance(floor, DMat4::IDENTITY, "floor").unwrap();
    s.set_instance_visibility(id, &json!({"shadow_catcher": true}))
        .unwrap();
    if blocker {
        let b = s.add_mesh(quad("blocker", 0.5));
        s.add_instance(b, translate([0.0, 0.0, 1.0]), "blocker")
            .unwrap();
    }
    s.add_light(
        "key",
        &json!({"type": "point", "position": [1.5, 0, 3], "intensity": [50, 50, 50]}),
    )
    .unwrap();
    s.set_environment(&json!({"color": [SKY, SKY, SKY]}))
        .unwrap();
    s.set_film(&json!({"transparent": transparent, "filter": "box", "filter_width": 1.0}))
        .unwrap();
    s.set_camera(&look_at([0.0, -0.01, 6.0], [0.0, 0.0, 0.0], 50.0))
        .unwrap();
    s
}

fn shot(s: &Scene, threads: usize, method: &str) -> penumbra::render::RenderOutput {
    render(s, method, N, N, 16, 2, threads, json!({}))
}

fn aov<'a>(out: &'a penumbra::render::RenderOutput, name: &str) -> &'a [f32] {
    &out.aovs.iter().find(|(n, _, _)| n == name).unwrap().2
}

fn px(x: u32, y: u32) -> usize {
    (y * N + x) as usize
}

#[test]
fn a_catcher_with_nothing_on_it_vanishes_into_the_world() {
    let out = shot(&scene(false, false), 2, "pt");
    for p in out.rgba.chunks(4) {
        for c in 0..3 {
            assert!((p[c] - SKY).abs() < 1e-5, "{p:?}");
        }
        assert_eq!(p[3], 1.0);
    }
    assert!(
        aov(&out, "shadow_catcher")
            .iter()
            .all(|&s| (s - 1.0).abs() < 1e-5)
    );
    assert!(
        out.report["method_stats"]["shadow_catcher_pixels"]
            .as_u64()
            .unwrap()
            > 500
    );
}

#[test]
fn the_shadow_darkens_the_world_by_the_shadow_pass() {
    let out = shot(&scene(true, false), 2, "pt");
    let sc = aov(&out, "shadow_catcher");
    // in the shadow (x ≈ -1.1 m on the floor, left of the blocker) and far right on the floor
    let (shadow, free) = (px(9, 16), px(29, 16));
    assert!(sc[3 * shadow] < 0.4, "shadow {}", sc[3 * shadow]);
    assert!(
        sc[3 * free] > 0.97 && sc[3 * free] <= 1.001,
        "free {}",
        sc[3 * free]
    );
    for i in [shadow, free, px(4, 4), px(12, 27)] {
        let mean = (sc[3 * i] + sc[3 * i + 1] + sc[3 * i + 2]) / 3.0;
        let want = SKY * mean.clamp(0.0, 1.0);
        assert!(
            (out.rgba[4 * i] - want).abs() < 1e-4,
            "{i}: {} vs {want}",
            out.rgba[4 * i]
        );
    }
    // the blocker itself, seen directly, is the matte: as pt renders it without catchers
    let mut plain = scene(true, false);
    plain.set_instance_visibility(0, &json!({})).unwrap();
    let reference = shot(&plain, 2, "pt");
    let c = px(16, 16);
    assert_eq!(out.rgba[4 * c..4 * c + 4], reference.rgba[4 * c..4 * c + 4]);
}

#[test]
fn on_a_transparent_film_the_shadow_is_alpha() {
    let out = shot(&scene(true, true), 2, "pt");
    let sc = aov(&out, "shadow_catcher");
    for i in [px(9, 16), px(29, 16), px(4, 4)] {
        let mean = ((sc[3 * i] + sc[3 * i + 1] + sc[3 * i + 2]) / 3.0).clamp(0.0, 1.0);
        assert!(out.rgba[4 * i..4 * i + 3].iter().all(|&v| v.abs() < 1e-6));
        assert!((out.rgba[4 * i + 3] - (1.0 - mean)).abs() < 1e-4);
    }
    assert!(out.rgba[4 * px(9, 16) + 3] > 0.6);
    assert_eq!(out.rgba[4 * px(0, 0) + 3], 0.0); // the sky beyond the floor
    assert_eq!(out.rgba[4 * px(16, 16) + 3], 1.0); // the blocker
}

#[test]
fn same_image_on_any_thread_count() {
    let s = scene(true, true);
    assert_eq!(shot(&s, 1, "pt").rgba, shot(&s, 3, "pt").rgba);
}

#[test]
fn other_methods_say_they_render_catchers_as_ordinary_objects() {
    let out = shot(&scene(true, false), 2, "ao");
    let w: Vec<Value> = out.report["warnings"].as_array().unwrap().clone();
    assert!(
        w.iter().any(|w| w
            .as_str()
            .unwrap()
            .contains("shadow catchers are rendered by pt only")),
        "{w:?}"
    );
}

#[test]
fn a_render_session_keeps_its_bvhs_for_the_catchers_view() {
    use penumbra::render::session::Session;
    let s = scene(true, false);
    let opts = penumbra::render::RenderOptions {
        method: "pt".into(),
        spp: Some(8),
        width: N,
        height: N,
        seed: 2,
        threads: 2,
        ..Default::default()
    };
    let mut session = Session::new();
    let a = session.render(&s, &opts, &mut |_| true).unwrap();
    let b = session.render(&s, &opts, &mut |_| true).unwrap();
    assert_eq!(b.report["session"]["blas_built"], json!(0));
    assert_eq!(a.rgba, b.rgba);
    let single = penumbra::render::render(&s, &opts, &mut |_| true).unwrap();
    let (x, y) = (mean_rgb(&a.rgba), mean_rgb(&single.rgba));
    assert!((x[0] / y[0] - 1.0).abs() < 0.01, "{x:?} vs {y:?}");
}

#[test]
fn progressive_tiles_are_composited_too() {
    use penumbra::integrators::Event;
    let s = scene(true, false);
    let opts = penumbra::render::RenderOptions {
        method: "pt".into(),
        spp: Some(16),
        width: N,
        height: N,
        seed: 2,
        threads: 2,
        ..Default::default()
    };
    let mut seen = vec![f32::NAN; (4 * N * N) as usize];
    let mut tiles = 0;
    let out = penumbra::render::render(&s, &opts, &mut |e| {
        if let Event::Tile { x, y, w, h, rgba } = e {
            tiles += 1;
            for j in 0..h {
                for k in 0..w {
                    let (o, i) = (
                        (4 * (j * w + k)) as usize,
                        (4 * ((y + j) * N + x + k)) as usize,
                    );
                    seen[i..i + 4].copy_from_slice(&rgba[o..o + 4]);
                }
            }
        }
        true
    })
    .unwrap();
    assert!(tiles > 4);
    // the last pass's tiles are the final image, shadow-catcher pixels included
    assert_eq!(seen, out.rgba);
}
