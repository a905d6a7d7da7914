//! Irradiance caching (`ic`) and AO caching: gradients against analytic
//! irradiance, the octree against brute force, gradients and κ doing what
//! the lecture says, error against `pt` at equal rays, determinism, cache
//! files. Images are at most 64×64.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use penumbra::cache::{Cache, Record};
use penumbra::integrators::ic::{self, IcParams};
use penumbra::render::RenderScene;
use penumbra::sampling::hash::Pcg32;
use penumbra::scene::Scene;
use serde_json::json;
use std::sync::OnceLock;

/// The Cornell-like box of tests/common (white, red and green walls, two blocks, an emitter).
fn cornell() -> Scene {
    cornell_box(false)
}

fn rel_mse(img: &[f32], reference: &[f32]) -> f64 {
    penumbra::metrics::error_metrics(img, reference, 4).unwrap()["rel_mse"]
        .as_f64()
        .unwrap()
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
        secondary: ic::secondary::SecondaryKind::Direct,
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

// ------------------------------------------------------------ whole renders

const W: u32 = 48;

/// pt reference of the Cornell-like box, 48×48 at 512 spp (seed 99).
fn cornell_reference() -> &'static Vec<f32> {
    static R: OnceLock<Vec<f32>> = OnceLock::new();
    R.get_or_init(|| render(&cornell(), "pt", W, W, 512, 99, 0, json!({})).rgba)
}

fn records(out: &penumbra::render::RenderOutput) -> u64 {
    out.report["method_stats"]["records"][0].as_u64().unwrap()
}

#[test]
fn gradients_lower_the_error_at_the_same_records() {
    let s = cornell();
    let reference = cornell_reference();
    let base = json!({"rays": 256, "kappa": 0.7, "r_max": 12.0, "secondary": "path"});
    let mut with = base.clone();
    with["gradients"] = json!(true);
    let mut without = base.clone();
    without["gradients"] = json!(false);
    let a = render(&s, "ic", W, W, 16, 1, 0, with);
    let b = render(&s, "ic", W, W, 16, 1, 0, without);
    assert_eq!(records(&a), records(&b), "the same records either way");
    let (ea, eb) = (rel_mse(&a.rgba, reference), rel_mse(&b.rgba, reference));
    println!(
        "records {}: rel_mse with gradients {ea:.5}, without {eb:.5}",
        records(&a)
    );
    assert!(ea < eb * 0.95, "gradients {ea} vs none {eb}");
}

/// Records (world space) of an ic render with a cache file.
fn saved_records(scene: &Scene, eye: DVec3, settings: serde_json::Value, tag: &str) -> Vec<Record> {
    let path = std::env::temp_dir().join(format!("penumbra-ic-{tag}-{}.cache", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let mut st = settings.clone();
    st["cache_file"] = json!(path.to_str().unwrap());
    render(scene, "ic", W, W, 1, 1, 0, st.clone());
    let kappa = settings["kappa"].as_f64().unwrap_or(1.0) as f32;
    let mut caches = vec![Cache::new(Vec3::ZERO, 10.0, kappa, true, true)];
    penumbra::cache::file::load(&path, &mut caches, DVec3::ZERO).unwrap();
    let _ = std::fs::remove_file(&path);
    let _ = eye;
    caches.remove(0).records
}

#[test]
fn kappa_controls_density_and_records_crowd_into_corners() {
    let s = cornell();
    let eye = DVec3::new(0.5, -1.3, 0.5);
    let mut last = 0;
    for kappa in [0.5, 1.0, 2.0, 4.0] {
        let set = json!({"rays": 64, "kappa": kappa, "secondary": "direct", "r_max": 20.0});
        let o = render(&s, "ic", W, W, 1, 1, 0, set);
        let n = records(&o);
        println!("kappa {kappa}: {n} records");
        assert!(n > last, "kappa {kappa}: {n} records, not more than {last}");
        last = n;
    }
    // corners: within 5 cm of two faces of the room; open: ≥ 20 cm from every face and block
    let recs = saved_records(
        &s,
        eye,
        json!({"rays": 64, "kappa": 2.0, "secondary": "direct", "r_max": 20.0}),
        "kappa",
    );
    let near = |x: f32| !(0.05..=0.95).contains(&x);
    let (mut corner, mut open) = (Vec::new(), Vec::new());
    for r in &recs {
        let p = r.p;
        let faces = near(p.x) as u32 + near(p.z) as u32 + (p.y > 0.95) as u32;
        let in_block =
            |lo: [f32; 3], hi: [f32; 3]| (0..3).all(|i| p[i] > lo[i] - 0.2 && p[i] < hi[i] + 0.2);
        let free = [p.x, 1.0 - p.x, p.z, 1.0 - p.z, 1.0 - p.y]
            .iter()
            .all(|&d| d >= 0.2)
            || (p.z < 0.01
                && (0.2..0.8).contains(&p.x)
                && !in_block([0.55, 0.15, 0.0], [0.85, 0.45, 0.3])
                && !in_block([0.15, 0.5, 0.0], [0.45, 0.8, 0.6]));
        if faces >= 2 {
            corner.push(r.r);
        } else if free {
            open.push(r.r);
        }
    }
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len().max(1) as f32;
    println!(
        "{} records: {} in corners (mean R {:.4}), {} in the open (mean R {:.4})",
        recs.len(),
        corner.len(),
        mean(&corner),
        open.len(),
        mean(&open)
    );
    assert!(corner.len() >= 5 && open.len() >= 5);
    assert!(mean(&corner) < 0.7 * mean(&open));
}

#[test]
fn deterministic_at_any_thread_count() {
    let s = cornell();
    for sec in ["path", "cache"] {
        let set = json!({"rays": 64, "kappa": 1.0, "secondary": sec});
        let a = render(&s, "ic", 32, 32, 2, 5, 1, set.clone());
        let b = render(&s, "ic", 32, 32, 2, 5, 2, set);
        assert_eq!(
            a.report["method_stats"]["records"],
            b.report["method_stats"]["records"]
        );
        assert!(
            a.rgba == b.rgba,
            "{sec}: images differ between 1 and 2 threads"
        );
        assert!(a.aovs == b.aovs, "{sec}: AOVs differ");
    }
}

#[test]
fn a_crop_is_exactly_the_crop_of_the_full_render() {
    let s = cornell();
    let set = json!({"rays": 64, "secondary": "path"});
    let full = render(&s, "ic", 32, 32, 2, 5, 0, set.clone());
    let opts = penumbra::render::RenderOptions {
        method: "ic".into(),
        spp: Some(2),
        width: 32,
        height: 32,
        seed: 5,
        crop: Some(penumbra::film::Rect {
            x: 8,
            y: 4,
            w: 12,
            h: 20,
        }),
        settings: set.as_object().unwrap().clone(),
        ..Default::default()
    };
    let crop = penumbra::render::render(&s, &opts, &mut |_| true).unwrap();
    for y in 0..20 {
        for x in 0..12 {
            let a = &crop.rgba[(y * 12 + x) * 4..][..4];
            let b = &full.rgba[((y + 4) * 32 + x + 8) * 4..][..4];
            assert_eq!(a, b, "pixel ({x}, {y}) of the crop");
        }
    }
}

/// The behind test and neighbour clamping on hand-made records.
#[test]
fn behind_test_and_neighbour_clamping() {
    use penumbra::cache::weight::{in_front, usable};
    let rec = |p: Vec3, r: f32| Record {
        p,
        n: Vec3::Z,
        r,
        r_min: 0.01,
        r_max: 10.0,
        e: Vec3::ONE,
        grad_t: [Vec3::ZERO; 3],
        grad_r: [Vec3::ZERO; 3],
    };
    let a = rec(Vec3::ZERO, 1.0);
    // 4 cm below the record's plane is within 5 % of R; 10 cm is "behind"
    assert!(!in_front(&a, Vec3::new(0.3, 0.0, -0.04), Vec3::Z));
    assert!(in_front(&a, Vec3::new(0.3, 0.0, -0.1), Vec3::Z));
    assert!(usable(&a, Vec3::new(0.3, 0.0, 0.2), Vec3::Z, 1.0).is_some());
    assert!(usable(&a, Vec3::new(0.3, 0.0, -0.1), Vec3::Z, 1.0).is_none());
    // the same at 1000× the scale
    let big = rec(Vec3::ZERO, 1000.0);
    assert!(in_front(&big, Vec3::new(300.0, 0.0, -100.0), Vec3::Z));
    assert!(!in_front(&big, Vec3::new(300.0, 0.0, -40.0), Vec3::Z));
    // normals 15° apart: the normal term exceeds 1
    let n15 = Vec3::new(15f32.to_radians().sin(), 0.0, 15f32.to_radians().cos());
    assert!(usable(&a, Vec3::ZERO, n15, 1.0).is_none());
    // neighbour clamping: a small record inside a big one's sphere shrinks it
    let mut c = Cache::new(Vec3::ZERO, 10.0, 1.0, true, true);
    c.insert(rec(Vec3::ZERO, 2.0));
    c.insert(rec(Vec3::new(0.5, 0.0, 0.0), 0.1));
    assert!(
        (c.records[0].r - 0.6).abs() < 1e-6,
        "R = {}",
        c.records[0].r
    );
    assert_eq!(c.records[1].r, 0.1);
    let mut c = Cache::new(Vec3::ZERO, 10.0, 1.0, true, false);
    c.insert(rec(Vec3::ZERO, 2.0));
    c.insert(rec(Vec3::new(0.5, 0.0, 0.0), 0.1));
    assert_eq!(c.records[0].r, 2.0);
}

#[test]
fn cache_file_round_trip_gives_the_identical_image() {
    let s = cornell();
    let path = std::env::temp_dir().join(format!("penumbra-ic-rt-{}.cache", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let set = json!({"rays": 64, "secondary": "cache", "cache_file": path.to_str().unwrap()});
    let a = render(&s, "ic", 32, 32, 2, 5, 0, set.clone());
    assert!(path.exists());
    let b = render(&s, "ic", 32, 32, 2, 5, 0, set);
    let _ = std::fs::remove_file(&path);
    assert_eq!(a.report["method_stats"]["loaded"], json!(false));
    assert_eq!(b.report["method_stats"]["loaded"], json!(true));
    assert_eq!(b.report["method_stats"]["record_rays"], json!(0));
    assert_eq!(
        a.report["method_stats"]["records"],
        b.report["method_stats"]["records"]
    );
    assert!(
        a.rgba == b.rgba,
        "the loaded cache renders a different image"
    );
    // a file that is not a cache is refused, naming the setting
    std::fs::write(&path, b"not a cache").unwrap();
    let opts = penumbra::render::RenderOptions {
        method: "ic".into(),
        spp: Some(1),
        width: 8,
        height: 8,
        settings: json!({"cache_file": path.to_str().unwrap()})
            .as_object()
            .unwrap()
            .clone(),
        ..Default::default()
    };
    let e = penumbra::render::render(&s, &opts, &mut |_| true)
        .err()
        .unwrap();
    let _ = std::fs::remove_file(&path);
    assert!(
        matches!(&e, penumbra::Error::Invalid(m) if m.contains("cache_file")),
        "{e:?}"
    );
}

#[test]
fn bad_settings_are_refused_clearly() {
    let s = cornell();
    let run = |set: serde_json::Value| {
        let opts = penumbra::render::RenderOptions {
            method: "ic".into(),
            spp: Some(1),
            width: 8,
            height: 8,
            settings: set.as_object().unwrap().clone(),
            ..Default::default()
        };
        penumbra::render::render(&s, &opts, &mut |_| true)
            .err()
            .unwrap()
    };
    let e = run(json!({"secondary": "radiosity"}));
    assert!(
        matches!(&e, penumbra::Error::Invalid(m) if m.contains("ic: setting 'secondary' = \"radiosity\"")
            && m.contains("direct, path, cache, photon")),
        "{e:?}"
    );
    let e = run(json!({"radius": "mean"}));
    assert!(
        matches!(&e, penumbra::Error::Invalid(m) if m.contains("'radius' = \"mean\"")
            && m.contains("harmonic, minimum")),
        "{e:?}"
    );
    let e = run(json!({"r_min": 5.0, "r_max": 2.0}));
    assert!(
        matches!(&e, penumbra::Error::Invalid(m) if m.contains("r_max")),
        "{e:?}"
    );
    let e = run(json!({"kappa": -1.0}));
    assert!(
        matches!(&e, penumbra::Error::Invalid(m) if m.contains("kappa")),
        "{e:?}"
    );
}

#[test]
fn ic_beats_pt_at_equal_error_on_the_cornell_box() {
    let s = cornell();
    let reference = cornell_reference();
    // measured (48×48, seed 1): ic 0.00300 with 101k rays (70 records);
    // pt 0.0096 at 16 spp (231k rays), 0.00195 at 64 spp (922k rays)
    let ic = render(
        &s,
        "ic",
        W,
        W,
        8,
        1,
        0,
        json!({"rays": 128, "kappa": 1.0, "r_max": 10.0}),
    );
    let e_ic = rel_mse(&ic.rgba, reference);
    let rays_ic = ic.report["rays"]["total"].as_f64().unwrap();
    let m_ic = mean_rgb(&ic.rgba);
    let m_ref = mean_rgb(reference);
    for c in 0..3 {
        let bias = m_ic[c] / m_ref[c] - 1.0;
        assert!(bias.abs() <= 0.03, "channel {c}: mean bias {bias}");
    }
    // pt with 3× the rays must still be worse
    let spp_pt = 24;
    let pt = render(&s, "pt", W, W, spp_pt, 1, 0, json!({}));
    let e_pt = rel_mse(&pt.rgba, reference);
    let rays_pt = pt.report["rays"]["total"].as_f64().unwrap();
    println!(
        "ic rel_mse {e_ic:.5} with {rays_ic} rays ({} records); pt {e_pt:.5} with {rays_pt} rays",
        records(&ic)
    );
    assert!(
        rays_pt >= 3.0 * rays_ic,
        "pt's budget {rays_pt} is not 3× ic's {rays_ic}"
    );
    assert!(
        e_ic < e_pt,
        "ic {e_ic} vs pt {e_pt} at {:.1}× the rays",
        rays_pt / rays_ic
    );
}

#[test]
fn photon_secondary_is_close_to_path_secondary() {
    // the hemisphere rays' indirect light from a photon map (20k photons, 64 nearest) instead
    // of path tracing: the same records' worth of error, the same mean
    let s = cornell();
    let reference = cornell_reference();
    let set = |sec: &str| json!({"rays": 128, "kappa": 1.0, "r_max": 10.0, "secondary": sec, "photons": 20000});
    let ph = render(&s, "ic", W, W, 8, 1, 0, set("photon"));
    let pa = render(&s, "ic", W, W, 8, 1, 0, set("path"));
    let (e_ph, e_pa) = (rel_mse(&ph.rgba, reference), rel_mse(&pa.rgba, reference));
    let (m_ph, m_ref) = (mean_rgb(&ph.rgba), mean_rgb(reference));
    println!(
        "photon secondary rel_mse {e_ph:.5} ({} rays), path {e_pa:.5} ({} rays); mean {m_ph:?} vs {m_ref:?}",
        ph.report["rays"]["total"], pa.report["rays"]["total"]
    );
    for c in 0..3 {
        let bias = m_ph[c] / m_ref[c] - 1.0;
        assert!(bias.abs() <= 0.03, "channel {c}: mean bias {bias}");
    }
    // measured: photon 0.00204 with 99k rays (photon paths included), path 0.00300 with 101k
    assert!(e_ph < e_pa, "photon {e_ph} vs path {e_pa}");
    // deterministic: the photon map is traced in a fixed order
    let again = render(&s, "ic", W, W, 8, 1, 2, set("photon"));
    assert_eq!(again.rgba, ph.rgba);
}

#[test]
fn ao_caching_is_close_to_uncached_ao() {
    let s = cornell();
    let plain = render(&s, "ao", W, W, 64, 1, 0, json!({"samples": 4}));
    // the defaults (kappa 1, R_max automatic: 7.5 px on a 48-pixel image)
    let cached = render(
        &s,
        "ao",
        W,
        W,
        4,
        1,
        0,
        json!({"cache": true, "cache_rays": 256}),
    );
    let e = rel_mse(&cached.rgba, &plain.rgba);
    let (a, b) = (mean_rgb(&cached.rgba)[0], mean_rgb(&plain.rgba)[0]);
    let n = cached.report["method_stats"]["records"].as_u64().unwrap();
    // measured: 100 records, rel_mse 0.0104, mean +2.4 % (sparse caches
    // overestimate; gradient terms unlimited: 0.0124, +2.9 %; and without
    // shrinking them: 0.015, +4.3 %)
    println!("AO cache: {n} records, rel_mse {e:.5} against uncached, mean {a:.4} vs {b:.4}");
    assert!(n > 10 && (n as u32) < W * W / 4);
    assert!((a / b - 1.0).abs() < 0.035, "mean AO {a} vs {b}");
    assert!(e < 0.016, "rel_mse {e}");
    assert!(cached.aovs.iter().any(|(name, _, _)| name == "ao_records"));
    // deterministic too
    let set = json!({"cache": true, "cache_rays": 64, "kappa": 2.0});
    let a = render(&s, "ao", 32, 32, 2, 5, 1, set.clone());
    let b = render(&s, "ao", 32, 32, 2, 5, 2, set);
    assert!(
        a.rgba == b.rgba && a.aovs == b.aovs,
        "AO caching differs between 1 and 2 threads"
    );
}
