//! Irradiance caching (`ic`) and AO caching: gradients against analytic
//! irradiance, the octree against brute force, gradients and κ doing what
//! the lecture says, error against `pt` at equal rays, determinism, cache
//! files. Images are at most 64×64.

mod common;

use common::*;
use glam::{DMat4, DVec3, Vec3};
use penumbra::scene::{Mesh, Scene};
use serde_json::json;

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
