//! Irradiance caching (`ic`) and AO caching: gradients against analytic
//! irradiance, the octree against brute force, gradients and κ doing what
//! the lecture says, error against `pt` at equal rays, determinism, cache
//! files. Images are at most 64×64.

mod common;

use common::*;
use glam::{DMat4, DVec3, Vec3};
use penumbra::integrators::ic::{self, IcParams, cache::Cache, record::Record};
use penumbra::render::RenderScene;
use penumbra::sampling::hash::Pcg32;
use penumbra::scene::{Mesh, Scene};
use serde_json::json;
use std::sync::OnceLock;

/// Quads (4 corners each, CCW seen from the side they face) as one mesh.
fn quads_mesh(name: &str, quads: &[[[f32; 3]; 4]]) -> Mesh {
    let mut p = Vec::new();
    let mut idx = Vec::new();
    for q in quads {
        let b = (p.len() / 3) as u32;
        for c in q {
            p.extend_from_slice(c);
        }
        idx.extend_from_slice(&[b, b + 1, b + 2, b, b + 2, b + 3]);
    }
    Mesh::new(name, &p, &idx, None, None, None).unwrap()
}

/// An axis-aligned box's quads, facing out (or in for a room).
fn box_quads(lo: [f32; 3], hi: [f32; 3], inward: bool) -> Vec<[[f32; 3]; 4]> {
    let [x0, y0, z0] = lo;
    let [x1, y1, z1] = hi;
    let mut q = vec![
        [[x0, y0, z0], [x0, y1, z0], [x1, y1, z0], [x1, y0, z0]], // -z
        [[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], // +z
        [[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], // -y
        [[x0, y1, z0], [x0, y1, z1], [x1, y1, z1], [x1, y1, z0]], // +y
        [[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]], // -x
        [[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]], // +x
    ];
    if inward {
        for f in &mut q {
            f.reverse();
        }
    }
    q
}

fn add(s: &mut Scene, name: &str, quads: &[[[f32; 3]; 4]], mat: u32) {
    let mut m = quads_mesh(name, quads);
    m.material_ids = vec![mat; m.indices.len()];
    let id = s.add_mesh(m);
    s.add_instance(id, DMat4::IDENTITY, name).unwrap();
}

/// A Cornell-like box (1 m, Z up): white, red and green walls, two blocks,
/// a 0.25 m square emitter under the ceiling.
fn cornell() -> Scene {
    let mut s = Scene::new();
    s.add_material("white", &json!({"base_color": [0.73, 0.71, 0.68]}))
        .unwrap();
    s.add_material("red", &json!({"base_color": [0.63, 0.065, 0.05]}))
        .unwrap();
    s.add_material("green", &json!({"base_color": [0.14, 0.45, 0.09]}))
        .unwrap();
    s.add_material(
        "light",
        &json!({"base_color": [0.0, 0.0, 0.0], "emission": [17.0, 12.0, 4.0]}),
    )
    .unwrap();
    let room = box_quads([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], true);
    // faces: 0 floor, 1 ceiling, 2 front (y=0, open), 3 back, 4 left (x=0), 5 right
    add(
        &mut s,
        "floor_ceiling_back",
        &[room[0], room[1], room[3]],
        0,
    );
    add(&mut s, "left", &[room[4]], 1);
    add(&mut s, "right", &[room[5]], 2);
    add(
        &mut s,
        "short",
        &box_quads([0.55, 0.15, 0.0], [0.85, 0.45, 0.3], false),
        0,
    );
    add(
        &mut s,
        "tall",
        &box_quads([0.15, 0.5, 0.0], [0.45, 0.8, 0.6], false),
        0,
    );
    let l = [
        [0.375, 0.375, 0.999],
        [0.375, 0.625, 0.999],
        [0.625, 0.625, 0.999],
        [0.625, 0.375, 0.999],
    ];
    add(&mut s, "light", &[l], 3);
    s.set_camera(&look_at([0.5, -1.3, 0.5], [0.5, 0.5, 0.5], 40.0))
        .unwrap();
    s
}

fn rel_mse(img: &[f32], reference: &[f32]) -> f64 {
    penumbra::metrics::error_metrics(img, reference, 4).unwrap()["rel_mse"]
        .as_f64()
        .unwrap()
}

#[test]
#[ignore]
fn explore_cornell() {
    let s = cornell();
    let t = std::time::Instant::now();
    let reference = render(&s, "pt", 48, 48, 1024, 99, 0, json!({}));
    println!("ref {:?}", t.elapsed());
    for spp in [16u32, 64, 256] {
        let o = render(&s, "pt", 48, 48, spp, 1, 0, json!({}));
        println!(
            "pt spp {spp} rays {} rel_mse {:.5} mean {:?}",
            o.report["rays"]["total"],
            rel_mse(&o.rgba, &reference.rgba),
            mean_rgb(&o.rgba)
        );
    }
    let cfgs: Vec<serde_json::Value> = std::env::var("IC_CFGS")
        .unwrap_or("[{}]".into())
        .parse::<serde_json::Value>()
        .unwrap()
        .as_array()
        .unwrap()
        .clone();
    for c in cfgs {
        let t = std::time::Instant::now();
        let sec = c.to_string();
        let (rays, kappa) = (0, 0);
        let o = render(&s, "ic", 48, 48, 4, 1, 0, c);
        println!(
            "ic {sec} {rays} k{kappa}: rays {} rel_mse {:.5} mean {:?} {:?} stats {}",
            o.report["rays"]["total"],
            rel_mse(&o.rgba, &reference.rgba),
            mean_rgb(&o.rgba),
            t.elapsed(),
            o.report["method_stats"]
        );
    }
    println!("ref mean {:?}", mean_rgb(&reference.rgba));
}

// ---------------------------------------------------------------- gradients

/// Irradiance at p (normal n) from a uniformly emitting polygon of radiance
/// `le` fully above p's horizon (Lambert's formula).
fn polygon_irradiance(poly: &[DVec3], le: f64, p: DVec3, n: DVec3) -> f64 {
    let mut s = 0.0;
    for i in 0..poly.len() {
        let a = (poly[i] - p).normalize();
        let b = (poly[(i + 1) % poly.len()] - p).normalize();
        let theta = a.dot(b).clamp(-1.0, 1.0).acos();
        s += theta * a.cross(b).normalize().dot(n);
    }
    0.5 * le * s.abs()
}

/// One emitting quad (radiance 5, facing down) at z = 1 over x ∈ [0.2, 1.4],
/// y ∈ [-0.3, 0.5]; nothing else.
fn emitter_scene() -> (Scene, Vec<DVec3>) {
    let mut s = Scene::new();
    s.add_material(
        "lamp",
        &json!({"base_color": [0.0, 0.0, 0.0], "emission": [5.0, 5.0, 5.0]}),
    )
    .unwrap();
    let c = [
        [0.2f32, -0.3, 1.0],
        [0.2, 0.5, 1.0],
        [1.4, 0.5, 1.0],
        [1.4, -0.3, 1.0],
    ]; // CCW seen from below: faces -Z
    add(&mut s, "lamp", &[c], 0);
    s.set_camera(&look_at([0.0, -3.0, 0.5], [0.0, 0.0, 0.5], 40.0))
        .unwrap();
    let poly = c
        .iter()
        .map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64))
        .collect();
    (s, poly)
}

#[test]
fn gradients_match_central_differences_of_analytic_irradiance() {
    let (scene, poly) = emitter_scene();
    let rs = RenderScene::build(&scene, 64, 64);
    let params = IcParams {
        rays: 12800, // 64 × 200
        secondary: "direct".into(),
        count_emission: true,
        ..Default::default()
    };
    // render space is world space shifted to the camera
    let origin = rs.camera.origin;
    for (pw, nw) in [
        (DVec3::new(0.0, 0.0, 0.0), DVec3::Z),
        (
            DVec3::new(0.3, 0.2, 0.1),
            DVec3::new(0.3, -0.2, 1.0).normalize(),
        ),
    ] {
        let p = (pw - origin).as_vec3();
        let rec = ic::record_at(&rs, &params, p, nw.as_vec3(), 3).unwrap();
        let e_ref = polygon_irradiance(&poly, 5.0, pw, nw);
        let e = rec.e.x as f64;
        assert!(
            (e - e_ref).abs() < 0.01 * e_ref,
            "E {e} vs analytic {e_ref}"
        );
        // tangent axes
        let t1 = nw.any_orthonormal_vector();
        let t2 = nw.cross(t1);
        let h = 1e-4;
        let mut gt_ref = DVec3::ZERO;
        let mut gr_ref = DVec3::ZERO;
        for a in [t1, t2] {
            let dt = (polygon_irradiance(&poly, 5.0, pw + a * h, nw)
                - polygon_irradiance(&poly, 5.0, pw - a * h, nw))
                / (2.0 * h);
            gt_ref += a * dt;
            // rotation about a by ±h: n' = n + h (a × n)
            let rot = |s: f64| (nw + a.cross(nw) * s).normalize();
            let dr = (polygon_irradiance(&poly, 5.0, pw, rot(h))
                - polygon_irradiance(&poly, 5.0, pw, rot(-h)))
                / (2.0 * h);
            gr_ref += a * dr;
        }
        let tangent = |g: Vec3| {
            let g = g.as_dvec3();
            g - nw * g.dot(nw)
        };
        for (name, g, r) in [
            ("translation", tangent(rec.grad_t[0]), gt_ref),
            ("rotation", tangent(rec.grad_r[0]), gr_ref),
        ] {
            let rel = (g - r).length() / r.length();
            let cos = g.dot(r) / (g.length() * r.length());
            println!("{name} at {pw}: {g} vs {r}: rel {rel:.4} cos {cos:.5}");
            assert!(rel <= 0.15, "{name} gradient rel error {rel}");
            assert!(cos >= 0.95, "{name} gradient direction cosine {cos}");
        }
    }
}

// ------------------------------------------------------------------- octree

#[test]
fn octree_finds_exactly_the_records_brute_force_finds() {
    let mut rng = Pcg32::new(11, 3);
    let mut u = || rng.next_f32();
    for kappa in [0.5f32, 1.0, 3.0] {
        let mut cache = Cache::new(Vec3::ZERO, 1.0, kappa, true, kappa == 1.0);
        let mut dirs = Vec::new();
        for _ in 0..800 {
            let p = Vec3::new(u(), u(), u()) * 2.0 - 1.0;
            let n = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5).normalize_or(Vec3::Z);
            dirs.push(n);
            // radii over three orders of magnitude
            let r = 0.002 * 10f32.powf(3.0 * u());
            cache.insert(Record {
                p,
                n,
                r,
                r_min: 0.001,
                r_max: 0.5,
                e: Vec3::ONE,
                grad_t: [Vec3::ZERO; 3],
                grad_r: [Vec3::ZERO; 3],
            });
        }
        let (mut nonempty, mut total) = (0, 0);
        for i in 0..4000 {
            // queries near records (normals close to theirs) and anywhere
            let (p, n) = if i % 2 == 0 {
                let r = &cache.records[i / 2 % cache.len()];
                let off = Vec3::new(u() - 0.5, u() - 0.5, u() - 0.5) * r.reach(kappa) * 2.5;
                // mostly in the tangent plane (the behind test rejects the rest)
                let off = off - r.n * off.dot(r.n) * 0.95;
                (
                    r.p + off,
                    (r.n + Vec3::new(u(), u(), u()) * 0.05).normalize(),
                )
            } else {
                (Vec3::new(u(), u(), u()) * 2.0 - 1.0, dirs[i % dirs.len()])
            };
            let a = cache.usable_records(p, n);
            let b = cache.usable_records_brute_force(p, n);
            assert_eq!(a, b, "query {i} at {p} {n}");
            total += a.len();
            nonempty += (!a.is_empty()) as usize;
        }
        assert!(
            nonempty > 800 && total > nonempty,
            "queries must hit records: {nonempty} {total}"
        );
    }
}
