//! Issue #20, part 4: the stress suite. Every method on hard scenes — tiny and huge scales,
//! far from the origin, grazing cameras, coplanar faces, slivers, a closed box of albedo 1
//! with unbounded depth, glass of IOR 1, 1.0001 and 10, roughness 0 and 1e-4, lights of
//! radius 0 and 1e-6 and of power 1e12, sun angles 0 and 180°, a 1×1 and a NaN
//! environment map, fields of view 0.01° and 179°, 1×1 images: no panic, no NaN/Inf pixel,
//! the furnace's analytic answer where the method is unbiased, time and memory reported.
//!
//! `cargo test --test stress` runs a fast subset (every case with pt, the furnace cases with
//! every method); `PENUMBRA_STRESS=full` (`make stress`) runs every method on every case
//! and prints the table that README shows.

mod common;

use common::{cornell, furnace, look_at, translate};
use penumbra::render::{RenderOptions, render};
use penumbra::scene::Scene;
use penumbra::texture::Texture;
use serde_json::{Value, json};

const METHODS: [&str; 11] = [
    "pt", "lt", "bdpt", "pm", "ppm", "sppm", "ic", "ao", "pbgi", "vpl", "mlt",
];

/// Small settings for each method: equal work, a second at most per render.
fn settings(method: &str) -> Value {
    match method {
        "pm" => json!({"photons": 20000, "caustic_photons": 20000, "gather_rays": 4}),
        "ppm" | "sppm" => json!({"photons_per_pass": 5000}),
        "ic" => json!({"rays": 64}),
        "pbgi" => json!({"max_points": 300, "light_samples": 4}),
        "vpl" => json!({"vpls": 16}),
        "mlt" => json!({"bootstrap": 2000, "chains": 16}),
        _ => json!({}),
    }
}

/// The scene transformed by `m` (instances, lights' positions are not moved: the cases
/// below move whole scenes built from meshes and an emissive material).
fn moved(mut s: Scene, m: glam::DMat4, cam: Value) -> Scene {
    for i in &mut s.instances {
        i.transform = m * i.transform;
    }
    s.set_camera(&cam).unwrap();
    s
}

fn scaled_furnace(k: f64) -> Scene {
    let s = furnace(0.5, 1.0);
    let cam = look_at([0.0, 0.0, 0.0], [k, 0.2 * k, 0.1 * k], 70.0);
    moved(s, glam::DMat4::from_scale(glam::DVec3::splat(k)), cam)
}

fn far_furnace(d: f64) -> Scene {
    let s = furnace(0.5, 1.0);
    let cam = look_at([d, -d, d], [d + 1.0, -d + 0.2, d + 0.1], 70.0);
    moved(s, translate([d, -d, d]), cam)
}

fn cornell_with_camera(cam: Value) -> Scene {
    let mut s = cornell();
    s.set_camera(&cam).unwrap();
    s
}

fn cornell_plus(name: &str, mat: Value, mesh: penumbra::scene::Mesh) -> Scene {
    let mut s = cornell();
    let id = s.add_material(name, &mat).unwrap() as u32;
    let n = mesh.indices.len();
    let mut mesh = mesh;
    mesh.material_ids = vec![id; n];
    let m = s.add_mesh(mesh);
    s.add_instance(m, glam::DMat4::IDENTITY, name).unwrap();
    s
}

fn glass_sphere(ior: f64, roughness: f64) -> Scene {
    let mut sphere = common::uv_sphere("ball", 0.2, 24, 12, false);
    for p in &mut sphere.positions {
        *p += glam::Vec3::new(0.5, 0.5, 0.5);
    }
    let mat = json!({"type": "dielectric", "ior": ior, "roughness": roughness});
    cornell_plus("glass", mat, sphere)
}

fn with_light(light: Value) -> Scene {
    let mut s = cornell();
    s.add_light("extra", &light).unwrap();
    s
}

fn with_environment(w: usize, h: usize, nan: bool) -> Scene {
    let mut s = cornell();
    let mut data = vec![0.5f32; w * h * 3];
    if nan {
        data[0] = f32::NAN;
        data[w * h * 3 / 2] = f32::INFINITY;
    }
    let t = s.add_texture(Texture::new("sky", w, h, 3, data, "repeat").unwrap());
    s.set_environment(&json!({"color": [1, 1, 1], "texture": t}))
        .unwrap();
    s
}

/// (name, scene, image size, analytic mean radiance if any)
type Case = (&'static str, Scene, (u32, u32), Option<f64>);

fn cases(full: bool) -> Vec<Case> {
    let quads = |q: &[[[f32; 3]; 4]]| common::quads_mesh("extra", q);
    let diffuse = json!({"base_color": [0.5, 0.5, 0.5]});
    let mut v = vec![
        ("furnace 1e-5 m", scaled_furnace(1e-5), (8, 8), Some(2.0)),
        ("furnace 1e5 m", scaled_furnace(1e5), (8, 8), Some(2.0)),
        (
            "furnace 1e7 m from the origin",
            far_furnace(1e7),
            (8, 8),
            Some(2.0),
        ),
        (
            "closed box albedo 1, unbounded depth",
            {
                let mut s = furnace(1.0, 0.0);
                s.add_light(
                    "bulb",
                    &json!({"type": "point", "position": [0.1, 0, 0], "intensity": [1, 1, 1]}),
                )
                .unwrap();
                s
            },
            (8, 8),
            None,
        ),
        (
            "grazing camera",
            cornell_with_camera(look_at([0.5, -1.0, 0.001], [0.5, 1.0, 0.0], 40.0)),
            (8, 8),
            None,
        ),
        (
            "fov 0.01°",
            cornell_with_camera(look_at([0.5, -1.0, 0.5], [0.5, 1.0, 0.5], 0.01)),
            (8, 8),
            None,
        ),
        // 179° itself is refused ("must be in (0, 179) degrees")
        (
            "fov 178.9°",
            cornell_with_camera(look_at([0.5, 0.05, 0.5], [0.5, 1.0, 0.5], 178.9)),
            (8, 8),
            None,
        ),
        ("1x1 image", cornell(), (1, 1), None),
        (
            "coplanar faces",
            cornell_plus(
                "coplanar",
                diffuse.clone(),
                quads(&[[
                    [0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0],
                    [1.0, 1.0, 0.0],
                    [0.0, 1.0, 0.0],
                ]]),
            ),
            (8, 8),
            None,
        ),
        (
            "overlapping and crossing faces",
            cornell_plus(
                "overlap",
                diffuse.clone(),
                quads(&[
                    [
                        [0.2, 0.2, 0.3],
                        [0.8, 0.2, 0.3],
                        [0.8, 0.8, 0.3],
                        [0.2, 0.8, 0.3],
                    ],
                    // the same plane, half over the first
                    [
                        [0.5, 0.2, 0.3],
                        [0.9, 0.2, 0.3],
                        [0.9, 0.8, 0.3],
                        [0.5, 0.8, 0.3],
                    ],
                    // through both
                    [
                        [0.2, 0.5, 0.1],
                        [0.8, 0.5, 0.1],
                        [0.8, 0.5, 0.5],
                        [0.2, 0.5, 0.5],
                    ],
                ]),
            ),
            (8, 8),
            None,
        ),
        (
            "mirror roughness 0",
            cornell_plus(
                "mirror",
                json!({"type": "principled", "base_color": [0.9, 0.9, 0.9], "metallic": 1.0, "roughness": 0.0}),
                quads(&[[
                    [0.2, 0.2, 0.3],
                    [0.8, 0.2, 0.3],
                    [0.8, 0.8, 0.3],
                    [0.2, 0.8, 0.3],
                ]]),
            ),
            (8, 8),
            None,
        ),
        (
            "mirror roughness 1e-4",
            cornell_plus(
                "mirror",
                json!({"type": "principled", "base_color": [0.9, 0.9, 0.9], "metallic": 1.0, "roughness": 1e-4}),
                quads(&[[
                    [0.2, 0.2, 0.3],
                    [0.8, 0.2, 0.3],
                    [0.8, 0.8, 0.3],
                    [0.2, 0.8, 0.3],
                ]]),
            ),
            (8, 8),
            None,
        ),
        (
            "sliver of aspect 1e7",
            cornell_plus(
                "sliver",
                diffuse.clone(),
                quads(&[[
                    [0.0, 0.5, 0.2],
                    [1.0, 0.5, 0.2],
                    [1.0, 0.5 + 1e-7, 0.2],
                    [0.0, 0.5 + 1e-7, 0.2],
                ]]),
            ),
            (8, 8),
            None,
        ),
        ("glass IOR 1.0", glass_sphere(1.0, 0.0), (8, 8), None),
        ("glass IOR 1.0001", glass_sphere(1.0001, 0.0), (8, 8), None),
        ("glass IOR 10", glass_sphere(10.0, 0.0), (8, 8), None),
        (
            "glass roughness 1e-4",
            glass_sphere(1.5, 1e-4),
            (8, 8),
            None,
        ),
        // a sphere of radius 0 is refused ("give 'intensity' for a point light"): the point light
        (
            "light of radius 0 (point)",
            with_light(
                json!({"type": "point", "position": [0.5, 0.5, 0.9], "intensity": [1, 1, 1]}),
            ),
            (8, 8),
            None,
        ),
        (
            "sphere light radius 1e-6",
            with_light(
                json!({"type": "sphere", "position": [0.5, 0.5, 0.9], "radius": 1e-6, "radiance": [1e9, 1e9, 1e9]}),
            ),
            (8, 8),
            None,
        ),
        (
            "point light of 1e12 W/sr",
            with_light(
                json!({"type": "point", "position": [0.5, 0.5, 0.9], "intensity": [1e12, 1e12, 1e12]}),
            ),
            (8, 8),
            None,
        ),
        (
            "sun angle 0",
            with_light(
                json!({"type": "sun", "direction": [0.1, 0.2, -1], "irradiance": [3, 3, 3], "angle": 0.0}),
            ),
            (8, 8),
            None,
        ),
        (
            "sun angle 180°",
            with_light(
                json!({"type": "sun", "direction": [0.1, 0.2, -1], "irradiance": [3, 3, 3], "angle": std::f64::consts::PI}),
            ),
            (8, 8),
            None,
        ),
        (
            "environment 1x1",
            with_environment(1, 1, false),
            (8, 8),
            None,
        ),
        (
            "environment with NaN/Inf texels",
            with_environment(8, 4, true),
            (8, 8),
            None,
        ),
    ];
    if full {
        v.push((
            "environment 4096x2048",
            with_environment(4096, 2048, false),
            (8, 8),
            None,
        ));
        // 134M texels (1.6 GB of RGB), two of them non-finite
        v.push((
            "environment 16384x8192 with NaN texels",
            with_environment(16384, 8192, true),
            (8, 8),
            None,
        ));
    }
    // PENUMBRA_STRESS_CASE: only the cases whose name contains it
    if let Ok(only) = std::env::var("PENUMBRA_STRESS_CASE") {
        v.retain(|c| c.0.contains(only.as_str()));
    }
    v
}

struct Row {
    case: &'static str,
    method: &'static str,
    outcome: String,
    mean: f64,
    secs: f64,
    peak_mb: f64,
}

fn run(
    case: &'static str,
    scene: &Scene,
    size: (u32, u32),
    analytic: Option<f64>,
    method: &'static str,
) -> Row {
    let o = RenderOptions {
        method: method.into(),
        spp: Some(4),
        // whichever comes first: a case that makes a phase explode (photons bouncing 1024
        // times in a closed box of albedo 1) is held by the budget
        time: Some(10.0),
        width: size.0,
        height: size.1,
        threads: 2,
        seed: 1,
        settings: settings(method).as_object().cloned().unwrap_or_default(),
        ..Default::default()
    };
    let t0 = std::time::Instant::now();
    let out = match render(scene, &o, &mut |_| true) {
        Ok(o) => o,
        Err(e) => {
            // a clear refusal is fine (lt cannot see through glass...); a panic is not
            let m = e.to_string();
            assert!(!m.contains("internal error"), "{case} / {method}: {m}");
            return Row {
                case,
                method,
                outcome: format!("refused: {}", m.chars().take(60).collect::<String>()),
                mean: f64::NAN,
                secs: 0.0,
                peak_mb: 0.0,
            };
        }
    };
    let secs = t0.elapsed().as_secs_f64();
    let bad = out.rgba.iter().position(|v| !v.is_finite());
    assert!(
        bad.is_none(),
        "{case} / {method}: NaN/Inf pixel value at {bad:?}"
    );
    let r = &out.report;
    assert!(r["seconds"]["total"].as_f64().is_some() && r["memory_peak_bytes"].as_u64().is_some());
    let mean = out
        .rgba
        .chunks_exact(4)
        .map(|p| (p[0] + p[1] + p[2]) as f64 / 3.0)
        .sum::<f64>()
        / (out.rgba.len() / 4) as f64;
    let mut outcome = "ok".to_string();
    if let Some(a) = analytic {
        // the furnace: L = e / (1 - a) = 2 everywhere; unbiased methods within 15 % at
        // 4 spp on 8x8 (measured within 6 %), biased ones within 40 %
        let tol = if matches!(method, "pt" | "bdpt" | "lt" | "mlt") {
            0.15
        } else {
            0.4
        };
        let ao = method == "ao"; // ambient occlusion of a closed sphere: 0
        if !ao {
            assert!(
                (mean / a - 1.0).abs() < tol,
                "{case} / {method}: mean {mean}, analytic {a}"
            );
        }
        outcome = format!("ok, mean {:.3} (analytic {a})", mean);
    }
    Row {
        case,
        method,
        outcome,
        mean,
        secs,
        peak_mb: r["memory_peak_bytes"].as_u64().unwrap() as f64 / 1e6,
    }
}

#[test]
fn stress() {
    let full = std::env::var("PENUMBRA_STRESS").is_ok_and(|v| v == "full");
    let mut rows = Vec::new();
    for (case, scene, size, analytic) in cases(full) {
        for m in METHODS {
            if full || m == "pt" || analytic.is_some() {
                rows.push(run(case, &scene, size, analytic, m));
            }
        }
    }
    println!("| case | method | result | mean | s | peak MB |\n|---|---|---|---:|---:|---:|");
    for r in &rows {
        println!(
            "| {} | {} | {} | {:.4} | {:.2} | {:.1} |",
            r.case, r.method, r.outcome, r.mean, r.secs, r.peak_mb
        );
    }
    // a 16384 x 16384 image is refused before anything is allocated (at most 2^27 pixels)
    let o = RenderOptions {
        width: 16384,
        height: 16384,
        ..Default::default()
    };
    let e = render(&cornell(), &o, &mut |_| true)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("16384x16384"), "{e}");
}
