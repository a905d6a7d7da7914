//! Point-based GI (`pbgi`): the hemicube's exact pixel solid angles, the SH
//! projection of a disk, gathers against closed forms (inside a sphere of
//! uniform radiance, over an open plane), clusters against brute force,
//! the Cornell box against `pt`, light leaks through a thin wall, the
//! furnace with automatic bounces, AO, determinism. Images ≤ 64×64.

mod common;

use common::*;
use glam::{DMat4, Vec3};
use penumbra::point_cloud::raster::{FACES, Face, Layout, Raster, rect_cosine, rect_solid_angle};
use penumbra::point_cloud::{Density, GatherOptions, Gathers, PointCloud, gather, sh};
use penumbra::render::RenderScene;
use penumbra::scene::Scene;
use serde_json::json;
use std::f64::consts::PI;

fn lum(m: [f64; 3]) -> f64 {
    0.2126 * m[0] + 0.7152 * m[1] + 0.0722 * m[2]
}

fn opts(max_solid_angle: f32) -> GatherOptions {
    GatherOptions {
        max_solid_angle,
        what: Gathers::Radiance,
    }
}

#[test]
fn raster_solid_angles_are_exact() {
    for res in [2, 6, 12, 32] {
        let l = Layout::new(res);
        let sa: f64 = l.solid_angle.iter().map(|&x| x as f64).sum();
        let cw: f64 = l.cosine.iter().map(|&x| x as f64).sum();
        assert!((sa - 2.0 * PI).abs() < 1e-4, "res {res}: Σ Ω = {sa}");
        assert!((cw - PI).abs() < 1e-4, "res {res}: Σ Ω cos = {cw}");
        // each pixel's cosine weight lies between its solid angle times its extreme cosines
        for k in 0..l.len() {
            assert!(l.cosine[k] <= l.solid_angle[k] * 1.0001 && l.cosine[k] >= 0.0);
        }
    }
    // the whole cube: six full faces of a plane at unit distance
    let full = 6.0 * rect_solid_angle(-1.0, 1.0, -1.0, 1.0);
    assert!((full - 4.0 * PI).abs() < 1e-9, "cube {full}");
    // the cosine weights of the faces: top + 4 half sides = π, as a closed form
    let top = rect_cosine(Face::Top, -1.0, 1.0, -1.0, 1.0);
    let side = rect_cosine(Face::PosX, -1.0, 1.0, 0.0, 1.0);
    assert!((top + 4.0 * side - PI).abs() < 1e-9);
    assert_eq!(FACES.len(), 5);
}

#[test]
fn sh_of_one_disk_matches_its_projected_area() {
    let n = Vec3::new(0.3, -0.5, 0.8).normalize();
    let a = 0.7f32;
    let c = sh::disk_area(n, a);
    // RMS over the sphere (Fibonacci directions) against A·max(0, n·ω), relative to A
    let m = 4000;
    let (mut se, mut worst) = (0.0f64, 0.0f32);
    for i in 0..m {
        let z = 1.0 - 2.0 * (i as f32 + 0.5) / m as f32;
        let phi = i as f32 * 2.399_963;
        let r = (1.0 - z * z).sqrt();
        let w = Vec3::new(r * phi.cos(), r * phi.sin(), z);
        let err = sh::eval(&c, w) - a * n.dot(w).max(0.0);
        se += (err as f64).powi(2);
        worst = worst.max(err.abs());
    }
    let rms = (se / m as f64).sqrt() / a as f64;
    eprintln!("SH disk: rms error {:.4} A, worst {:.4} A", rms, worst / a);
    assert!(rms < 0.05, "rms {rms}");
    // the integral over the sphere is exact (l = 0): π A
    assert!(
        (c[0] * 0.282_094_8 * 4.0 * std::f32::consts::PI - std::f32::consts::PI * a).abs() < 1e-4
    );
}

fn sphere_scene(inward: bool) -> Scene {
    let mut s = Scene::new();
    s.add_material("shell", &json!({"base_color": [0.5, 0.5, 0.5]}))
        .unwrap();
    let m = s.add_mesh(uv_sphere("shell", 1.0, 64, 32, inward));
    s.add_instance(m, DMat4::IDENTITY, "shell").unwrap();
    s.set_camera(&look_at([0.0, 0.0, 0.0], [1.0, 0.2, 0.1], 70.0))
        .unwrap();
    s
}

/// The scene at 32×32 and its point cloud (radiance not lit) for `seed`.
fn cloud_of(scene: &Scene, seed: u64) -> (RenderScene<'_>, PointCloud) {
    let rs = RenderScene::build(scene, 32, 32);
    let density = Density {
        spacing_px: 2.0,
        max_points: 200_000,
    };
    let cloud = PointCloud::sample(&rs, density, seed);
    (rs, cloud)
}

#[test]
fn inside_a_sphere_of_uniform_radiance_gathers_it() {
    let scene = sphere_scene(true);
    let (rs, mut cloud) = cloud_of(&scene, 1);
    let b = 0.8f32;
    for s in &mut cloud.surfels {
        s.radiance = Vec3::splat(b);
    }
    cloud.refresh();
    let layout = Layout::new(12);
    let mut r = Raster::new(&layout);
    let cam = rs.camera.origin.as_vec3();
    for (p, n) in [
        (Vec3::ZERO, Vec3::Z),
        (
            Vec3::new(0.3, -0.2, 0.1),
            Vec3::new(1.0, 1.0, 0.0).normalize(),
        ),
        (Vec3::new(0.0, 0.0, -0.5), -Vec3::X),
    ] {
        let g = gather(&cloud, &layout, &mut r, (p - cam, n), opts(0.03));
        let got = g.e.x / std::f32::consts::PI;
        eprintln!(
            "sphere at {p}: E/π = {got} (B = {b}), occlusion {}, clusters {} disks {} exact {}",
            g.occlusion, g.clusters, g.disks, g.exact
        );
        assert!((got / b - 1.0).abs() < 0.01, "gathered {got}, B = {b}");
        assert!((g.occlusion - 1.0).abs() < 0.01);
    }
}

fn plane_scene() -> Scene {
    let mut s = Scene::new();
    s.add_material("white", &json!({"base_color": [0.8, 0.8, 0.8]}))
        .unwrap();
    let m = s.add_mesh(quad("floor", 2.0));
    s.add_instance(m, DMat4::IDENTITY, "floor").unwrap();
    s.add_light(
        "sun",
        &json!({"type": "distant", "direction": [0.3, 0.2, -1.0], "irradiance": [3.0, 3.0, 3.0]}),
    )
    .unwrap();
    s.set_camera(&look_at([0.0, -3.0, 2.0], [0.0, 0.0, 0.0], 50.0))
        .unwrap();
    s
}

#[test]
fn an_open_plane_gathers_nothing_and_is_unoccluded() {
    let scene = plane_scene();
    let out = render(&scene, "pbgi", 32, 32, 4, 1, 0, json!({"bounces": 1}));
    let m = &out.report["method_stats"];
    assert!(m["surfels"].as_u64().unwrap() > 100, "{m}");
    let (rs, mut cloud) = cloud_of(&scene, 1);
    for s in &mut cloud.surfels {
        s.radiance = Vec3::ONE;
    }
    cloud.refresh();
    let layout = Layout::new(12);
    let mut r = Raster::new(&layout);
    let cam = rs.camera.origin.as_vec3();
    for p in [
        Vec3::ZERO,
        Vec3::new(0.5, -0.7, 0.0),
        Vec3::new(1.9, 1.9, 0.0),
    ] {
        let g = gather(&cloud, &layout, &mut r, (p - cam, Vec3::Z), opts(0.03));
        assert_eq!(g.e, Vec3::ZERO, "at {p}");
        assert_eq!(g.occlusion, 0.0);
    }
    // point-based AO of the open plane is 1 (nothing occludes) wherever it is seen
    let ao = render(&scene, "pbgi", 32, 32, 1, 1, 0, json!({"mode": "ao"}));
    // (one sample per pixel: 0 where the camera ray escapes, else A)
    for px in ao.rgba.chunks_exact(4) {
        assert!(px[0] == 0.0 || (px[0] - 1.0).abs() < 1e-6, "AO {}", px[0]);
    }
}

#[test]
fn clusters_approach_brute_force_as_the_solid_angle_shrinks() {
    let scene = cornell_box(false);
    let (rs, mut cloud) = cloud_of(&scene, 3);
    for (i, s) in cloud.surfels.iter_mut().enumerate() {
        // a radiance that varies over the cloud
        s.radiance = Vec3::new((i % 7) as f32 * 0.2, (i % 3) as f32 * 0.5, 1.0);
    }
    cloud.refresh();
    let layout = Layout::new(12);
    let mut r = Raster::new(&layout);
    let cam = rs.camera.origin.as_vec3();
    let pts = [
        (Vec3::new(0.5, 0.5, 0.0), Vec3::Z),
        (Vec3::new(0.0, 0.3, 0.5), Vec3::X),
        (Vec3::new(0.5, 0.3, 1.0), -Vec3::Z),
    ];
    for (p, n) in pts {
        let q = (p - cam + n * 1e-4, n);
        let brute = gather(&cloud, &layout, &mut r, q, opts(0.0));
        assert_eq!(brute.clusters, 0);
        let mut errs = Vec::new();
        for sa in [0.1f32, 0.03, 0.01, 0.001] {
            let g = gather(&cloud, &layout, &mut r, q, opts(sa));
            errs.push(((g.e - brute.e).length() / brute.e.length()) as f64);
        }
        eprintln!("at {p}: relative error vs brute force for 0.1, 0.03, 0.01, 0.001: {errs:?}");
        assert!(errs[3] < 0.01, "{errs:?}");
        assert!(errs[3] <= errs[0] + 1e-6);
    }
}

#[test]
fn one_bounce_matches_pt_in_the_cornell_box() {
    for principled in [false, true] {
        let scene = cornell_box(principled);
        let pt = render(&scene, "pt", 48, 48, 256, 1, 0, json!({"max_depth": 3}));
        let pb = render(
            &scene,
            "pbgi",
            48,
            48,
            8,
            1,
            0,
            json!({"bounces": 1, "max_depth": 3}),
        );
        let (a, b) = (lum(mean_rgb(&pt.rgba)), lum(mean_rgb(&pb.rgba)));
        let m = &pb.report["method_stats"];
        eprintln!(
            "cornell (principled {principled}): pt {a:.5} pbgi {b:.5} ratio {:.4}; {m}",
            b / a
        );
        assert!((b / a - 1.0).abs() < 0.03, "pt {a} pbgi {b}");
        assert!(pb.rgba.iter().all(|x| x.is_finite()));
        assert_eq!(pb.report["stats"]["bad_samples"].as_u64().unwrap_or(0), 0);
    }
}

#[test]
fn automatic_bounces_match_pt_in_the_cornell_box() {
    let scene = cornell_box(false);
    let pt = render(&scene, "pt", 32, 32, 512, 1, 0, json!({}));
    let pb = render(&scene, "pbgi", 32, 32, 8, 1, 0, json!({}));
    let (a, b) = (lum(mean_rgb(&pt.rgba)), lum(mean_rgb(&pb.rgba)));
    let m = &pb.report["method_stats"];
    eprintln!(
        "cornell full GI: pt {a:.5} pbgi {b:.5} ratio {:.4}; bounces {} surfels {}",
        b / a,
        m["bounces"],
        m["surfels"]
    );
    assert!((b / a - 1.0).abs() < 0.02, "pt {a} pbgi {b}");
}

#[test]
fn a_closed_box_lit_outside_leaks_almost_nothing() {
    // a 1 m box (thin walls: single quads) over a large lit ground; the camera inside
    let mut s = Scene::new();
    s.add_material("white", &json!({"base_color": [0.8, 0.8, 0.8]}))
        .unwrap();
    let ground = [
        [-20.0, -20.0, -0.5],
        [20.0, -20.0, -0.5],
        [20.0, 20.0, -0.5],
        [-20.0, 20.0, -0.5],
    ];
    add(&mut s, "ground", &[ground], 0);
    add(
        &mut s,
        "box",
        &box_quads([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], true),
        0,
    );
    s.add_light(
        "sun",
        &json!({"type": "distant", "direction": [0.4, 0.3, -1.0], "irradiance": [5.0, 5.0, 5.0]}),
    )
    .unwrap();
    s.set_camera(&look_at([0.5, 0.1, 0.5], [0.5, 1.0, 0.3], 80.0))
        .unwrap();
    let out = render(&s, "pbgi", 32, 32, 4, 1, 0, json!({"bounces": 1}));
    let inside = lum(mean_rgb(&out.rgba));
    // the outside: lit ground and box radiance, seen from outside
    s.set_camera(&look_at([3.0, -3.0, 2.0], [0.5, 0.5, 0.3], 50.0))
        .unwrap();
    let outside = lum(mean_rgb(
        &render(&s, "pbgi", 32, 32, 4, 1, 0, json!({"bounces": 1})).rgba,
    ));
    eprintln!(
        "inside {inside:.6} outside {outside:.4}: leak {:.5}",
        inside / outside
    );
    assert!(outside > 0.1);
    assert!(
        inside < 0.005 * outside,
        "inside {inside}, outside {outside}"
    );
}

#[test]
fn automatic_bounces_converge_in_a_furnace() {
    let a = 0.8f32;
    let e = 0.5f32;
    let scene = furnace(a, e);
    let out = render(&scene, "pbgi", 16, 16, 4, 1, 0, json!({}));
    let got = mean_rgb(&out.rgba)[0];
    let want = (e / (1.0 - a)) as f64;
    let m = &out.report["method_stats"];
    eprintln!("furnace: {got} (want {want}); {m}");
    // every gather at a surfel on the curved shell loses a little coverage; the furnace
    // multiplies that by 1/(1 − a) = 5
    assert!((got / want - 1.0).abs() < 0.04, "{got} vs {want}");
    assert!(m["bounces"].as_u64().unwrap() > 10, "{m}");
}

#[test]
fn ao_is_comparable_with_ao() {
    let scene = cornell_box(false);
    let ao = render(&scene, "ao", 32, 32, 64, 1, 0, json!({}));
    let pb = render(&scene, "pbgi", 32, 32, 4, 1, 0, json!({"mode": "ao"}));
    let (a, b) = (mean_rgb(&ao.rgba)[0], mean_rgb(&pb.rgba)[0]);
    eprintln!("AO mean: ao {a:.4} pbgi {b:.4}");
    // measured −8 %: the splats and near disks are drawn grown (so a wall has no gaps to
    // leak through), which over-occludes at silhouettes — here the open front's edges
    assert!(b < a && (b / a - 1.0).abs() < 0.10, "ao {a} pbgi {b}");
}

#[test]
fn deterministic_across_thread_counts_with_debug_views() {
    let scene = cornell_box(true);
    let s = json!({"bounces": 2});
    let a = render(&scene, "pbgi", 24, 24, 2, 5, 1, s.clone());
    let b = render(&scene, "pbgi", 24, 24, 2, 5, 2, s);
    assert_eq!(a.rgba, b.rgba);
    for name in ["pbgi_points", "pbgi_level"] {
        let x = a
            .aovs
            .iter()
            .find(|v| v.0 == name)
            .unwrap_or_else(|| panic!("no {name}"));
        let y = b.aovs.iter().find(|v| v.0 == name).unwrap();
        assert_eq!(x.2, y.2, "{name}");
        assert!(
            x.2.iter().all(|v| v.is_finite()) && x.2.iter().any(|&v| v > 0.0),
            "{name}"
        );
    }
    assert!(a.rgba.iter().all(|x| x.is_finite()));
}
