//! Shared helpers for the integration tests: chi-square against a pdf, and
//! tiny scene builders.
#![allow(dead_code, clippy::too_many_arguments, clippy::needless_range_loop)]

use glam::{Vec2, Vec3};
use penumbra::sampling::hash::Pcg32;
use penumbra::scene::{Mesh, Scene};
use serde_json::json;
use std::f64::consts::PI;

/// Regularised upper incomplete gamma Q(a, x) (series / continued fraction).
fn gamma_q(a: f64, x: f64) -> f64 {
    fn ln_gamma(z: f64) -> f64 {
        // Lanczos (g = 7, n = 9)
        let c = [
            0.999_999_999_999_809_9,
            676.520_368_121_885_1,
            -1_259.139_216_722_402_8,
            771.323_428_777_653_1,
            -176.615_029_162_140_6,
            12.507_343_278_686_905,
            -0.138_571_095_265_720_12,
            9.984_369_578_019_572e-6,
            1.505_632_735_149_311_6e-7,
        ];
        let z = z - 1.0;
        let mut s = c[0];
        for (i, ci) in c.iter().enumerate().skip(1) {
            s += ci / (z + i as f64);
        }
        let t = z + 7.5;
        0.5 * (2.0 * PI).ln() + (z + 0.5) * t.ln() - t + s.ln()
    }
    if x <= 0.0 {
        return 1.0;
    }
    if x < a + 1.0 {
        let mut sum = 1.0 / a;
        let mut term = sum;
        let mut n = a;
        for _ in 0..10000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - ln_gamma(a)).exp()
    } else {
        let mut b = x + 1.0 - a;
        let mut c = 1e300;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < 1e-300 {
                d = 1e-300;
            }
            c = b + an / c;
            if c.abs() < 1e-300 {
                c = 1e-300;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (-x + a * x.ln() - ln_gamma(a)).exp() * h
    }
}

/// Chi-square goodness of fit of `sample` against `pdf` on the sphere of
/// directions, binned in (cos θ, φ). Bins with expected < 5 are pooled.
/// Returns the p-value. `sample` may return None (no sample).
pub fn chi2_sphere(
    n: usize,
    theta_bins: usize,
    phi_bins: usize,
    sample: impl FnMut(Vec2) -> Option<Vec3>,
    pdf: impl Fn(Vec3) -> f64,
    seed: u64,
) -> f64 {
    chi2_cap(n, Vec3::Z, -1.0, theta_bins, phi_bins, sample, pdf, seed)
}

/// As [`chi2_sphere`] on the spherical cap cos θ ≥ `zmin` around `axis`
/// (bins aligned with the cap's edge); directions outside the cap are one
/// more bin whose expected count is what the pdf leaves outside.
#[allow(clippy::too_many_arguments)]
pub fn chi2_cap(
    n: usize,
    axis: Vec3,
    zmin: f64,
    theta_bins: usize,
    phi_bins: usize,
    mut sample: impl FnMut(Vec2) -> Option<Vec3>,
    pdf: impl Fn(Vec3) -> f64,
    seed: u64,
) -> f64 {
    let frame = penumbra::bsdf::Frame::from_normal(axis.normalize());
    let span = 1.0 - zmin;
    let mut rng = Pcg32::new(seed, 7);
    let nb = theta_bins * phi_bins;
    let mut obs = vec![0.0f64; nb + 1];
    let bin = |w: Vec3| -> usize {
        let w = frame.to_local(w.normalize());
        let z = w.z as f64;
        if z < zmin {
            return nb;
        }
        let ct = ((1.0 - z) / span * theta_bins as f64)
            .floor()
            .clamp(0.0, theta_bins as f64 - 1.0) as usize;
        let mut phi = (w.y as f64).atan2(w.x as f64);
        if phi < 0.0 {
            phi += 2.0 * PI;
        }
        let pb = (phi / (2.0 * PI) * phi_bins as f64)
            .floor()
            .clamp(0.0, phi_bins as f64 - 1.0) as usize;
        ct * phi_bins + pb
    };
    let mut produced = 0.0;
    for _ in 0..n {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        if let Some(w) = sample(u) {
            obs[bin(w)] += 1.0;
            produced += 1.0;
        }
    }
    // expected: integrate pdf over each bin with a sub-grid (dω = d(cos θ) dφ)
    let sub = 16;
    let mut exp = vec![0.0f64; nb + 1];
    for t in 0..theta_bins {
        for p in 0..phi_bins {
            let mut acc = 0.0;
            for i in 0..sub {
                for j in 0..sub {
                    let z = 1.0
                        - span * ((t as f64 + (i as f64 + 0.5) / sub as f64) / theta_bins as f64);
                    let phi =
                        2.0 * PI * (p as f64 + (j as f64 + 0.5) / sub as f64) / phi_bins as f64;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let w = frame.to_world(Vec3::new(
                        (r * phi.cos()) as f32,
                        (r * phi.sin()) as f32,
                        z as f32,
                    ));
                    acc += pdf(w);
                }
            }
            let area = span / theta_bins as f64 * 2.0 * PI / phi_bins as f64;
            exp[t * phi_bins + p] = acc / (sub * sub) as f64 * area * n as f64;
        }
    }
    let inside: f64 = exp[..nb].iter().sum();
    exp[nb] = if zmin > -1.0 {
        (produced - inside).max(0.0)
    } else {
        0.0
    };
    chi2_pvalue(&obs, &exp)
}

/// Pearson chi-square p-value with pooling of small expected counts.
pub fn chi2_pvalue(obs: &[f64], exp: &[f64]) -> f64 {
    let mut idx: Vec<usize> = (0..obs.len()).collect();
    idx.sort_by(|&a, &b| exp[a].partial_cmp(&exp[b]).unwrap());
    let (mut chsq, mut dof) = (0.0, 0i64);
    let (mut pool_o, mut pool_e) = (0.0, 0.0);
    for &i in &idx {
        // bins of (numerically) zero expected mass go to the pool: samples
        // there inflate the pooled term and fail the test
        if exp[i] < 5.0 {
            pool_o += obs[i];
            pool_e += exp[i];
            continue;
        }
        chsq += (obs[i] - exp[i]).powi(2) / exp[i];
        dof += 1;
    }
    if pool_e > 0.0 {
        chsq += (pool_o - pool_e).powi(2) / pool_e;
        dof += 1;
    }
    dof -= 1;
    assert!(dof > 0, "too few bins");
    gamma_q(dof as f64 / 2.0, chsq / 2.0)
}

/// An axis-aligned quad mesh (two triangles) in the plane z = 0, CCW seen from +Z.
pub fn quad(name: &str, half: f32) -> Mesh {
    let p = [
        -half, -half, 0.0, half, -half, 0.0, half, half, 0.0, -half, half, 0.0,
    ];
    Mesh::new(name, &p, &[0, 1, 2, 0, 2, 3], None, None, None).unwrap()
}

/// A 2 × 2 m quad in z = 0 with UVs (0,0)…(1,1) along x and y.
pub fn uv_quad(name: &str) -> Mesh {
    let p = [
        -1.0, -1.0, 0.0, 1.0, -1.0, 0.0, 1.0, 1.0, 0.0, -1.0, 1.0, 0.0,
    ];
    let uv = [0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
    Mesh::new(name, &p, &[0, 1, 2, 0, 2, 3], None, Some(&uv), None).unwrap()
}

/// A UV sphere of radius `r` (faces CCW seen from outside; `inward` flips them).
pub fn uv_sphere(name: &str, r: f32, nu: usize, nv: usize, inward: bool) -> Mesh {
    let mut p = Vec::new();
    for j in 0..=nv {
        let th = std::f32::consts::PI * j as f32 / nv as f32;
        for i in 0..nu {
            let ph = std::f32::consts::TAU * i as f32 / nu as f32;
            p.extend_from_slice(&[
                r * th.sin() * ph.cos(),
                r * th.sin() * ph.sin(),
                r * th.cos(),
            ]);
        }
    }
    let mut idx = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let a = (j * nu + i) as u32;
            let b = (j * nu + (i + 1) % nu) as u32;
            let c = ((j + 1) * nu + i) as u32;
            let d = ((j + 1) * nu + (i + 1) % nu) as u32;
            // outward CCW: (a, c, b), (b, c, d)
            if inward {
                idx.extend_from_slice(&[a, b, c, b, d, c]);
            } else {
                idx.extend_from_slice(&[a, c, b, b, c, d]);
            }
        }
    }
    Mesh::new(name, &p, &idx, None, None, None).unwrap()
}

/// Camera dict looking from `eye` toward `target` (+Z up).
pub fn look_at(eye: [f64; 3], target: [f64; 3], fov: f64) -> serde_json::Value {
    let e = glam::DVec3::from(eye);
    let f = (glam::DVec3::from(target) - e).normalize();
    let up = if f.z.abs() > 0.99 {
        glam::DVec3::Y
    } else {
        glam::DVec3::Z
    };
    let x = f.cross(up).normalize();
    let y = x.cross(f);
    let z = -f;
    let m = [
        [x.x, y.x, z.x, e.x],
        [x.y, y.y, z.y, e.y],
        [x.z, y.z, z.z, e.z],
        [0.0, 0.0, 0.0, 1.0],
    ];
    json!({"type": "pinhole", "transform": m, "fov": fov})
}

pub fn translate(t: [f64; 3]) -> glam::DMat4 {
    glam::DMat4::from_translation(glam::DVec3::from(t))
}

/// The white furnace: an inward-facing sphere of albedo `a` emitting `e`;
/// every pixel converges to e / (1 − a).
pub fn furnace(albedo: f32, emission: f32) -> Scene {
    let mut s = Scene::new();
    s.add_material("shell", &json!({"type": "diffuse", "base_color": [albedo, albedo, albedo], "emission": [emission, emission, emission]})).unwrap();
    let m = s.add_mesh(uv_sphere("shell", 1.0, 48, 24, true));
    s.add_instance(m, glam::DMat4::IDENTITY, "shell").unwrap();
    s.set_camera(&look_at([0.0, 0.0, 0.0], [1.0, 0.2, 0.1], 70.0))
        .unwrap();
    s
}

/// Render with the Rust API, ignoring events.
pub fn render(
    scene: &Scene,
    method: &str,
    w: u32,
    h: u32,
    spp: u32,
    seed: u64,
    threads: usize,
    settings: serde_json::Value,
) -> penumbra::render::RenderOutput {
    let opts = penumbra::render::RenderOptions {
        method: method.into(),
        spp: Some(spp),
        width: w,
        height: h,
        seed,
        threads,
        settings: settings.as_object().cloned().unwrap_or_default(),
        ..Default::default()
    };
    penumbra::render::render(scene, &opts, &mut |_| true).unwrap()
}

pub fn mean_rgb(img: &[f32]) -> [f64; 3] {
    let mut m = [0.0; 3];
    let n = img.len() / 4;
    for p in img.chunks_exact(4) {
        for c in 0..3 {
            m[c] += p[c] as f64;
        }
    }
    m.map(|x| x / n as f64)
}

/// Quads (4 corners each, CCW seen from the side they face) as one mesh.
pub fn quads_mesh(name: &str, quads: &[[[f32; 3]; 4]]) -> Mesh {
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
pub fn box_quads(lo: [f32; 3], hi: [f32; 3], inward: bool) -> Vec<[[f32; 3]; 4]> {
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

/// Add `quads` as one mesh of material `mat`, instanced once.
pub fn add(s: &mut Scene, name: &str, quads: &[[[f32; 3]; 4]], mat: u32) {
    let mut m = quads_mesh(name, quads);
    m.material_ids = vec![mat; m.indices.len()];
    let id = s.add_mesh(m);
    s.add_instance(id, glam::DMat4::IDENTITY, name).unwrap();
}

/// A Cornell-like box (1 m, Z up): white, red and green walls, two blocks,
/// a 0.25 m square emitter under the ceiling.
pub fn cornell() -> Scene {
    cornell_with(&[], 0, 0)
}

/// The Cornell-like box with Principled walls and blocks (roughness 0.5, a specular layer)
/// when `principled`, else Lambertian.
pub fn cornell_box(principled: bool) -> Scene {
    cornell_of(principled, &[], 0, 0)
}

/// The Cornell-like box with the materials `extra` added (indices 4, 5, …) and the short and
/// tall blocks made of materials `short` and `tall`.
pub fn cornell_with(extra: &[(&str, serde_json::Value)], short: u32, tall: u32) -> Scene {
    cornell_of(false, extra, short, tall)
}

fn cornell_of(
    principled: bool,
    extra: &[(&str, serde_json::Value)],
    short: u32,
    tall: u32,
) -> Scene {
    let mut s = Scene::new();
    let mat = |c: [f64; 3]| {
        if principled {
            json!({"type": "principled", "base_color": c, "roughness": 0.5})
        } else {
            json!({"base_color": c})
        }
    };
    s.add_material("white", &mat([0.73, 0.71, 0.68])).unwrap();
    s.add_material("red", &mat([0.63, 0.065, 0.05])).unwrap();
    s.add_material("green", &mat([0.14, 0.45, 0.09])).unwrap();
    s.add_material(
        "light",
        &json!({"base_color": [0.0, 0.0, 0.0], "emission": [17.0, 12.0, 4.0]}),
    )
    .unwrap();
    for (name, m) in extra {
        s.add_material(name, m).unwrap();
    }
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
        short,
    );
    add(
        &mut s,
        "tall",
        &box_quads([0.15, 0.5, 0.0], [0.45, 0.8, 0.6], false),
        tall,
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
