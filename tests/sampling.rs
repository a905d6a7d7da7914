//! Chi-square tests of every sampling routine against its pdf, warp round
//! trips, and the sampler's determinism and stratification.

mod common;

use common::{chi2_cap, chi2_pvalue, chi2_sphere};
use glam::{Vec2, Vec3};
use penumbra::bsdf::{Bsdf, Frame};
use penumbra::lights::Light;
use penumbra::sampling::hash::Pcg32;
use penumbra::sampling::sampler::{PixelSampler, Sampler, SamplerKind};
use penumbra::sampling::sobol::{
    owen_scramble, owen_scramble_reversed, sobol, sobol_reference, sobol_reversed,
};
use penumbra::sampling::{Distribution1D, warp};

const N: usize = 400_000;
const ALPHA: f64 = 1e-4;

fn check(name: &str, p: f64) {
    assert!(
        p > ALPHA,
        "{name}: chi-square rejects the sampler against its pdf (p = {p:.3e})"
    );
}

#[test]
fn chi2_cosine_hemisphere() {
    let p = chi2_sphere(
        N,
        20,
        40,
        |u| Some(warp::cosine_hemisphere(u)),
        |w| warp::cosine_hemisphere_pdf(w) as f64,
        1,
    );
    check("cosine hemisphere", p);
}

#[test]
fn chi2_uniform_sphere() {
    let p = chi2_sphere(
        N,
        20,
        40,
        |u| Some(warp::uniform_sphere(u)),
        |_| warp::UNIFORM_SPHERE_PDF as f64,
        2,
    );
    check("uniform sphere", p);
}

#[test]
fn chi2_uniform_cone() {
    for cos_max in [0.2f32, 0.9, 0.99] {
        let p = chi2_cap(
            N,
            Vec3::Z,
            cos_max as f64,
            20,
            20,
            |u| Some(warp::uniform_cone(u, cos_max)),
            |w| {
                if w.z >= cos_max {
                    warp::uniform_cone_pdf(cos_max) as f64
                } else {
                    0.0
                }
            },
            3,
        );
        // a cone narrower than a bin puts all mass in the first ring: still a valid test
        check(&format!("cone cos_max={cos_max}"), p);
    }
    // tiny cones (tiny or far lights): directions stay inside, pdf stays finite
    let mut rng = Pcg32::new(5, 5);
    for omc in [1e-6f32, 1e-9, 1e-12] {
        let cos_max = 1.0 - omc as f64;
        for _ in 0..1000 {
            let w = warp::uniform_cone_omc(Vec2::new(rng.next_f32(), rng.next_f32()), omc);
            assert!(w.is_finite() && (w.length() - 1.0).abs() < 1e-5);
            assert!((w.z as f64) >= cos_max - 1e-7);
        }
        let pdf = 1.0 / (std::f64::consts::TAU * omc as f64);
        assert!(pdf.is_finite());
    }
}

#[test]
fn chi2_lambert_bsdf_both_sides() {
    let bsdf = Bsdf::Lambert {
        albedo: Vec3::splat(0.5),
    };
    for wo in [
        Vec3::new(0.3, 0.2, 0.9).normalize(),
        Vec3::new(0.1, -0.4, -0.6).normalize(),
    ] {
        let p = chi2_sphere(
            N,
            20,
            40,
            |u| bsdf.sample(wo, 0.5, u).map(|s| s.wi),
            |wi| bsdf.pdf(wo, wi) as f64,
            4,
        );
        check("lambert", p);
        // sample's pdf and f agree with pdf() and eval()
        let mut rng = Pcg32::new(9, 1);
        for _ in 0..1000 {
            let s = bsdf
                .sample(wo, 0.5, Vec2::new(rng.next_f32(), rng.next_f32()))
                .unwrap();
            assert!((s.pdf - bsdf.pdf(wo, s.wi)).abs() <= 1e-5 * s.pdf.max(1.0));
            assert!((s.f - bsdf.eval(wo, s.wi)).abs().max_element() < 1e-6);
        }
    }
}

/// Light sampling: directions from a shading point against pdf_li.
fn light_chi2(light: &Light, p: Vec3, seed: u64) -> f64 {
    // pdf of a direction: intersect the light shape (or the triangle) to get q, nq
    let pdf_of = |w: Vec3| -> f64 {
        let hit = match light {
            Light::Triangle { p: v, n, .. } => {
                let dn = w.dot(*n);
                if dn == 0.0 {
                    None
                } else {
                    let t = (v[0] - p).dot(*n) / dn;
                    let q = p + w * t;
                    let e0 = (v[1] - v[0]).cross(q - v[0]).dot(*n);
                    let e1 = (v[2] - v[1]).cross(q - v[1]).dot(*n);
                    let e2 = (v[0] - v[2]).cross(q - v[2]).dot(*n);
                    let inside = (e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0)
                        || (e0 <= 0.0 && e1 <= 0.0 && e2 <= 0.0);
                    (t > 0.0 && inside).then_some((t, *n))
                }
            }
            _ => light.intersect(p, w, f32::INFINITY),
        };
        match hit {
            Some((t, n)) => {
                // one-sided lights emit only toward −(n·w) < 0 side
                if light.le(n, -w).max_element() <= 0.0 {
                    return 0.0;
                }
                light.pdf_li(p, w, p + w * t, n, t) as f64
            }
            None => 0.0,
        }
    };
    chi2_sphere(
        N,
        64,
        64,
        |u| light.sample_li(p, u).map(|s| s.wi),
        pdf_of,
        seed,
    )
}

#[test]
fn chi2_light_sampling() {
    let sphere = Light::Sphere {
        center: Vec3::new(0.2, 0.1, 2.0),
        radius: 0.8,
        radiance: Vec3::ONE,
    };
    // on the cap the sphere subtends (bins aligned with its silhouette)
    let (c, r) = (Vec3::new(0.2, 0.1, 2.0), 0.8f32);
    let cos_max = (1.0 - (r * r / c.length_squared()) as f64).sqrt();
    let p = chi2_cap(
        N,
        c,
        cos_max,
        20,
        20,
        |u| sphere.sample_li(Vec3::ZERO, u).map(|s| s.wi),
        |w| {
            sphere
                .intersect(Vec3::ZERO, w, f32::INFINITY)
                .map_or(0.0, |(t, n)| {
                    sphere.pdf_li(Vec3::ZERO, w, w * t, n, t) as f64
                })
        },
        15,
    );
    check("sphere light (cap)", p);
    let rect = Light::Rect {
        center: Vec3::new(0.0, 0.3, 1.0),
        ex: Vec3::new(0.6, 0.0, 0.0),
        ey: Vec3::new(0.0, 0.4, 0.2),
        n: Vec3::new(0.0, -0.4, 0.8)
            .normalize()
            .cross(Vec3::X)
            .normalize()
            * -1.0,
        area: 0.0,
        radiance: Vec3::ONE,
        two_sided: true,
    };
    let rect = match rect {
        Light::Rect {
            center,
            ex,
            ey,
            radiance,
            two_sided,
            ..
        } => {
            let n = ex.cross(ey).normalize();
            Light::Rect {
                center,
                ex,
                ey,
                n,
                area: 4.0 * ex.cross(ey).length(),
                radiance,
                two_sided,
            }
        }
        _ => unreachable!(),
    };
    check("rect light", light_chi2(&rect, Vec3::ZERO, 6));
    let disk = Light::Disk {
        center: Vec3::new(0.3, 0.0, 1.0),
        ex: Vec3::new(0.7, 0.0, 0.0),
        ey: Vec3::new(0.0, 0.5, 0.0),
        n: Vec3::NEG_Z,
        area: std::f32::consts::PI * 0.35,
        radiance: Vec3::ONE,
        two_sided: false,
    };
    check("disk light", light_chi2(&disk, Vec3::ZERO, 7));
    let v = [
        Vec3::new(-0.5, -0.5, 1.0),
        Vec3::new(0.7, -0.2, 1.2),
        Vec3::new(0.0, 0.8, 0.8),
    ];
    let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
    let n = if n.z > 0.0 { -n } else { n }; // face the origin
    let tri = Light::Triangle {
        p: v,
        n,
        area: 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length(),
        radiance: Vec3::ONE,
        two_sided: false,
        shaded: None,
    };
    check("triangle light", light_chi2(&tri, Vec3::ZERO, 8));
}

#[test]
fn chi2_triangle_and_disk_area() {
    // uniform in area: bin the unit square's image and compare with area fractions
    let mut rng = Pcg32::new(3, 3);
    let bins = 16usize;
    let (mut obs_t, mut obs_d) = (vec![0.0; bins * bins], vec![0.0; bins * bins]);
    for _ in 0..N {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let b = warp::uniform_triangle(u); // triangle (0,0),(1,0),(0,1) in (b1, b2)
        let (i, j) = (
            ((b.x * bins as f32) as usize).min(bins - 1),
            ((b.y * bins as f32) as usize).min(bins - 1),
        );
        obs_t[j * bins + i] += 1.0;
        let d = warp::uniform_disk(u) * 0.5 + Vec2::splat(0.5);
        let (i, j) = (
            ((d.x * bins as f32) as usize).min(bins - 1),
            ((d.y * bins as f32) as usize).min(bins - 1),
        );
        obs_d[j * bins + i] += 1.0;
    }
    let sub = 64;
    let (mut exp_t, mut exp_d) = (vec![0.0; bins * bins], vec![0.0; bins * bins]);
    for j in 0..bins {
        for i in 0..bins {
            let (mut it, mut id) = (0.0, 0.0);
            for a in 0..sub {
                for b in 0..sub {
                    let x = (i as f64 + (a as f64 + 0.5) / sub as f64) / bins as f64;
                    let y = (j as f64 + (b as f64 + 0.5) / sub as f64) / bins as f64;
                    if x + y <= 1.0 {
                        it += 2.0;
                    }
                    if (x - 0.5).powi(2) + (y - 0.5).powi(2) <= 0.25 {
                        id += 1.0 / (std::f64::consts::PI * 0.25);
                    }
                }
            }
            let cell = 1.0 / (bins * bins) as f64 / (sub * sub) as f64;
            exp_t[j * bins + i] = it * cell * N as f64;
            exp_d[j * bins + i] = id * cell * N as f64;
        }
    }
    // sub-sampled boundaries make the expected counts approximate: allow 1e-6
    assert!(
        chi2_pvalue(&obs_t, &exp_t) > 1e-6,
        "triangle warp not uniform"
    );
    assert!(chi2_pvalue(&obs_d, &exp_d) > 1e-6, "disk warp not uniform");
}

#[test]
fn warp_round_trips() {
    let mut rng = Pcg32::new(11, 5);
    let mut worst = 0.0f32;
    for _ in 0..100_000 {
        let u = Vec2::new(
            rng.next_f32() * 0.999 + 0.0005,
            rng.next_f32() * 0.999 + 0.0005,
        );
        let cases: [(Vec2, &str); 5] = [
            (
                warp::cosine_hemisphere_inverse(warp::cosine_hemisphere(u)),
                "cosine",
            ),
            (
                warp::uniform_sphere_inverse(warp::uniform_sphere(u)),
                "sphere",
            ),
            (
                warp::uniform_cone_inverse(warp::uniform_cone(u, 0.3), 0.3),
                "cone",
            ),
            (warp::uniform_disk_inverse(warp::uniform_disk(u)), "disk"),
            (
                warp::uniform_triangle_inverse(warp::uniform_triangle(u)),
                "triangle",
            ),
        ];
        for (v, name) in cases {
            let e = (v - u).abs().max_element();
            worst = worst.max(e);
            assert!(e < 2e-3, "{name}: inverse(warp({u})) = {v}");
        }
    }
    assert!(worst < 2e-3);
}

#[test]
fn stratified_cosine_cells_match_the_lecture_formula() {
    // (θ, φ) = (arccos √(1 − (j+ζ₁)/M), 2π (k+ζ₂)/N)
    let (m, n) = (7u32, 13u32);
    for j in 0..m {
        for k in 0..n {
            let z = Vec2::new(0.37, 0.61);
            let w = warp::stratified_cosine(j, k, m, n, z);
            let theta = (1.0 - (j as f32 + z.x) / m as f32).sqrt().acos();
            let phi = std::f32::consts::TAU * (k as f32 + z.y) / n as f32;
            let e = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            assert!((w - e).length() < 1e-5);
        }
    }
}

#[test]
fn frame_is_orthonormal() {
    let mut rng = Pcg32::new(1, 1);
    for _ in 0..10000 {
        let n = warp::uniform_sphere(Vec2::new(rng.next_f32(), rng.next_f32()));
        let f = Frame::from_normal(n);
        assert!((f.s.length() - 1.0).abs() < 1e-4 && (f.t.length() - 1.0).abs() < 1e-4);
        assert!(f.s.dot(f.t).abs() < 1e-4 && f.s.dot(n).abs() < 1e-4 && f.t.dot(n).abs() < 1e-4);
        let v = Vec3::new(0.3, -0.5, 0.8);
        assert!((f.to_world(f.to_local(v)) - v).length() < 1e-5);
    }
}

#[test]
fn sobol_dimensions_are_stratified_and_samplers_deterministic() {
    for d in 0..4 {
        for i in (0..1u32 << 20).step_by(97).chain([u32::MAX, 1 << 31]) {
            assert_eq!(sobol(i, d), sobol_reference(i, d));
        }
    }
    // each of the 4 dimensions: the first 2^k points hit each of 2^k intervals once
    for d in 0..4 {
        for k in [4u32, 8, 10] {
            let n = 1u32 << k;
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let b = (sobol(i, d) >> (32 - k)) as usize;
                assert!(
                    !seen[b],
                    "dim {d}: interval {b} hit twice in the first {n} points"
                );
                seen[b] = true;
            }
        }
    }
    // (0,2)-net property for dims (0,1): 2^k points, every 2^a x 2^(k-a) box once
    let k = 8u32;
    for a in 0..=k {
        let mut seen = vec![false; 1 << k];
        for i in 0..(1u32 << k) {
            let x = (sobol(i, 0) >> (32 - a.max(1))) as usize & ((1 << a) - 1);
            let y = if k - a == 0 {
                0
            } else {
                (sobol(i, 1) >> (32 - (k - a))) as usize
            };
            let cell = (y << a) | x;
            assert!(!seen[cell], "dims 0,1 not a (0,{k},2)-net at split {a}");
            seen[cell] = true;
        }
    }
    // scrambled values: deterministic, in [0,1), and uniform
    for kind in [SamplerKind::Sobol, SamplerKind::Independent] {
        let mut obs = vec![0.0; 32];
        for i in 0..65536u32 {
            let s = PixelSampler::new(kind, 12345, i, 7);
            for dim in [0u32, 1, 5, 9, 17] {
                let v = s.value(dim);
                assert!((0.0..1.0).contains(&v));
                assert_eq!(v, PixelSampler::new(kind, 12345, i, 7).value(dim));
            }
            obs[(s.value(6) * 32.0) as usize] += 1.0;
        }
        let exp = vec![65536.0 / 32.0; 32];
        assert!(chi2_pvalue(&obs, &exp) > ALPHA, "{kind:?} not uniform");
        // next_1d (cached groups) equals value(dim)
        let mut s = PixelSampler::new(kind, 99, 1234, 3);
        for dim in 0..40u32 {
            assert_eq!(s.next_1d(), PixelSampler::new(kind, 99, 1234, 3).value(dim));
        }
        // different seeds give different values
        assert_ne!(
            PixelSampler::new(kind, 1, 0, 1).value(0),
            PixelSampler::new(kind, 1, 0, 2).value(0)
        );
    }
}

#[test]
fn distribution_pmf_matches_frequencies() {
    let w = [0.0f32, 1.0, 3.0, 0.0, 6.0];
    let d = Distribution1D::new(&w);
    let mut rng = Pcg32::new(2, 2);
    let mut obs = vec![0.0; w.len()];
    for _ in 0..N {
        let (i, p) = d.sample(rng.next_f32()).unwrap();
        assert!((p - w[i] / 10.0).abs() < 1e-6);
        obs[i] += 1.0;
    }
    assert_eq!(obs[0], 0.0);
    assert_eq!(obs[3], 0.0);
    let exp: Vec<f64> = w.iter().map(|x| *x as f64 / 10.0 * N as f64).collect();
    assert!(chi2_pvalue(&obs, &exp) > ALPHA);
    assert!(Distribution1D::new(&[0.0, 0.0]).sample(0.5).is_none());
}

#[test]
fn bit_reversed_sobol_and_scramble_are_the_same_maps() {
    // the sampler works in bit-reversed coordinates; these identities make
    // its values the same bits as reversing around every step
    let mut rng = Pcg32::new(3, 5);
    for k in 0..200_000u32 {
        let y = if k < 1000 { k } else { rng.next_u32() };
        let seed = rng.next_u32();
        for d in 0..4 {
            assert_eq!(
                sobol_reversed(y, d),
                sobol(y.reverse_bits(), d).reverse_bits()
            );
        }
        assert_eq!(
            owen_scramble(y, seed),
            owen_scramble_reversed(y.reverse_bits(), seed).reverse_bits()
        );
    }
}
