//! The render session (the viewport's): mesh BVHs built once and kept, instance transform,
//! camera, light and material edits applied to the scene between renders, `ic`'s records
//! kept while only the camera moves, cancellation, a scene whose meshes changed refused.

mod common;

use common::*;
use penumbra::integrators::Event;
use penumbra::render::session::Session;
use penumbra::render::{RenderOptions, RenderOutput};
use penumbra::scene::Scene;
use serde_json::{Value, json};

fn opts(method: &str, spp: u32, settings: Value) -> RenderOptions {
    RenderOptions {
        method: method.into(),
        spp: Some(spp),
        width: 24,
        height: 24,
        seed: 5,
        threads: 2,
        settings: settings.as_object().cloned().unwrap_or_default(),
        ..Default::default()
    }
}

fn render(session: &mut Session, scene: &Scene, o: &RenderOptions) -> RenderOutput {
    session.render(scene, o, &mut |_| true).unwrap()
}

fn instance(scene: &Scene, name: &str) -> usize {
    scene.instances.iter().position(|i| i.name == name).unwrap()
}

fn session_of(report: &Value, key: &str) -> u64 {
    report["session"][key].as_u64().unwrap()
}

#[test]
fn a_transform_edit_reuses_the_mesh_bvhs_and_equals_a_fresh_scene() {
    let mut scene = cornell();
    let o = opts("pt", 8, json!({}));
    let mut s = Session::new();
    let first = render(&mut s, &scene, &o);
    let meshes = scene.meshes.len() as u64;
    assert_eq!(session_of(&first.report, "blas_built"), meshes);
    let tall = instance(&scene, "tall");
    let moved = translate([-0.1, 0.05, 0.0]) * scene.instances[tall].transform;
    scene.set_instance_transform(tall, moved).unwrap();
    let after = render(&mut s, &scene, &o);
    assert_eq!(session_of(&after.report, "blas_built"), 0); // no mesh BVH built again
    assert_eq!(s.stats.blas_builds, meshes);
    let diff = first
        .rgba
        .iter()
        .zip(&after.rgba)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(diff > 0.05, "the block moved: {diff}");
    // a fresh session on a scene built with the block already there: the same image
    let mut fresh_scene = cornell();
    fresh_scene.set_instance_transform(tall, moved).unwrap();
    let fresh = render(&mut Session::new(), &fresh_scene, &o);
    assert_eq!(after.rgba, fresh.rgba);
    // and the single-render path (meshes baked) within rounding of the hits: same mean
    let single = penumbra::render::render(&fresh_scene, &o, &mut |_| true).unwrap();
    let (a, b) = (mean_rgb(&after.rgba), mean_rgb(&single.rgba));
    for c in 0..3 {
        assert!((a[c] / b[c] - 1.0).abs() < 0.01, "{a:?} vs {b:?}");
    }
}

#[test]
fn camera_light_and_material_edits_rebuild_no_mesh_bvh() {
    let mut scene = cornell();
    let o = opts("pt", 4, json!({}));
    let mut s = Session::new();
    render(&mut s, &scene, &o);
    scene
        .set_camera(&look_at([0.45, -1.2, 0.55], [0.5, 0.5, 0.45], 42.0))
        .unwrap();
    let cam = render(&mut s, &scene, &o);
    scene
        .set_material(0, &json!({"base_color": [0.2, 0.5, 0.7]}))
        .unwrap();
    let mat = render(&mut s, &scene, &o);
    assert_eq!(s.stats.renders, 3);
    assert_eq!(s.stats.blas_builds, scene.meshes.len() as u64);
    assert_ne!(cam.rgba, mat.rgba);
    let fresh = render(&mut Session::new(), &scene, &o);
    assert_eq!(mat.rgba, fresh.rgba);
}

fn ic_fill(report: &Value) -> (u64, u64) {
    let m = &report["method_stats"];
    (
        m["fill"][0]["computed"].as_u64().unwrap(),
        m["kept_records"].as_u64().unwrap(),
    )
}

#[test]
fn ic_keeps_its_records_while_only_the_camera_moves() {
    let mut scene = cornell();
    let o = opts("ic", 2, json!({"rays": 64}));
    let mut s = Session::new();
    let first = render(&mut s, &scene, &o);
    let (computed, kept) = ic_fill(&first.report);
    assert!(computed > 20 && kept == 0, "{computed} {kept}");
    // same view: every query covered, no record computed
    let again = render(&mut s, &scene, &o);
    let records = first.report["method_stats"]["records"][0].as_u64().unwrap();
    assert_eq!(ic_fill(&again.report), (0, records));
    // a small camera move: the kept records, a few new ones where the view is new
    scene
        .set_camera(&look_at([0.55, -1.0, 0.5], [0.5, 0.5, 0.5], 40.0))
        .unwrap();
    let moved = render(&mut s, &scene, &o);
    let (c2, k2) = ic_fill(&moved.report);
    assert_eq!(k2, records);
    assert!(c2 * 4 < computed, "{c2} of {computed} records recomputed");
    // the image with kept records: the mean of a fresh render of that view (cache noise)
    let fresh = render(&mut Session::new(), &scene, &o);
    let (a, b) = (mean_rgb(&moved.rgba), mean_rgb(&fresh.rgba));
    for c in 0..3 {
        assert!((a[c] / b[c] - 1.0).abs() < 0.03, "{a:?} vs {b:?}");
    }
    // any other edit drops them
    s.scene_changed();
    let after = render(&mut s, &scene, &o);
    assert_eq!(ic_fill(&after.report).1, 0);
    assert_eq!(s.stats.cache_resets, 1);
}

#[test]
fn a_session_render_is_cancelled_by_its_sink() {
    let scene = cornell();
    let mut s = Session::new();
    let o = opts("pt", 4096, json!({}));
    let mut events = 0;
    let out = s
        .render(&scene, &o, &mut |e| {
            events += matches!(e, Event::Progress { .. }) as u32;
            events < 2
        })
        .unwrap();
    assert_eq!(out.report["cancelled"], json!(true));
    assert!(out.report["spp"].as_u64().unwrap() < 4096);
    // the session renders again afterwards
    let again = render(&mut s, &scene, &opts("pt", 1, json!({})));
    assert_eq!(again.report["cancelled"], json!(false));
}

#[test]
fn a_scene_with_other_meshes_is_refused_by_name() {
    let mut s = Session::new();
    render(&mut s, &cornell(), &opts("pt", 1, json!({})));
    let err = s
        .render(&furnace(0.5, 0.5), &opts("pt", 1, json!({})), &mut |_| true)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("render session") && err.contains("new session"),
        "{err}"
    );
}

#[test]
fn ao_caching_keeps_its_records_too() {
    let mut scene = cornell();
    let o = opts("ao", 2, json!({"cache": true, "cache_rays": 64}));
    let mut s = Session::new();
    let first = render(&mut s, &scene, &o).report["method_stats"].clone();
    let again = render(&mut s, &scene, &o).report["method_stats"].clone();
    assert!(first["fill"]["computed"].as_u64().unwrap() > 20);
    assert_eq!(first["kept_records"], json!(0));
    assert_eq!(again["fill"]["computed"], json!(0));
    assert_eq!(again["kept_records"], first["records"]);
    scene
        .set_material(0, &json!({"base_color": [0.5, 0.5, 0.5]}))
        .unwrap();
    s.scene_changed();
    let after = render(&mut s, &scene, &o).report["method_stats"].clone();
    assert_eq!(after["kept_records"], json!(0));
}
