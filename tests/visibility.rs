//! Ray visibility as Blender's: per instance and per light masks tested by the world's
//! intersect and occlusion services with the ray's kind; holdout; Cast Shadow; Multiple
//! Importance; a transparent film.

mod common;

use common::*;
use glam::{DMat4, Vec3};
use penumbra::scene::{RayKind, Scene};
use penumbra::world::RenderScene;
use serde_json::{Value, json};

/// A white floor (z = 0, 4 × 4 m) under a grey blocker (z = 1, 1 × 1 m); camera above.
fn floor_and_blocker(blocker: Value) -> Scene {
    let mut s = Scene::new();
    s.add_material(
        "white",
        &json!({"type": "diffuse", "base_color": [0.8, 0.8, 0.8]}),
    )
    .unwrap();
    let floor = s.add_mesh(quad("floor", 2.0));
    s.add_instance(floor, DMat4::IDENTITY, "floor").unwrap();
    let b = s.add_mesh(quad("blocker", 0.5));
    let id = s
        .add_instance(b, translate([0.0, 0.0, 1.0]), "blocker")
        .unwrap();
    s.set_instance_visibility(id, &blocker).unwrap();
    s.set_camera(&look_at([0.0, -0.01, 6.0], [0.0, 0.0, 0.0], 50.0))
        .unwrap();
    s
}

#[test]
fn masks_decide_what_each_ray_kind_hits() {
    let down = Vec3::NEG_Z;
    for (vis, camera_t, diffuse_t, shadow_blocked) in [
        (json!({}), 2.0, 2.0, true),
        (json!({"camera": false}), 3.0, 2.0, true),
        (json!({"diffuse": false, "glossy": false}), 2.0, 3.0, true),
        (json!({"shadow": false}), 2.0, 2.0, false),
    ] {
        let s = floor_and_blocker(vis.clone());
        let rs = RenderScene::build(&s, 8, 8);
        // render space is shifted so the camera sits at the origin
        let o = Vec3::new(0.0, 0.01, -3.0);
        let t = |k| {
            rs.intersect(o, down, f32::INFINITY, k)
                .map(|h| h.t)
                .unwrap()
        };
        assert!(
            (t(RayKind::Camera) - camera_t).abs() < 1e-4,
            "{vis}: camera"
        );
        assert!(
            (t(RayKind::Diffuse) - diffuse_t).abs() < 1e-4,
            "{vis}: diffuse"
        );
        let from = Vec3::new(0.0, 0.01, -5.99);
        assert_eq!(
            rs.occluded_to(from, o, None),
            shadow_blocked,
            "{vis}: shadow"
        );
    }
}

/// A point light above the blocker: with Cast Shadow off the floor under it is lit.
#[test]
fn cast_shadow_off_lights_through_the_blocker() {
    let mut lit = Vec::new();
    for cast in [true, false] {
        let mut s = floor_and_blocker(json!({"camera": false}));
        s.add_light(
            "key",
            &json!({"type": "point", "position": [0, 0, 3], "intensity": [5, 5, 5],
                                   "cast_shadow": cast}),
        )
        .unwrap();
        let out = render(&s, "pt", 16, 16, 4, 1, 1, json!({"max_depth": 2}));
        // the centre pixels see the floor under the (camera-invisible) blocker
        let c = ((8 * 16 + 8) * 4) as usize;
        lit.push(out.rgba[c]);
    }
    assert!(lit[0] < 1e-6, "shadowed: {}", lit[0]);
    // E = I / d² = 5 / 9, radiance 0.8/π · E
    let want = 0.8 / std::f32::consts::PI * 5.0 / 9.0;
    assert!(
        (lit[1] / want - 1.0).abs() < 0.02,
        "lit {} vs {want}",
        lit[1]
    );
}

/// A sphere light the camera does not see: the disc is gone from the image, the light it
/// throws on the floor is the same.
#[test]
fn camera_invisible_light_still_lights() {
    let mut imgs = Vec::new();
    for camera in [true, false] {
        let mut s = floor_and_blocker(json!({"camera": false, "diffuse": false, "shadow": false}));
        s.add_light(
            "bulb",
            &json!({"type": "sphere", "position": [0, 0, 1.5], "radius": 0.2,
                    "intensity": [4, 4, 4], "visibility": {"camera": camera}}),
        )
        .unwrap();
        imgs.push(render(&s, "pt", 32, 32, 16, 3, 1, json!({"max_depth": 2})).rgba);
    }
    let max = |img: &[f32]| img.chunks(4).map(|p| p[0]).fold(0.0f32, f32::max);
    let radiance = 4.0 / (std::f32::consts::PI * 0.04);
    assert!(
        max(&imgs[0]) > 0.5 * radiance,
        "visible bulb: max {}",
        max(&imgs[0])
    );
    assert!(max(&imgs[1]) < 2.0, "invisible bulb: max {}", max(&imgs[1]));
    // pixels that see the floor in both renders agree within noise
    let (mut a, mut b) = (0.0f64, 0.0f64);
    for (p, q) in imgs[0].chunks(4).zip(imgs[1].chunks(4)) {
        if p[0] < 2.0 {
            a += p[0] as f64;
            b += q[0] as f64;
        }
    }
    assert!((a / b - 1.0).abs() < 0.02, "floor {a} vs {b}");
}

/// Diffuse visibility off on a light: diffuse surfaces get nothing from it.
#[test]
fn light_invisible_to_diffuse_rays_lights_nothing_diffuse() {
    let mut s = floor_and_blocker(json!({"camera": false, "shadow": false}));
    s.add_light(
        "key",
        &json!({"type": "point", "position": [0, 0, 3], "intensity": [5, 5, 5],
                               "visibility": {"diffuse": false}}),
    )
    .unwrap();
    let out = render(&s, "pt", 16, 16, 4, 1, 1, json!({}));
    assert!(mean_rgb(&out.rgba)[0] < 1e-9);
}

/// Multiple importance off: the light is reached by next-event estimation alone, at full
/// weight; the image stays unbiased.
#[test]
fn mis_off_keeps_the_mean() {
    let mut means = Vec::new();
    for mis in [true, false] {
        let mut s = floor_and_blocker(json!({"camera": false, "shadow": false}));
        let m = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 2.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        s.add_light("panel", &json!({"type": "rect", "transform": m, "width": 1.0, "height": 1.0,
                                     "radiance": [3, 3, 3], "mis": mis, "visibility": {"camera": false}}))
            .unwrap();
        means.push(mean_rgb(&render(&s, "pt", 24, 24, 64, 5, 1, json!({"max_depth": 2})).rgba)[0]);
    }
    assert!((means[1] / means[0] - 1.0).abs() < 0.02, "{means:?}");
}

/// Holdout: the floor leaves its pixels black and transparent; a transparent film makes
/// escaped camera rays transparent and drops the background they saw, while the world
/// still lights the scene.
#[test]
fn holdout_and_transparent_film_set_alpha() {
    let mut s = floor_and_blocker(json!({"holdout": true}));
    s.set_environment(&json!({"color": [1, 1, 1]})).unwrap();
    let out = render(&s, "pt", 16, 16, 4, 1, 1, json!({}));
    let centre = ((8 * 16 + 8) * 4) as usize;
    assert_eq!(out.rgba[centre + 3], 0.0, "holdout alpha");
    assert_eq!(out.rgba[centre], 0.0, "holdout colour");
    let floor_px = ((2 * 16 + 8) * 4) as usize;
    assert_eq!(out.rgba[floor_px + 3], 1.0);
    assert!(out.rgba[floor_px] > 0.1);

    let mut s = Scene::new();
    s.add_material("white", &json!({"type": "diffuse"}))
        .unwrap();
    let b = s.add_mesh(quad("card", 0.5));
    s.add_instance(b, DMat4::IDENTITY, "card").unwrap();
    s.set_camera(&look_at([0.0, -0.01, 3.0], [0.0, 0.0, 0.0], 40.0))
        .unwrap();
    s.set_environment(&json!({"color": [1, 1, 1]})).unwrap();
    s.set_film(&json!({"transparent": true})).unwrap();
    let out = render(&s, "pt", 16, 16, 4, 1, 1, json!({}));
    assert_eq!(
        &out.rgba[0..4],
        &[0.0, 0.0, 0.0, 0.0],
        "corner sees the sky"
    );
    assert_eq!(out.rgba[centre + 3], 1.0);
    assert!(
        (out.rgba[centre] - 0.8).abs() < 0.05,
        "card lit by the sky: {}",
        out.rgba[centre]
    );
}

#[test]
fn a_wider_filter_blurs_an_edge() {
    let mut s = Scene::new();
    s.add_material("white", &json!({"type": "diffuse", "emission": [1, 1, 1]}))
        .unwrap();
    let b = s.add_mesh(quad("card", 1.0));
    s.add_instance(b, translate([1.0, 0.0, 0.0]), "card")
        .unwrap();
    let m = [
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 3.0],
        [0.0, 0.0, 0.0, 1.0],
    ];
    s.set_camera(&json!({"type": "orthographic", "transform": m, "ortho_size": 2.0}))
        .unwrap();
    // 16 px over 2 m: the edge x = 0 is the border between columns 7 and 8
    let row = |s: &Scene| {
        let img = render(s, "pt", 16, 16, 64, 1, 1, json!({"max_depth": 1})).rgba;
        (0..16)
            .map(|x| img[((8 * 16 + x) * 4) as usize])
            .collect::<Vec<f32>>()
    };
    let sharp = row(&s);
    assert_eq!(sharp[7], 0.0);
    assert_eq!(sharp[8], 1.0);
    s.set_film(&json!({"filter": "blackman_harris", "filter_width": 3.0}))
        .unwrap();
    let soft = row(&s);
    assert!(
        soft[7] > 0.05 && soft[7] < 0.5 && soft[8] > 0.5 && soft[8] < 0.95,
        "{soft:?}"
    );
    assert!(s.set_film(&json!({"filter_width": 0.0})).is_err());
}

/// Soft Falloff: a sphere light of radius r lights like a disk of its radius facing the
/// shading point — directly below it at distance h the irradiance is I/(h² + r²), not I/h².
#[test]
fn soft_falloff_lights_like_a_facing_disk() {
    let (h, r) = (1.0f64, 0.5f64);
    let mut vals = Vec::new();
    for soft in [false, true] {
        let mut s = Scene::new();
        s.add_material(
            "white",
            &json!({"type": "diffuse", "base_color": [1, 1, 1]}),
        )
        .unwrap();
        let f = s.add_mesh(quad("floor", 2.0));
        s.add_instance(f, DMat4::IDENTITY, "floor").unwrap();
        let m = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 5.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        s.set_camera(&json!({"type": "orthographic", "transform": m, "ortho_size": 0.05}))
            .unwrap();
        s.add_light(
            "bulb",
            &json!({"type": "sphere", "position": [0, 0, h], "radius": r,
                                    "intensity": [1, 1, 1], "soft_falloff": soft,
                                    "visibility": {"camera": false}}),
        )
        .unwrap();
        vals.push(mean_rgb(&render(&s, "pt", 4, 4, 256, 1, 1, json!({"max_depth": 2})).rgba)[0]);
    }
    let pi = std::f64::consts::PI;
    assert!(
        (vals[0] / (1.0 / (h * h) / pi) - 1.0).abs() < 0.01,
        "sphere {}",
        vals[0]
    );
    let disk = 1.0 / (h * h + r * r) / pi;
    assert!(
        (vals[1] / disk - 1.0).abs() < 0.01,
        "soft {} vs {disk}",
        vals[1]
    );
}

/// Max Bounces 0: the light lights what the camera sees and nothing after a bounce.
#[test]
fn max_bounces_zero_keeps_direct_light_only() {
    let mut means = Vec::new();
    for (max_bounces, max_depth) in [(-1i64, 2i64), (0, -1), (-1, -1)] {
        let mut s = floor_and_blocker(json!({"camera": false}));
        s.add_light(
            "key",
            &json!({"type": "point", "position": [0.5, 0.0, 0.5], "intensity": [2, 2, 2],
                                   "max_bounces": max_bounces}),
        )
        .unwrap();
        means.push(
            mean_rgb(&render(&s, "pt", 16, 16, 64, 2, 1, json!({"max_depth": max_depth})).rgba)[0],
        );
    }
    // direct light only (max_depth 2) = max_bounces 0 with unbounded paths < all bounces
    assert!((means[1] / means[0] - 1.0).abs() < 0.01, "{means:?}");
    assert!(means[2] > means[0] * 1.05, "{means:?}");
}

/// World ▸ Ray Visibility ▸ Camera off: escaped camera rays see black, the sky still lights.
#[test]
fn environment_invisible_to_the_camera_still_lights() {
    let mut s = Scene::new();
    s.add_material("white", &json!({"type": "diffuse"}))
        .unwrap();
    let b = s.add_mesh(quad("card", 0.5));
    s.add_instance(b, DMat4::IDENTITY, "card").unwrap();
    s.set_camera(&look_at([0.0, -0.01, 3.0], [0.0, 0.0, 0.0], 40.0))
        .unwrap();
    s.set_environment(&json!({"color": [1, 1, 1], "camera_visible": false}))
        .unwrap();
    let out = render(&s, "pt", 16, 16, 4, 1, 1, json!({}));
    assert_eq!(
        &out.rgba[0..4],
        &[0.0, 0.0, 0.0, 1.0],
        "corner sees black, opaque"
    );
    let centre = ((8 * 16 + 8) * 4) as usize;
    assert!(
        (out.rgba[centre] - 0.8).abs() < 0.05,
        "{}",
        out.rgba[centre]
    );
}
