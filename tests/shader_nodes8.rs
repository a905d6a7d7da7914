//! Brick, Blackbody, Wavelength, RGB Curves, Geometry and Object Info: the formulas at
//! known points, and per-object data reaching the hit (tests/blender/test_nodes8_cycles.py
//! compares them with Blender's own evaluation).

mod common;

use common::*;
use glam::{DMat4, DVec3, Vec3};
use penumbra::scene::{Material, Scene};
use penumbra::shader::{ShadePoint, Slot};
use penumbra::world::{HitRef, RenderScene};
use serde_json::{Value, json};

fn eval(nodes: Value, out: Value, sp: &ShadePoint) -> Vec3 {
    let m = Material::from_dict(
        "m",
        &json!({"type": "diffuse", "nodes": nodes, "inputs": {"base_color": out}}),
    )
    .unwrap();
    m.program.unwrap().program.eval(sp, &[])[Slot::BaseColor as usize]
}

fn at(p: [f32; 3]) -> ShadePoint {
    ShadePoint {
        generated: Vec3::from(p),
        object: Vec3::from(p),
        ..Default::default()
    }
}

#[test]
fn brick_mortar_in_the_joints_bricks_tinted_between_the_colours() {
    let nodes = |out: &str| {
        (
            json!([{"type": "tex_brick", "inputs": {"scale": 1.0, "mortar_smooth": 0.0,
                "color1": [1, 0, 0], "color2": [0, 0, 1], "mortar": [0, 1, 0]}}]),
            json!([0, out]),
        )
    };
    let (n, o) = nodes("fac");
    // row 0 (y in [0, 0.25)) is offset by half a brick (offset 0.5 every 2nd row)
    assert_eq!(eval(n.clone(), o.clone(), &at([0.1, 0.1, 0.0])).x, 0.0);
    assert_eq!(eval(n.clone(), o.clone(), &at([0.1, 0.01, 0.0])).x, 1.0);
    assert_eq!(eval(n.clone(), o.clone(), &at([0.1, 0.24, 0.0])).x, 1.0);
    // joint between bricks of row 1 (not offset) at x = 0.5, of row 0 at x = 0.25
    assert_eq!(eval(n.clone(), o.clone(), &at([0.505, 0.3, 0.0])).x, 1.0);
    assert_eq!(eval(n.clone(), o.clone(), &at([0.255, 0.1, 0.0])).x, 1.0);
    assert_eq!(eval(n.clone(), o.clone(), &at([0.255, 0.3, 0.0])).x, 0.0);
    let (n, o) = nodes("color");
    let c = eval(n.clone(), o.clone(), &at([0.505, 0.3, 0.0]));
    assert_eq!(c, Vec3::Y);
    // one brick: one colour, between color1 and color2, no green
    let a = eval(n.clone(), o.clone(), &at([0.1, 0.35, 0.0]));
    let b = eval(n.clone(), o.clone(), &at([0.4, 0.45, 0.0]));
    assert_eq!(a, b);
    assert!((a.x + a.z - 1.0).abs() < 1e-6 && a.y == 0.0, "{a}");
    // different bricks get different tints (8 bricks: at least 4 distinct)
    let mut tints: Vec<f32> = (0..8)
        .map(|k| {
            eval(
                n.clone(),
                o.clone(),
                &at([0.25 + 0.5 * k as f32, 0.35, 0.0]),
            )
            .z
        })
        .collect();
    tints.sort_by(f32::total_cmp);
    tints.dedup();
    assert!(tints.len() >= 4, "{tints:?}");
}

#[test]
fn brick_parameters_are_checked() {
    let e = Material::from_dict(
        "wall",
        &json!({"type": "diffuse", "nodes": [{"type": "tex_brick", "offset_frequency": 0}],
                "inputs": {"base_color": [0, "color"]}}),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("wall") && e.contains("offset_frequency"), "{e}");
}

#[test]
fn blackbody_and_wavelength_colours() {
    let bb = |t: f32| {
        eval(
            json!([{"type": "blackbody", "inputs": {"temperature": t}}]),
            json!([0, "color"]),
            &at([0.0; 3]),
        )
    };
    // near D65 at 6500 K; reddish at 2000 K; bluish at 20 000 K; all ≥ 0
    let w = bb(6500.0);
    assert!(
        (w.x / w.z - 1.0).abs() < 0.1 && (w.y / w.z - 1.0).abs() < 0.1,
        "{w}"
    );
    let r = bb(2000.0);
    assert!(r.x > 2.0 * r.z && r.min_element() >= 0.0, "{r}");
    let b = bb(20000.0);
    assert!(b.z > b.x, "{b}");
    assert_eq!(bb(500.0).min_element(), 0.0);
    let wl = |nm: f32| {
        eval(
            json!([{"type": "wavelength", "inputs": {"wavelength": nm}}]),
            json!([0, "color"]),
            &at([0.0; 3]),
        )
    };
    assert_eq!(wl(300.0), Vec3::ZERO);
    assert_eq!(wl(800.0), Vec3::ZERO);
    let (blue, green, red) = (wl(450.0), wl(530.0), wl(650.0));
    assert!(blue.z > blue.x && blue.z > blue.y, "{blue}");
    assert!(green.y > green.x && green.y > green.z, "{green}");
    assert!(red.x > red.y && red.x > red.z, "{red}");
    assert!([blue, green, red].iter().all(|c| c.max_element() <= 1.0));
}

#[test]
fn rgb_curves_look_up_and_extrapolate_as_cycles() {
    // R: x², G: identity, B: 1 − x, as a 5-entry table over [0, 1]
    let table: Vec<[f32; 3]> = (0..5)
        .map(|i| {
            let x = i as f32 / 4.0;
            [x * x, x, 1.0 - x]
        })
        .collect();
    let run = |c: [f32; 3], fac: f32, extrapolate: bool| {
        eval(
            json!([{"type": "rgb_curves", "table": table, "extrapolate": extrapolate,
                    "inputs": {"color": c, "fac": fac}}]),
            json!([0, "color"]),
            &at([0.0; 3]),
        )
    };
    let v = run([0.5, 0.3, 0.25], 1.0, false);
    assert!(
        (v - Vec3::new(0.25, 0.3, 0.75)).abs().max_element() < 1e-6,
        "{v}"
    );
    // between entries: linear (0.375 → between 0.0625·… and 0.25)
    let v = run([0.375, 0.0, 0.0], 1.0, false);
    assert!((v.x - (0.0625 + 0.25) / 2.0).abs() < 1e-6, "{v}");
    // beyond the end: clamped, or along the end slope
    assert!(
        (run([1.5, 1.5, 1.5], 1.0, false) - Vec3::new(1.0, 1.0, 0.0))
            .abs()
            .max_element()
            < 1e-6
    );
    let e = run([1.5, 1.5, 1.5], 1.0, true);
    assert!(
        (e - Vec3::new(1.875, 1.5, -0.5)).abs().max_element() < 1e-5,
        "{e}"
    );
    // fac mixes with the input
    let h = run([0.5, 0.3, 0.25], 0.5, false);
    assert!(
        (h - Vec3::new(0.375, 0.3, 0.5)).abs().max_element() < 1e-6,
        "{h}"
    );
}

#[test]
fn geometry_and_object_info_reach_the_hit() {
    let mut s = Scene::new();
    s.add_material(
        "m",
        &json!({"type": "diffuse",
            "nodes": [{"type": "object_info", "material_index": 7.0}],
            "inputs": {"base_color": [0, "color"]}}),
    )
    .unwrap();
    let id = s.add_mesh(uv_quad("plane"));
    let rot = DMat4::from_translation(DVec3::new(3.0, -1.0, 0.5))
        * DMat4::from_rotation_x(0.5)
        * DMat4::from_scale(DVec3::new(2.0, 1.0, 1.0));
    let a = s.add_instance(id, DMat4::IDENTITY, "a").unwrap();
    let b = s.add_instance(id, rot, "b").unwrap();
    s.set_instance_info(
        b,
        &json!({"color": [0.2, 0.5, 0.9], "alpha": 0.4, "pass_index": 3, "random": 0.25}),
    )
    .unwrap();
    let e = s
        .set_instance_info(a, &json!({"random": 2.0}))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("\"a\"") && e.contains("random"), "{e}");
    s.set_camera(&look_at([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 40.0))
        .unwrap();
    let rs = RenderScene::build(&s, 8, 8);
    let hit = |inst: u32| HitRef {
        instance: inst,
        prim: 0,
        b1: 0.25,
        b2: 0.5,
        ..HitRef::NONE
    };
    let pa = rs.shade_point(glam::Vec2::ZERO, hit(a as u32));
    let pb = rs.shade_point(glam::Vec2::ZERO, hit(b as u32));
    assert_eq!(pa.object_info.color, Vec3::ONE);
    assert_eq!(pb.object_info.color, Vec3::new(0.2, 0.5, 0.9));
    assert_eq!(
        (
            pb.object_info.alpha,
            pb.object_info.object_index,
            pb.object_info.random
        ),
        (0.4, 3.0, 0.25)
    );
    assert!((pb.object_info.location - Vec3::new(3.0, -1.0, 0.5)).length() < 1e-5);
    assert!(pa.object_info.location.length() < 1e-6);
    // world position = transform · object position; true normal = rotated +z
    let want = rot.transform_point3(pb.object.as_dvec3()).as_vec3();
    assert!(
        (pb.position - want).length() < 1e-5,
        "{} {want}",
        pb.position
    );
    let nz = rot.transform_vector3(DVec3::Z).as_vec3();
    let nz = (nz - nz.dot(Vec3::X) * Vec3::X).normalize();
    assert!((pb.true_normal - nz).length() < 1e-5, "{}", pb.true_normal);
    // tangent: unit, perpendicular to the normal
    assert!((pb.tangent.length() - 1.0).abs() < 1e-5 && pb.tangent.dot(pb.normal).abs() < 1e-5);
    // the program reads them
    let m = &rs.materials[0];
    let c = m.program.as_ref().unwrap().program.eval(&pb, &[]);
    assert_eq!(c[Slot::BaseColor as usize], Vec3::new(0.2, 0.5, 0.9));
    let mi = Material::from_dict(
        "m",
        &json!({"type": "diffuse", "nodes": [{"type": "object_info", "material_index": 7.0}],
            "inputs": {"base_color": [0, "material_index"]}}),
    )
    .unwrap();
    assert_eq!(
        mi.program.unwrap().program.eval(&pb, &[])[Slot::BaseColor as usize],
        Vec3::splat(7.0)
    );
}

#[test]
fn texture_coordinate_normal_is_in_object_space() {
    let mut s = Scene::new();
    s.add_material(
        "m",
        &json!({"type": "diffuse", "nodes": [{"type": "tex_coord"}],
            "inputs": {"base_color": [0, "normal"]}}),
    )
    .unwrap();
    let id = s.add_mesh(uv_quad("plane"));
    let rot = DMat4::from_rotation_x(0.7);
    s.add_instance(id, rot, "p").unwrap();
    s.set_camera(&look_at([0.0, 0.0, 5.0], [0.0, 0.0, 0.0], 40.0))
        .unwrap();
    let rs = RenderScene::build(&s, 8, 8);
    let hit = HitRef {
        instance: 0,
        prim: 1,
        b1: 0.3,
        b2: 0.3,
        ..HitRef::NONE
    };
    let sp = rs.shade_point(glam::Vec2::ZERO, hit);
    assert!((sp.normal - Vec3::Z).length() > 0.5);
    let c = rs.materials[0]
        .program
        .as_ref()
        .unwrap()
        .program
        .eval(&sp, &[]);
    assert!((c[Slot::BaseColor as usize] - Vec3::Z).length() < 1e-6);
}

/// A plane with a bumped Lambert surface under a sun, seen from above at `n`² pixels.
fn bump_render(n: u32, scale: f32) -> Vec<f32> {
    let mut s = Scene::new();
    s.add_material(
        "m",
        &json!({"type": "diffuse", "base_color": [0.8, 0.8, 0.8],
            "nodes": [{"type": "tex_coord"},
                      {"type": "tex_noise", "inputs": {"vector": [0, "object"], "scale": scale, "detail": 0.0}},
                      {"type": "bump", "inputs": {"height": [1, "fac"], "distance": 0.3}}],
            "inputs": {"normal": [2, "normal"]}}),
    )
    .unwrap();
    let id = s.add_mesh(uv_quad("plane"));
    s.add_instance(id, DMat4::IDENTITY, "p").unwrap();
    s.add_light(
        "sun",
        &json!({"type": "distant", "direction": [0.5, 0.3, -0.8], "irradiance": [3, 3, 3]}),
    )
    .unwrap();
    s.set_camera(
        &json!({"type": "orthographic", "transform": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 3], [0, 0, 0, 1]],
                "ortho_size": 2.0}),
    )
    .unwrap();
    render(&s, "pt", n, n, 4, 1, 1, json!({"max_depth": 2})).rgba
}

/// The 2n² image averaged over 2 × 2 blocks.
fn halve(img: &[f32], n: usize) -> Vec<f32> {
    let m = 2 * n;
    let mut out = vec![0.0; n * n];
    for y in 0..n {
        for x in 0..n {
            for (dy, dx) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                out[y * n + x] += img[((2 * y + dy) * m + 2 * x + dx) * 4] / 4.0;
            }
        }
    }
    out
}

#[test]
fn bump_from_the_pixel_footprint_does_not_depend_on_resolution_for_smooth_heights() {
    // a smooth height (noise scale 2 on a 2 m plane): the footprint step (0.1 px) is far
    // below its wavelength, so 32² and 64² (averaged to 32²) agree pixel by pixel
    let a: Vec<f32> = render_red(&bump_render(32, 2.0));
    let b = halve(&bump_render(64, 2.0), 32);
    let diff: f32 = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum::<f32>() / a.len() as f32;
    let mean: f32 = a.iter().sum::<f32>() / a.len() as f32;
    let flat: f32 = {
        let f = bump_render(32, 0.0001);
        render_red(&f).iter().sum::<f32>() / (32.0 * 32.0)
    };
    assert!(a.iter().all(|x| x.is_finite() && *x > 0.0));
    // the bump shows (not flat), and the two resolutions agree within pixel-position jitter
    let spread = a.iter().map(|x| (x - mean).abs()).sum::<f32>() / a.len() as f32;
    assert!(spread > 0.05 * mean, "spread {spread} mean {mean}");
    assert!(diff < 0.1 * spread, "diff {diff} spread {spread}");
    assert!((mean / flat - 1.0).abs() < 0.05, "mean {mean} flat {flat}");
}

fn render_red(img: &[f32]) -> Vec<f32> {
    img.chunks_exact(4).map(|p| p[0]).collect()
}

#[test]
fn bump_steps_follow_the_footprint() {
    // a height varying within the footprint: a wider footprint averages it away (as Cycles'
    // differentials do), a footprint of zero keeps the fixed 1e-3 UV step
    let m = Material::from_dict(
        "m",
        &json!({"type": "diffuse",
            "nodes": [{"type": "tex_coord"},
                      {"type": "tex_noise", "inputs": {"vector": [0, "object"], "scale": 300.0, "detail": 0.0}},
                      {"type": "bump", "inputs": {"height": [1, "fac"], "distance": 0.01, "filter_width": 1.0}}],
            "inputs": {"normal": [2, "normal"]}}),
    )
    .unwrap();
    let p = m.program.unwrap();
    let tilt = |footprint: f32| {
        let mut dev = 0.0;
        for k in 0..64 {
            let q = Vec3::new(0.013 * k as f32, 0.37, 0.0);
            let sp = ShadePoint {
                object: q,
                generated: q,
                normal: Vec3::Z,
                dpdu: Vec3::X * 2.0,
                dpdv: Vec3::Y * 2.0,
                dodu: Vec3::X * 2.0,
                dodv: Vec3::Y * 2.0,
                footprint,
                ..Default::default()
            };
            let n = p.normal(&sp, &[]).unwrap();
            dev += 1.0 - n.z;
        }
        dev / 64.0
    };
    let (fine, wide, fixed) = (tilt(1e-4), tilt(0.05), tilt(0.0));
    assert!(wide < 0.2 * fine, "fine {fine} wide {wide}");
    assert!(fixed > 0.0 && fixed.is_finite());
}
