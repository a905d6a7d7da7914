//! What each method can and cannot render (the lecture's quiz): caustics
//! through glass seen directly (L S+ D E) need light tracing; the pool floor
//! seen through water lit by a point light (L S D S E) is out of reach of
//! every method built from points and pinholes.

mod common;

use common::*;
use glam::DMat4;
use penumbra::scene::{Mesh, Scene};
use serde_json::json;

fn floor(s: &mut Scene, half: f32, mat: u32) {
    let mut m = quad("floor", half);
    m.material_ids = vec![mat; 2];
    let id = s.add_mesh(m);
    s.add_instance(id, DMat4::IDENTITY, "floor").unwrap();
}

/// A smooth sphere with per-vertex normals (radius r at c).
fn smooth_sphere(name: &str, r: f32, c: [f64; 3], mat: u32, s: &mut Scene) {
    let mut m = uv_sphere(name, r, 96, 48, false);
    let n: Vec<f32> = m
        .positions
        .iter()
        .flat_map(|p| (*p / r).to_array())
        .collect();
    m = Mesh::new(
        name,
        &m.positions
            .iter()
            .flat_map(|p| p.to_array())
            .collect::<Vec<_>>(),
        &m.indices.iter().flatten().copied().collect::<Vec<_>>(),
        Some(&n),
        None,
        None,
    )
    .unwrap();
    m.material_ids = vec![mat; m.indices.len()];
    let id = s.add_mesh(m);
    s.add_instance(id, translate(c), name).unwrap();
}

fn glass_sphere(light: serde_json::Value) -> Scene {
    let mut s = Scene::new();
    s.add_material("floor", &json!({"base_color": [0.7, 0.7, 0.7]}))
        .unwrap();
    s.add_material("glass", &json!({"type": "dielectric", "ior": 1.5}))
        .unwrap();
    floor(&mut s, 3.0, 0);
    smooth_sphere("ball", 0.5, [0.0, 0.0, 0.5], 1, &mut s);
    s.add_light("key", &light).unwrap();
    s.set_camera(&json!({"type": "pinhole", "fov": 40.0, "transform": [[1,0,0,0.4],[0,1,0,0],[0,0,1,3.0],[0,0,0,1]]})).unwrap();
    s
}

/// Pixels whose camera ray hits the floor first (depth beyond the sphere).
fn floor_mask(out: &penumbra::render::RenderOutput) -> Vec<bool> {
    let depth = &out.aovs.iter().find(|a| a.0 == "depth").unwrap().2;
    let albedo = &out.aovs.iter().find(|a| a.0 == "albedo").unwrap().2;
    depth
        .iter()
        .enumerate()
        .map(|(i, &d)| d > 2.6 && (albedo[3 * i] - 0.7).abs() < 1e-3)
        .collect()
}

fn masked_mean(img: &[f32], mask: &[bool]) -> f64 {
    let (mut s, mut n) = (0.0, 0);
    for (p, &m) in img.chunks_exact(4).zip(mask) {
        if m {
            s += p[0] as f64;
            n += 1;
        }
    }
    s / n.max(1) as f64
}

fn red(img: &[f32]) -> Vec<f64> {
    img.chunks_exact(4).map(|p| p[0] as f64).collect()
}

#[test]
fn glass_sphere_caustic_needs_light_tracing() {
    let s = glass_sphere(
        json!({"type": "point", "position": [-1.5, 0.0, 2.0], "intensity": [20, 20, 20]}),
    );
    let (w, h) = (48u32, 48u32);
    let seeds = 16; // t tails: with few seeds P(|t| > 3.29) is well above 1 %
    let mut lt = vec![Vec::new(); (w * h) as usize];
    let mut bd = vec![Vec::new(); (w * h) as usize];
    for k in 0..seeds {
        for (i, v) in red(&render(&s, "lt", w, h, 16, k, 0, json!({})).rgba)
            .into_iter()
            .enumerate()
        {
            lt[i].push(v);
        }
        for (i, v) in red(&render(&s, "bdpt", w, h, 16, 100 + k, 0, json!({})).rgba)
            .into_iter()
            .enumerate()
        {
            bd[i].push(v);
        }
    }
    let pt_out = render(&s, "pt", w, h, 128, 7, 0, json!({}));
    let pt = red(&pt_out.rgba);
    let floor_px = floor_mask(&pt_out);
    let mean = |v: &Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
    let lt_mean: Vec<f64> = lt.iter().map(mean).collect();
    // the caustic: pixels where light tracing sees far more than path tracing
    let caustic: Vec<usize> = (0..lt_mean.len())
        .filter(|&i| lt_mean[i] > 0.3 && lt_mean[i] > 20.0 * pt[i].max(1e-4))
        .collect();
    assert!(
        caustic.len() >= 10,
        "no caustic region found ({} pixels)",
        caustic.len()
    );
    let lt_c: f64 = caustic.iter().map(|&i| lt_mean[i]).sum();
    let pt_c: f64 = caustic.iter().map(|&i| pt[i]).sum();
    eprintln!(
        "caustic pixels {}, pt/lt there = {:.4}",
        caustic.len(),
        pt_c / lt_c
    );
    assert!(
        pt_c < 0.01 * lt_c,
        "pt sees {:.3}% of the caustic",
        100.0 * pt_c / lt_c
    );
    // lt and bdpt agree (z-test over seeds) on the floor seen directly (light
    // tracing cannot see the floor through the glass, nor the glass itself)
    let mut ok = 0;
    let mut tested = 0;
    for i in 0..lt.len() {
        if !floor_px[i] {
            continue;
        }
        tested += 1;
        let (ma, mb) = (mean(&lt[i]), mean(&bd[i]));
        let var = |v: &Vec<f64>, m: f64| {
            v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / ((v.len() - 1) * v.len()) as f64
        };
        let se = (var(&lt[i], ma) + var(&bd[i], mb)).sqrt();
        if (ma - mb).abs() <= 3.29 * se.max(1e-6) + 1e-6 {
            ok += 1;
        }
    }
    let frac = ok as f64 / tested as f64;
    eprintln!("lt vs bdpt |z| < 3.29 on {:.1}% of pixels", 100.0 * frac);
    assert!(
        frac >= 0.98,
        "lt and bdpt disagree: |z| < 3.29 on only {:.1}%",
        100.0 * frac
    );
    let (a, b) = (
        caustic.iter().map(|&i| mean(&lt[i])).sum::<f64>(),
        caustic.iter().map(|&i| mean(&bd[i])).sum::<f64>(),
    );
    assert!(
        (a / b - 1.0).abs() < 0.05,
        "caustic energy lt {a} vs bdpt {b}"
    );
}

#[test]
fn glass_sphere_small_light_all_methods_converge() {
    // a small sphere light instead of the point: pt can now hit it through the glass
    let s = glass_sphere(
        json!({"type": "sphere", "position": [-1.5, 0.0, 2.0], "radius": 0.1, "intensity": [20, 20, 20]}),
    );
    let (w, h) = (16u32, 16u32);
    // caustics of a small light through glass are heavy-tailed: over three seeds at these
    // budgets pt and bdpt agree within 2.2 % on the whole image and 4.1 % on the floor (at a
    // quarter of them, 5 %: the earlier 3 % bound held only at its seeds)
    let pt_out = render(&s, "pt", w, h, 8192, 1, 0, json!({}));
    let lt_out = render(&s, "lt", w, h, 4096, 2, 0, json!({}));
    let bd_out = render(&s, "bdpt", w, h, 2048, 3, 0, json!({}));
    let (pt, bd) = (mean_rgb(&pt_out.rgba)[0], mean_rgb(&bd_out.rgba)[0]);
    eprintln!("small light, whole image: pt {pt:.4} bdpt {bd:.4}");
    assert!((pt / bd - 1.0).abs() < 0.035, "pt {pt} vs bdpt {bd}");
    // light tracing cannot see through or into the glass (L ... S E): compare
    // all three on the floor seen directly
    let mask = floor_mask(&pt_out);
    let (pf, lf, bf) = (
        masked_mean(&pt_out.rgba, &mask),
        masked_mean(&lt_out.rgba, &mask),
        masked_mean(&bd_out.rgba, &mask),
    );
    eprintln!("small light, floor: pt {pf:.4} lt {lf:.4} bdpt {bf:.4}");
    assert!((pf / bf - 1.0).abs() < 0.05, "floor: pt {pf} vs bdpt {bf}");
    assert!((lf / bf - 1.0).abs() < 0.05, "floor: lt {lf} vs bdpt {bf}");
}

/// The lecture's pool: a diffuse basin (checker 0.8 / 0.5), water (smooth
/// dielectric, IOR 1.33) with gentle waves 0.2 m below the rim, a light
/// 2.5 m above the water, a pinhole camera looking at the floor through it.
fn pool(light: serde_json::Value) -> Scene {
    let mut s = Scene::new();
    s.add_material("light tile", &json!({"base_color": [0.8, 0.8, 0.8]}))
        .unwrap();
    s.add_material("dark tile", &json!({"base_color": [0.5, 0.5, 0.5]}))
        .unwrap();
    s.add_material("water", &json!({"type": "dielectric", "ior": 1.33}))
        .unwrap();
    // basin: floor 8x8 tiles + 4 walls 1.5 m, inward
    let (hw, depth) = (2.0f32, 1.5f32);
    let mut p = Vec::new();
    let mut idx = Vec::new();
    let mut mats = Vec::new();
    let mut quad_at = |a: [f32; 3],
                       b: [f32; 3],
                       c: [f32; 3],
                       d: [f32; 3],
                       m: u32,
                       p: &mut Vec<f32>,
                       idx: &mut Vec<u32>| {
        let base = (p.len() / 3) as u32;
        for v in [a, b, c, d] {
            p.extend_from_slice(&v);
        }
        idx.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
        mats.extend_from_slice(&[m, m]);
    };
    let n = 8;
    let t = 2.0 * hw / n as f32;
    for j in 0..n {
        for i in 0..n {
            let (x0, y0) = (-hw + i as f32 * t, -hw + j as f32 * t);
            quad_at(
                [x0, y0, 0.0],
                [x0 + t, y0, 0.0],
                [x0 + t, y0 + t, 0.0],
                [x0, y0 + t, 0.0],
                ((i + j) % 2) as u32,
                &mut p,
                &mut idx,
            );
        }
    }
    quad_at(
        [-hw, -hw, 0.0],
        [-hw, -hw, depth],
        [hw, -hw, depth],
        [hw, -hw, 0.0],
        0,
        &mut p,
        &mut idx,
    );
    quad_at(
        [hw, hw, 0.0],
        [hw, hw, depth],
        [-hw, hw, depth],
        [-hw, hw, 0.0],
        0,
        &mut p,
        &mut idx,
    );
    quad_at(
        [-hw, hw, 0.0],
        [-hw, hw, depth],
        [-hw, -hw, depth],
        [-hw, -hw, 0.0],
        0,
        &mut p,
        &mut idx,
    );
    quad_at(
        [hw, -hw, 0.0],
        [hw, -hw, depth],
        [hw, hw, depth],
        [hw, hw, 0.0],
        0,
        &mut p,
        &mut idx,
    );
    let basin = s.add_mesh(Mesh::new("basin", &p, &idx, None, None, Some(&mats)).unwrap());
    s.add_instance(basin, DMat4::IDENTITY, "basin").unwrap();
    // water: 128 x 128 grid, waves 2 cm, wavelength 0.5 m, 0.2 m below the rim
    let g = 128usize;
    let k = std::f32::consts::TAU / 0.5;
    let (mut wp, mut wn, mut wi) = (Vec::new(), Vec::new(), Vec::new());
    for j in 0..=g {
        for i in 0..=g {
            let x = -hw + 2.0 * hw * i as f32 / g as f32;
            let y = -hw + 2.0 * hw * j as f32 / g as f32;
            let z = depth - 0.2 + 0.02 * (k * x).sin() * (k * y).cos();
            wp.extend_from_slice(&[x, y, z]);
            let (dx, dy) = (
                0.02 * k * (k * x).cos() * (k * y).cos(),
                -0.02 * k * (k * x).sin() * (k * y).sin(),
            );
            let nrm = glam::Vec3::new(-dx, -dy, 1.0).normalize();
            wn.extend_from_slice(&nrm.to_array());
        }
    }
    for j in 0..g {
        for i in 0..g {
            let a = (j * (g + 1) + i) as u32;
            let b = a + 1;
            let c = a + (g + 1) as u32;
            let d = c + 1;
            wi.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    let mut water = Mesh::new("water", &wp, &wi, Some(&wn), None, None).unwrap();
    water.material_ids = vec![2; water.indices.len()];
    let wid = s.add_mesh(water);
    s.add_instance(wid, DMat4::IDENTITY, "water").unwrap();
    s.add_light("lamp", &light).unwrap();
    s.set_camera(&look_at([-0.4, -0.3, 3.6], [0.1, 0.1, 0.0], 45.0))
        .unwrap();
    s
}

#[test]
fn pool_floor_caustic_is_out_of_reach_with_a_point_light() {
    let intensity = 200.0 / (4.0 * std::f64::consts::PI); // 200 W
    let pos = [0.7, 0.4, 1.3 + 2.5];
    let point = pool(
        json!({"type": "point", "position": pos, "intensity": [intensity, intensity, intensity]}),
    );
    let sphere = pool(
        json!({"type": "sphere", "position": pos, "radius": 0.05, "intensity": [intensity, intensity, intensity]}),
    );
    let (w, h) = (24u32, 24u32);
    let pt_point = mean_rgb(&render(&point, "pt", w, h, 64, 1, 0, json!({})).rgba)[0];
    let bd_point = mean_rgb(&render(&point, "bdpt", w, h, 64, 2, 0, json!({})).rgba)[0];
    let bd_sphere = mean_rgb(&render(&sphere, "bdpt", w, h, 256, 3, 0, json!({})).rgba)[0];
    eprintln!(
        "pool floor mean: point light pt {pt_point:.4} bdpt {bd_point:.4}; sphere light bdpt {bd_sphere:.4}"
    );
    // With the point light no strategy samples L S D S E (the D vertex is
    // fixed by a delta at both ends); bdpt keeps the light that reached the
    // floor from the walls under water (L S D D S E, by connecting two
    // diffuse vertices under the water), pt cannot even sample that (its
    // shadow rays stop at the water).
    assert!(pt_point < bd_point, "pt {pt_point} vs bdpt {bd_point}");
    // with a 5 cm sphere light of the same power the caustic carries most of the floor's light
    assert!(
        bd_sphere > 3.0 * bd_point,
        "sphere {bd_sphere} vs point {bd_point}"
    );
}
