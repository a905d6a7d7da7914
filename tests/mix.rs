//! Shader mixes (Mix Shader, Add Shader, Transparent): materials `mix` / `add` /
//! `transparent`. The BSDF-level identities (split, chi-square, delta / smooth) of mixes are
//! in tests/bsdf_split.rs; here: the material dicts, white furnaces, linearity of a render in
//! the mix factor, a per-hit factor from a node program, nested mixes, coverage.

mod common;

use common::*;
use penumbra::bsdf::Bsdf;
use penumbra::scene::{Material, Scene};
use serde_json::{Value, json};

fn err(mat: Value) -> String {
    Material::from_dict("blend", &mat)
        .err()
        .unwrap()
        .to_string()
}

#[test]
fn dicts_and_errors() {
    let m = Material::from_dict(
        "m",
        &json!({"type": "mix", "fac": 0.25, "shaders": [{"type": "diffuse"}, {"type": "conductor"}]}),
    )
    .unwrap();
    let Bsdf::Mix(mix) = &m.bsdf else {
        panic!("not a mix: {:?}", m.bsdf)
    };
    let w: Vec<f32> = mix.parts().iter().map(|p| p.0).collect();
    assert_eq!(w, vec![0.75, 0.25]);
    assert!(m.is_static());
    // fac 0 / 1 is the leaf itself
    let m = Material::from_dict(
        "m",
        &json!({"type": "mix", "fac": 1.0, "shaders": [{"type": "diffuse"}, {"type": "diffuse", "base_color": [0.1, 0.2, 0.3]}]}),
    )
    .unwrap();
    assert_eq!(
        m.bsdf,
        Bsdf::Lambert {
            albedo: glam::Vec3::new(0.1, 0.2, 0.3)
        }
    );
    // nested mixes flatten with multiplied weights
    let m = Material::from_dict(
        "m",
        &json!({"type": "add", "shaders": [{"type": "diffuse"},
            {"type": "mix", "fac": 0.5, "shaders": [{"type": "conductor"}, {"type": "dielectric"}]}]}),
    )
    .unwrap();
    let Bsdf::Mix(mix) = &m.bsdf else { panic!() };
    let w: Vec<f32> = mix.parts().iter().map(|p| p.0).collect();
    assert_eq!(w, vec![1.0, 0.5, 0.5]);
    assert!(m.bsdf.has_dielectric());
    // errors name the material and the shader
    let e = err(json!({"type": "mix", "shaders": [{"type": "diffuse"}]}));
    assert!(e.contains("\"blend\"") && e.contains("two"), "{e}");
    let e = err(json!({"type": "mix", "shaders": [{"type": "diffuse"}, {"type": "wood"}]}));
    assert!(e.contains("blend/shader 1") && e.contains("wood"), "{e}");
    let e = err(json!({"type": "add", "fac": 0.2, "shaders": [{}, {}]}));
    assert!(e.contains("fac"), "{e}");
    let e = err(json!({"type": "mix", "base_color": [1, 1, 1], "shaders": [{}, {}]}));
    assert!(e.contains("base_color"), "{e}");
    let e = err(json!({"type": "mix", "shaders": [{"alpha": 0.5}, {}]}));
    assert!(e.contains("alpha"), "{e}");
    // a per-hit factor over an emissive leaf emits per point (tests/emission_program.rs)
    let m = Material::from_dict(
        "blend",
        &json!({"type": "mix", "shaders": [{"emission": [1, 1, 1]}, {}],
        "nodes": [{"type": "tex_checker"}], "inputs": {"fac": [0, "fac"]}}),
    )
    .unwrap();
    assert!(m.is_emissive() && m.has_shaded_emission());
}

/// An inward sphere of material `mat`: every pixel converges to e / (1 − a).
fn furnace_of(mat: Value) -> Scene {
    let mut s = Scene::new();
    s.add_material("shell", &mat).unwrap();
    let m = s.add_mesh(uv_sphere("shell", 1.0, 48, 24, true));
    s.add_instance(m, glam::DMat4::IDENTITY, "shell").unwrap();
    s.set_camera(&look_at([0.0, 0.0, 0.0], [1.0, 0.2, 0.1], 70.0))
        .unwrap();
    s
}

#[test]
fn white_furnaces_of_mix_and_add() {
    // mix 0.25: a = 0.75·0.8 + 0.25·0.4 = 0.7, e = 0.75·1 → L = 2.5
    let mix = json!({"type": "mix", "fac": 0.25, "shaders": [
        {"type": "diffuse", "base_color": [0.8, 0.8, 0.8], "emission": [1, 1, 1], "emission_two_sided": true},
        {"type": "diffuse", "base_color": [0.4, 0.4, 0.4]}]});
    // add: a = 0.3 + 0.4, e = 0.75 → 2.5 (a sum of a glossy and a diffuse leaf)
    let add = json!({"type": "add", "shaders": [
        {"type": "diffuse", "base_color": [0.3, 0.3, 0.3], "emission": [0.75, 0.75, 0.75], "emission_two_sided": true},
        {"type": "diffuse", "base_color": [0.4, 0.4, 0.4]}]});
    // nested: mix(0.5, mix(0.5, A, B), C) with the same total albedo 0.7
    let nested = json!({"type": "mix", "fac": 0.5, "shaders": [
        {"type": "mix", "fac": 0.5, "shaders": [
            {"type": "diffuse", "base_color": [0.6, 0.6, 0.6], "emission": [3, 3, 3], "emission_two_sided": true},
            {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]}]},
        {"type": "diffuse", "base_color": [0.7, 0.7, 0.7]}]});
    for (name, mat) in [("mix", mix), ("add", add), ("nested", nested)] {
        for method in ["pt", "bdpt"] {
            let out = render(
                &furnace_of(mat.clone()),
                method,
                16,
                16,
                64,
                1,
                2,
                json!({}),
            );
            let m = mean_rgb(&out.rgba);
            for c in m {
                assert!(
                    (c - 2.5).abs() < 0.05 * 2.5,
                    "{name} {method}: furnace mean {m:?}, expected 2.5"
                );
            }
        }
    }
    // Add Shader is not clamped: two leaves of albedo 0.6 reflect 1.2 (a furnace diverges,
    // so check the BSDF: its directional albedo)
    let m = Material::from_dict(
        "m",
        &json!({"type": "add", "shaders": [{"base_color": [0.6, 0.6, 0.6]}, {"base_color": [0.6, 0.6, 0.6]}]}),
    )
    .unwrap();
    assert!((m.bsdf.albedo().x - 1.2).abs() < 1e-6);
}

/// A plane under a grey sky and a sun, seen from above.
fn plane(mat: Value) -> Scene {
    let mut s = Scene::new();
    s.add_material("m", &mat).unwrap();
    let id = s.add_mesh(uv_quad("plane"));
    s.add_instance(id, glam::DMat4::IDENTITY, "plane").unwrap();
    s.add_light("sun", &json!({"type": "distant", "direction": [0.0, 0.6, -0.8], "irradiance": [3, 3, 3], "angle": 5.0}))
        .unwrap();
    s.set_environment(&json!({"color": [0.2, 0.2, 0.2]}))
        .unwrap();
    s.set_camera(&look_at([0.0, -2.2, 1.6], [0.0, 0.0, 0.0], 40.0))
        .unwrap();
    s
}

fn image(mat: Value, spp: u32, seed: u64) -> Vec<f32> {
    render(&plane(mat), "pt", 24, 24, spp, seed, 2, json!({})).rgba
}

#[test]
fn a_mix_renders_the_mix_of_the_images() {
    // one bounce: the image is linear in the BSDF, so mix(0.3) = 0.7·A + 0.3·B (up to noise)
    let a = json!({"type": "diffuse", "base_color": [0.8, 0.3, 0.1]});
    let b = json!({"type": "conductor", "base_color": [0.9, 0.9, 0.9], "roughness": 0.3});
    let ia = image(a.clone(), 256, 1);
    let ib = image(b.clone(), 256, 2);
    let im = image(
        json!({"type": "mix", "fac": 0.3, "shaders": [a.clone(), b.clone()]}),
        256,
        3,
    );
    let ma = mean_rgb(&ia);
    let mb = mean_rgb(&ib);
    let mm = mean_rgb(&im);
    for c in 0..3 {
        let want = 0.7 * ma[c] + 0.3 * mb[c];
        assert!(
            (mm[c] - want).abs() < 0.02 * want + 1e-4,
            "channel {c}: mix {} vs 0.7 A + 0.3 B {want}",
            mm[c]
        );
    }
    // a checker factor: cells of A and cells of B, each as its own image there
    let checker = json!({"type": "mix", "shaders": [a, b],
        "nodes": [{"type": "tex_coord"}, {"type": "tex_checker", "inputs": {"vector": [0, "uv"], "scale": 2.0}}],
        "inputs": {"fac": [1, "fac"]}});
    let ic = image(checker, 256, 4);
    let (mut na, mut nb) = (0, 0);
    for ((pc, pa), pb) in ic.chunks(4).zip(ia.chunks(4)).zip(ib.chunks(4)) {
        let da = (0..3).map(|c| (pc[c] - pa[c]).abs()).sum::<f32>();
        let db = (0..3).map(|c| (pc[c] - pb[c]).abs()).sum::<f32>();
        if da < db { na += 1 } else { nb += 1 }
    }
    assert!(
        na > 100 && nb > 100,
        "checker cells: {na} like A, {nb} like B"
    );
}

#[test]
fn transparent_mix_is_coverage() {
    // mix(transparent, white diffuse, 0.25): 75 % of the rays pass; the image of the plane
    // region is 0.25 · diffuse + 0.75 · sky (the sun is not seen directly)
    let d = json!({"type": "diffuse", "base_color": [0.8, 0.8, 0.8]});
    let sky = image(json!({"type": "transparent"}), 64, 1);
    let full = image(d.clone(), 64, 2);
    let part = image(
        json!({"type": "mix", "fac": 0.25, "shaders": [{"type": "transparent"}, d]}),
        256,
        3,
    );
    let (s, f, p) = (mean_rgb(&sky), mean_rgb(&full), mean_rgb(&part));
    assert!(
        (s[0] - 0.2).abs() < 1e-3,
        "transparent plane shows the sky: {s:?}"
    );
    let want = 0.25 * f[0] + 0.75 * s[0];
    assert!(
        (p[0] - want).abs() < 0.03 * want,
        "coverage 0.25: {} vs {want}",
        p[0]
    );
}

/// An orthographic view straight down on a unit sphere under a white sky, its material
/// mix(black, white diffuse, fac = node `view` output): each pixel is the factor there.
fn view_factor(node: Value, out: &str) -> (Vec<f32>, u32) {
    const N: u32 = 32;
    let mut s = Scene::new();
    s.add_material(
        "m",
        &json!({"type": "mix", "shaders": [{"base_color": [0, 0, 0]}, {"base_color": [1, 1, 1]}],
            "nodes": [node], "inputs": {"fac": [0, out]}}),
    )
    .unwrap();
    // the unit sphere with its exact normals (smooth shading)
    let ball = uv_sphere("ball", 1.0, 96, 48, false);
    let p: Vec<f32> = ball.positions.iter().flat_map(|v| v.to_array()).collect();
    let idx: Vec<u32> = ball.indices.iter().flatten().copied().collect();
    let ball = penumbra::scene::Mesh::new("ball", &p, &idx, Some(&p), None, None).unwrap();
    let id = s.add_mesh(ball);
    s.add_instance(id, translate([0.0, 0.0, -5.0]), "ball")
        .unwrap();
    s.set_environment(&json!({"color": [1, 1, 1]})).unwrap();
    s.set_camera(&json!({"type": "orthographic", "ortho_size": 2.0}))
        .unwrap();
    (render(&s, "pt", N, N, 16, 1, 2, json!({})).rgba, N)
}

/// The factor expected at incidence cosine c.
type Expected = dyn Fn(f32) -> f32;

#[test]
fn fresnel_and_layer_weight_read_the_view() {
    use penumbra::shader::nodes::view::fresnel_dielectric_cos;
    let cases: [(Value, &str, &Expected); 3] = [
        (
            json!({"type": "fresnel", "inputs": {"ior": 1.5}}),
            "fac",
            &|c| fresnel_dielectric_cos(c, 1.5),
        ),
        (
            json!({"type": "layer_weight", "inputs": {"blend": 0.3}}),
            "facing",
            &|c| 1.0 - c.powf(0.6),
        ),
        (
            json!({"type": "layer_weight", "inputs": {"blend": 0.3}}),
            "fresnel",
            &|c| fresnel_dielectric_cos(c, 1.0 / 0.7),
        ),
    ];
    for (node, out, want) in cases {
        let (img, n) = view_factor(node.clone(), out);
        let mut worst = 0.0f32;
        let mut count = 0;
        for j in 0..n {
            for i in 0..n {
                let x = (i as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                let y = (j as f32 + 0.5) / n as f32 * 2.0 - 1.0;
                let r2 = x * x + y * y;
                // (inside: the pixel filter's average of a convex function of r stays close
                // to its value at the centre)
                if r2 > 0.36 {
                    continue;
                }
                let c = (1.0 - r2).sqrt();
                let got = img[((j * n + i) * 4) as usize];
                worst = worst.max((got - want(c)).abs());
                count += 1;
            }
        }
        assert!(count > 200, "{count} pixels");
        assert!(worst < 0.02, "{node} {out}: worst error {worst}");
    }
}

#[test]
fn light_path_reads_the_ray_kind() {
    // a plane seen directly: is_camera_ray = 1 → white (the sky's 0.2 + the sun), a mirror
    // of it would be black; is_shadow_ray = 0 where a camera ray hits → the first shader
    let mat = |out: &str| {
        json!({"type": "mix", "shaders": [{"base_color": [0, 0, 0]}, {"base_color": [0.8, 0.8, 0.8]}],
            "nodes": [{"type": "light_path"}], "inputs": {"fac": [0, out]}})
    };
    let white = mean_rgb(&image(json!({"base_color": [0.8, 0.8, 0.8]}), 16, 1));
    let cam = mean_rgb(&image(mat("is_camera_ray"), 16, 1));
    let shadow = mean_rgb(&image(mat("is_shadow_ray"), 16, 1));
    assert!(
        (cam[0] - white[0]).abs() < 1e-6 * white[0],
        "{cam:?} vs {white:?}"
    );
    let black = mean_rgb(&image(json!({"base_color": [0, 0, 0]}), 16, 1));
    assert!(
        (shadow[0] - black[0]).abs() < 1e-6 && white[0] > black[0] + 0.1,
        "{shadow:?} vs {black:?}"
    );
}
