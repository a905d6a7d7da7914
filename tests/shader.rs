//! Node programs: compile errors name the material; the nodes compute Blender's formulas;
//! a program of constants renders the very image of the static material; textured
//! programs vary the BSDF across a surface.

mod common;

use common::*;
use penumbra::scene::{Material, Scene};
use penumbra::shader::{ShadePoint, Slot};
use serde_json::{Value, json};

fn program(nodes: Value, inputs: Value) -> penumbra::scene::material::MaterialProgram {
    let m = Material::from_dict(
        "m",
        &json!({"type": "principled", "nodes": nodes, "inputs": inputs}),
    )
    .unwrap();
    (*m.program.unwrap()).clone()
}

fn at(uv: [f32; 2], generated: [f32; 3]) -> ShadePoint {
    ShadePoint {
        uv: glam::Vec2::from(uv),
        generated: glam::Vec3::from(generated),
        object: glam::Vec3::from(generated),
        normal: glam::Vec3::Z,
        ..Default::default()
    }
}

fn eval1(nodes: Value, out: Value, sp: &ShadePoint) -> glam::Vec3 {
    program(nodes, json!({"base_color": out}))
        .program
        .eval(sp, &[])[Slot::BaseColor as usize]
}

fn err(mat: Value) -> String {
    Material::from_dict("brick wall", &mat)
        .err()
        .unwrap()
        .to_string()
}

#[test]
fn errors_name_the_material_and_the_node() {
    let e = err(json!({"nodes": [{"type": "tex_wobble"}], "inputs": {"base_color": [0, "color"]}}));
    assert!(
        e.contains("material \"brick wall\"") && e.contains("tex_wobble"),
        "{e}"
    );
    let e = err(json!({"nodes": [{"type": "math", "operation": "frobnicate"}], "inputs": {}}));
    assert!(
        e.contains("node 0 (math)") && e.contains("frobnicate"),
        "{e}"
    );
    let e = err(
        json!({"nodes": [{"type": "math", "inputs": {"value": [0, "value"]}}],
                        "inputs": {"base_color": [0, "value"]}}),
    );
    assert!(e.contains("earlier node"), "{e}");
    let e =
        err(json!({"nodes": [{"type": "tex_checker"}], "inputs": {"base_color": [0, "colour"]}}));
    assert!(
        e.contains("no output 'colour'") && e.contains("color, fac"),
        "{e}"
    );
    let e = err(json!({"nodes": [{"type": "tex_checker", "inputs": {"sclae": 2}}], "inputs": {}}));
    assert!(e.contains("'sclae' is not an input"), "{e}");
    let e = err(
        json!({"type": "dielectric", "nodes": [{"type": "tex_checker"}],
                        "inputs": {"base_color": [0, "color"]}}),
    );
    assert!(e.contains("not a program input of this material"), "{e}");
    let e =
        err(json!({"nodes": [{"type": "tex_checker"}], "inputs": {"base_color": [3, "color"]}}));
    assert!(e.contains("node 3, which does not exist"), "{e}");
    let e = err(json!({"base_color_texture": 0, "nodes": [], "inputs": {}}));
    assert!(
        e.contains("base_color_texture") && e.contains("tex_image"),
        "{e}"
    );
}

#[test]
fn math_nodes_compute_blenders_safe_operations() {
    let cases: &[(&str, [f32; 3], f32)] = &[
        ("add", [1.5, 2.0, 0.0], 3.5),
        ("divide", [1.0, 0.0, 0.0], 0.0),
        ("power", [-2.0, 0.5, 0.0], 0.0),
        ("power", [-2.0, 3.0, 0.0], -8.0),
        ("logarithm", [8.0, 2.0, 0.0], 3.0),
        ("sqrt", [-4.0, 0.0, 0.0], 0.0),
        ("multiply_add", [2.0, 3.0, 4.0], 10.0),
        ("compare", [1.0, 1.05, 0.1], 1.0),
        ("smooth_min", [1.0, 1.0, 1.0], 1.0 - 1.0 / 6.0),
        ("floored_modulo", [-1.0, 3.0, 0.0], 2.0),
        ("modulo", [-1.0, 3.0, 0.0], -1.0),
        ("wrap", [5.5, 2.0, 0.0], 1.5),
        ("snap", [2.7, 0.5, 0.0], 2.5),
        ("pingpong", [2.5, 1.0, 0.0], 0.5),
        ("round", [-1.5, 0.0, 0.0], -1.0),
        ("arctan2", [1.0, 1.0, 0.0], std::f32::consts::FRAC_PI_4),
        ("sign", [-3.0, 0.0, 0.0], -1.0),
    ];
    for (op, [a, b, c], want) in cases {
        let nodes = json!([{"type": "math", "operation": op,
                            "inputs": {"value": a, "value_001": b, "value_002": c}}]);
        let got = eval1(nodes, json!([0, "value"]), &at([0.0; 2], [0.0; 3])).x;
        assert!(
            (got - want).abs() < 1e-5,
            "{op}({a}, {b}, {c}) = {got}, want {want}"
        );
    }
    // clamp, and a colour read as a float (luminance)
    let nodes = json!([
        {"type": "rgb", "value": [1.0, 0.0, 0.0]},
        {"type": "math", "operation": "multiply", "use_clamp": true,
         "inputs": {"value": [0, "color"], "value_001": 10.0}},
        {"type": "math", "operation": "multiply", "inputs": {"value": [0, "color"], "value_001": 1.0}}
    ]);
    let p = at([0.0; 2], [0.0; 3]);
    assert_eq!(eval1(nodes.clone(), json!([1, "value"]), &p).x, 1.0);
    assert!((eval1(nodes, json!([2, "value"]), &p).x - 0.2126).abs() < 1e-6);
}

#[test]
fn checker_and_mapping_follow_blender() {
    // scale 2 on generated (0.3, 0.3, 0.5) → (0.6, 0.6, 1.0): Blender's offset keeps z = 1
    // in cell 0 → cell (0, 0, 0): colour 2; (0.6, 0.3, 0.5) → (1, 0, 0): colour 1
    let nodes = json!([{"type": "tex_checker", "inputs": {"scale": 2.0,
        "color1": [1.0, 0.0, 0.0], "color2": [0.0, 0.0, 1.0]}}]);
    let c = |g: [f32; 3]| eval1(nodes.clone(), json!([0, "color"]), &at([0.0; 2], g));
    assert_eq!(c([0.3, 0.3, 0.5]), glam::Vec3::Z);
    assert_eq!(c([0.6, 0.3, 0.5]), glam::Vec3::X);
    // a mapping of the UV shifting by 0.5 in u moves the cell
    let nodes = json!([
        {"type": "tex_coord"},
        {"type": "mapping", "inputs": {"vector": [0, "uv"], "location": [0.25, 0.0, 0.0]}},
        {"type": "tex_checker", "inputs": {"vector": [1, "vector"], "scale": 2.0}},
    ]);
    let f = |u: f32| eval1(nodes.clone(), json!([2, "fac"]), &at([u, 0.25], [0.0; 3])).x;
    assert_ne!(f(0.1), f(0.3));
    assert_eq!(f(0.1), f(1.1));
    assert_ne!(f(0.1), f(0.6));
}

#[test]
fn noise_is_bounded_smooth_and_deterministic() {
    let nodes = json!([{"type": "tex_noise", "inputs": {"scale": 3.0, "detail": 4.5}}]);
    let p = program(
        nodes,
        json!({"base_color": [0, "color"], "roughness": [0, "fac"]}),
    );
    let mut prev: Option<f32> = None;
    let (mut lo, mut hi) = (f32::MAX, f32::MIN);
    for i in 0..2000 {
        let g = [i as f32 * 1e-3, 0.37, 0.81];
        let v = p.program.eval(&at([0.0; 2], g), &[]);
        let fac = v[Slot::Roughness as usize].x;
        assert_eq!(v[Slot::BaseColor as usize].x, fac);
        assert!(fac.is_finite() && (-0.1..=1.1).contains(&fac));
        if let Some(q) = prev {
            assert!((fac - q).abs() < 0.05, "jump at {i}");
        }
        prev = Some(fac);
        (lo, hi) = (lo.min(fac), hi.max(fac));
    }
    assert!(hi - lo > 0.2, "noise barely varies: [{lo}, {hi}]");
}

#[test]
fn color_ramp_voronoi_white_noise_gradient() {
    let nodes = json!([
        {"type": "tex_gradient", "inputs": {"vector": [3, "vector"]}},
        {"type": "color_ramp", "elements": [[0.25, [0.0, 0.0, 0.0, 1.0]], [0.75, [1.0, 0.5, 0.0, 0.0]]],
         "inputs": {"fac": [0, "fac"]}},
        {"type": "color_ramp", "interpolation": "constant",
         "elements": [[0.0, [0.0, 0.0, 0.0]], [0.5, [1.0, 1.0, 1.0]]], "inputs": {"fac": [0, "fac"]}},
        {"type": "tex_coord"},
    ]);
    // nodes link to earlier ones only: put the coordinate first instead
    assert!(
        Material::from_dict(
            "m",
            &json!({"nodes": nodes, "inputs": {"base_color": [1, "color"]}})
        )
        .is_err()
    );
    let nodes = json!([
        {"type": "tex_coord"},
        {"type": "tex_gradient", "inputs": {"vector": [0, "uv"]}},
        {"type": "color_ramp", "elements": [[0.25, [0.0, 0.0, 0.0, 1.0]], [0.75, [1.0, 0.5, 0.0, 0.0]]],
         "inputs": {"fac": [1, "fac"]}},
        {"type": "color_ramp", "interpolation": "constant",
         "elements": [[0.0, [0.0, 0.0, 0.0]], [0.5, [1.0, 1.0, 1.0]]], "inputs": {"fac": [1, "fac"]}},
    ]);
    let c = |u: f32, o: Value| eval1(nodes.clone(), o, &at([u, 0.0], [0.0; 3]));
    assert!((c(0.5, json!([2, "color"])) - glam::Vec3::new(0.5, 0.25, 0.0)).length() < 2e-3);
    assert_eq!(c(0.1, json!([2, "color"])), glam::Vec3::ZERO);
    assert!((c(0.5, json!([2, "alpha"])).x - 0.5).abs() < 2e-3);
    assert_eq!(c(0.4, json!([3, "color"])), glam::Vec3::ZERO);
    assert_eq!(c(0.6, json!([3, "color"])), glam::Vec3::ONE);
    // Voronoi F1: distance ≤ the cell diagonal, colour constant inside a cell
    let vor = json!([{"type": "tex_voronoi", "inputs": {"scale": 4.0}}]);
    for i in 0..200 {
        let g = [i as f32 * 0.013, 0.2, 0.7];
        let d = eval1(vor.clone(), json!([0, "distance"]), &at([0.0; 2], g)).x;
        assert!((0.0..=3f32.sqrt()).contains(&d));
    }
    // white noise: the same point gives the same value, neighbours differ
    let wn = json!([{"type": "tex_white_noise"}]);
    let w = |x: f32| {
        eval1(
            wn.clone(),
            json!([0, "value"]),
            &at([0.0; 2], [x, 0.5, 0.5]),
        )
        .x
    };
    assert_eq!(w(0.25), w(0.25));
    assert_ne!(w(0.25), w(0.2500001));
}

/// A plane under a sun, seen from above (see tests/roughness_texture.rs).
fn plane_scene(mat: Value) -> Scene {
    let mut s = Scene::new();
    s.add_material("m", &mat).unwrap();
    let id = s.add_mesh(uv_quad("plane"));
    s.add_instance(id, glam::DMat4::IDENTITY, "plane").unwrap();
    s.add_light("sun", &json!({"type": "distant", "direction": [0.0, 0.6, -0.8], "irradiance": [3, 3, 3], "angle": 5.0}))
        .unwrap();
    s.set_environment(&json!({"color": [0.2, 0.2, 0.2]}))
        .unwrap();
    s.set_camera(&look_at([0.0, -2.2, 1.6], [0.0, 0.0, 0.0], 50.0))
        .unwrap();
    s
}

#[test]
fn a_program_of_constants_renders_the_static_image() {
    for (ty, inputs) in [
        ("diffuse", json!({"base_color": [0, "color"]})),
        (
            "conductor",
            json!({"base_color": [0, "color"], "roughness": [1, "value"]}),
        ),
        (
            "principled",
            json!({"base_color": [0, "color"], "roughness": [1, "value"], "metallic": [2, "value"]}),
        ),
    ] {
        let stat =
            json!({"type": ty, "base_color": [0.7, 0.4, 0.2], "roughness": 0.25, "metallic": 0.5});
        let stat = if ty == "diffuse" {
            json!({"type": ty, "base_color": [0.7, 0.4, 0.2]})
        } else if ty == "conductor" {
            json!({"type": ty, "base_color": [0.7, 0.4, 0.2], "roughness": 0.25})
        } else {
            stat
        };
        let mut prog = stat.clone();
        prog["nodes"] = json!([
            {"type": "rgb", "value": [0.7, 0.4, 0.2]},
            {"type": "math", "operation": "multiply", "inputs": {"value": 0.5, "value_001": 0.5}},
            {"type": "value", "value": 0.5},
        ]);
        prog["inputs"] = inputs;
        prog["base_color"] = json!([0.1, 0.1, 0.1]);
        let a = render(&plane_scene(stat), "pt", 24, 24, 8, 1, 0, json!({}));
        let b = render(&plane_scene(prog), "pt", 24, 24, 8, 1, 0, json!({}));
        assert_eq!(a.rgba, b.rgba, "{ty}");
        assert!(mean_rgb(&a.rgba)[0] > 0.01);
    }
}

#[test]
fn a_checker_program_varies_the_albedo_across_the_plane() {
    // checker on UV at scale 2: the plane's quadrants are alternately white-ish and black
    let mat = json!({"type": "diffuse",
        "nodes": [{"type": "tex_coord"},
                  {"type": "tex_checker", "inputs": {"vector": [0, "uv"], "scale": 2.0,
                   "color1": [0.9, 0.9, 0.9], "color2": [0.0, 0.0, 0.0]}}],
        "inputs": {"base_color": [1, "color"]}});
    let m = Material::from_dict("m", &mat).unwrap();
    let bsdf = |u: f32| {
        let sp = at([u, 0.2], [0.0; 3]);
        m.program
            .as_ref()
            .unwrap()
            .bsdf(&m.bsdf, &sp, &[])
            .albedo()
            .x
    };
    assert_eq!((bsdf(0.2), bsdf(0.7)), (0.0, 0.9));
    let img = render(&plane_scene(mat), "pt", 32, 32, 4, 3, 0, json!({})).rgba;
    let white = render(
        &plane_scene(json!({"base_color": [0.9, 0.9, 0.9]})),
        "pt",
        32,
        32,
        4,
        3,
        0,
        json!({}),
    )
    .rgba;
    assert!(img.iter().all(|x| x.is_finite()));
    // every pixel is either the white render's (cells of colour 1, the background) or
    // black (colour 2): both kinds cover a good part of the image
    let (mut same, mut black) = (0, 0);
    for (a, w) in img.chunks(4).zip(white.chunks(4)) {
        if a[..3] == w[..3] {
            same += 1;
        } else if a[0] < 0.02 * w[0] {
            black += 1;
        }
    }
    assert!(
        black > 150 && same > 150,
        "black {black}, same {same} of 1024"
    );
}

#[test]
fn a_colour_attribute_drives_the_albedo() {
    // every vertex the same colour: the image of that constant albedo; and a mesh without
    // colours reads black
    let colored = |colors: Option<[f32; 3]>| {
        let mut s = plane_scene(json!({"type": "diffuse",
            "nodes": [{"type": "color_attribute", "attribute_name": "Col"}],
            "inputs": {"base_color": [0, "color"]}}));
        let mut mesh = uv_quad("plane2");
        if let Some(c) = colors {
            mesh = mesh.with_colors(&c.repeat(4)).unwrap();
        }
        s.meshes[0] = mesh;
        render(&s, "pt", 24, 24, 8, 1, 0, json!({})).rgba
    };
    let want = render(
        &plane_scene(json!({"base_color": [0.7, 0.4, 0.2]})),
        "pt",
        24,
        24,
        8,
        1,
        0,
        json!({}),
    )
    .rgba;
    // (the barycentric interpolation of equal corners rounds in the last bits)
    let got = colored(Some([0.7, 0.4, 0.2]));
    assert!(
        got.iter()
            .zip(&want)
            .all(|(a, b)| (a - b).abs() <= 1e-5 * b.abs().max(1e-3))
    );
    let black = render(
        &plane_scene(json!({"base_color": [0.0, 0.0, 0.0]})),
        "pt",
        24,
        24,
        8,
        1,
        0,
        json!({}),
    )
    .rgba;
    assert_eq!(colored(None), black);
    let e = uv_quad("bad")
        .with_colors(&[0.5; 5])
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("mesh \"bad\"") && e.contains("colors must be"),
        "{e}"
    );
}
