//! The diffuse / rest and delta / smooth splits of every BSDF: the parts add
//! up to the whole (evaluation in both transport modes, and sampling: the
//! directional albedo of the whole equals the diffuse albedo plus the rest's),
//! each part samples its own pdf (chi-square), and a Principled BSDF that is
//! Lambertian in effect is the Lambert BSDF exactly.

mod common;

use common::{chi2_pvalue, chi2_sphere};
use glam::{Vec2, Vec3};
use penumbra::bsdf::{
    Bsdf, Conductor, ConductorFresnel, Dielectric, Ggx, Mix, Principled, PrincipledParams,
    Transport,
};
use penumbra::sampling::hash::Pcg32;

fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
}

fn principled(p: PrincipledParams) -> Bsdf {
    Bsdf::Principled(Principled::new(&p))
}

/// Every material type, and Principled with every layer weight (and a
/// texture-replaced base colour).
fn zoo() -> Vec<(&'static str, Bsdf)> {
    let d = PrincipledParams::default();
    let base = Vec3::new(0.8, 0.5, 0.2);
    vec![
        ("lambert", Bsdf::Lambert { albedo: base }),
        (
            "conductor r=0.4",
            Bsdf::Conductor(Conductor::new(
                Ggx::from_roughness(0.4, 0.0),
                ConductorFresnel::Schlick { f0: base },
                true,
            )),
        ),
        (
            "dielectric r=0.3",
            Bsdf::Dielectric(Dielectric::new(
                1.5,
                Ggx::from_roughness(0.3, 0.0),
                false,
                Vec3::ONE,
            )),
        ),
        ("principled default", principled(d)),
        (
            "principled metallic=0.5 r=0.3",
            principled(PrincipledParams {
                base_color: base,
                metallic: 0.5,
                roughness: 0.3,
                ..d
            }),
        ),
        (
            "principled transmission=0.4 coat=0.7",
            principled(PrincipledParams {
                base_color: base,
                transmission: 0.4,
                coat: 0.7,
                coat_roughness: 0.2,
                roughness: 0.4,
                ..d
            }),
        ),
        (
            "principled smooth (delta spec over diffuse)",
            principled(PrincipledParams {
                base_color: base,
                roughness: 0.0,
                ..d
            }),
        ),
        (
            "principled smooth coat + metallic 0.3",
            principled(PrincipledParams {
                base_color: base,
                roughness: 0.5,
                metallic: 0.3,
                coat: 1.0,
                coat_roughness: 0.0,
                ..d
            }),
        ),
        (
            "principled textured base",
            principled(d).with_base_color(Vec3::new(0.1, 0.9, 0.4)),
        ),
        (
            "mix 0.7 lambert + 0.3 conductor",
            Mix::build([
                (0.7, Bsdf::Lambert { albedo: base }),
                (
                    0.3,
                    Bsdf::Conductor(Conductor::new(
                        Ggx::from_roughness(0.3, 0.0),
                        ConductorFresnel::Schlick { f0: base },
                        true,
                    )),
                ),
            ]),
        ),
        (
            "nested mix: smooth principled, mix(rough glass, lambert)",
            Mix::build([
                (
                    0.4,
                    principled(PrincipledParams {
                        base_color: base,
                        roughness: 0.0,
                        ..d
                    }),
                ),
                (
                    0.6,
                    Mix::build([
                        (
                            0.5,
                            Bsdf::Dielectric(Dielectric::new(
                                1.5,
                                Ggx::from_roughness(0.3, 0.0),
                                false,
                                Vec3::ONE,
                            )),
                        ),
                        (0.5, Bsdf::Lambert { albedo: base }),
                    ]),
                ),
            ]),
        ),
        (
            "add lambert + smooth mirror",
            Mix::build([
                (1.0, Bsdf::Lambert { albedo: base }),
                (
                    1.0,
                    Bsdf::Conductor(Conductor::new(
                        Ggx::from_roughness(0.0, 0.0),
                        ConductorFresnel::Schlick { f0: base },
                        true,
                    )),
                ),
            ]),
        ),
    ]
}

fn views() -> Vec<Vec3> {
    vec![
        dir(5.0, 20.0),
        dir(50.0, 110.0),
        dir(80.0, 250.0),
        dir(130.0, 40.0),
    ]
}

fn close(a: Vec3, b: Vec3, what: &str) {
    let tol = 1e-5 * (1.0 + a.abs().max_element().max(b.abs().max_element()));
    assert!(
        (a - b).abs().max_element() <= tol,
        "{what}: {a} != {b} (tolerance {tol})"
    );
}

#[test]
fn diffuse_plus_rest_is_the_whole_in_evaluation() {
    let mut rng = Pcg32::new(5, 1);
    for (name, b) in zoo() {
        let rest = b.without_diffuse();
        for _ in 0..2000 {
            let r = |rng: &mut Pcg32| common_dir(Vec2::new(rng.next_f32(), rng.next_f32()));
            let (wo, wi) = (r(&mut rng), r(&mut rng));
            for mode in [Transport::Radiance, Transport::Importance] {
                let view = if mode == Transport::Radiance { wo } else { wi };
                let same = wo.z * wi.z > 0.0;
                let fd = if same {
                    b.diffuse_albedo(view) / std::f32::consts::PI
                } else {
                    Vec3::ZERO
                };
                let fr = rest
                    .as_ref()
                    .map_or(Vec3::ZERO, |r| r.eval_mode(wo, wi, mode));
                close(
                    b.eval_mode(wo, wi, mode),
                    fd + fr,
                    &format!("{name} {mode:?} wo={wo} wi={wi}"),
                );
            }
            // the smooth part evaluates as the whole (eval has no delta lobes)
            if let Some(s) = b.only_smooth() {
                close(b.eval(wo, wi), s.eval(wo, wi), &format!("{name} smooth"));
            }
        }
        assert_eq!(
            b.has_diffuse(),
            b.diffuse_albedo(Vec3::Z).max_element() > 0.0,
            "{name}"
        );
    }
}

fn common_dir(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * std::f32::consts::PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Importance-sampled directional albedo ∫ f |cos| dωi (delta lobes included)
/// with its standard error, per channel mean.
fn albedo_mc(b: &Bsdf, wo: Vec3, n: usize, seed: u64) -> (f64, f64) {
    let mut rng = Pcg32::new(seed, 7);
    let (mut s, mut s2) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let uc = rng.next_f32();
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        let v = b.sample(wo, uc, u).map_or(0.0, |x| {
            (x.f * (x.wi.z.abs() / x.pdf)).element_sum() as f64 / 3.0
        });
        s += v;
        s2 += v * v;
    }
    let m = s / n as f64;
    (m, ((s2 / n as f64 - m * m).max(0.0) / n as f64).sqrt())
}

#[test]
fn parts_add_up_in_sampling() {
    const N: usize = 200_000;
    let mut seed = 10;
    for (name, b) in zoo() {
        for wo in views() {
            seed += 1;
            let (full, e_full) = albedo_mc(&b, wo, N, seed);
            // diffuse / rest
            let diffuse = if b.has_diffuse() {
                b.diffuse_albedo(wo).element_sum() as f64 / 3.0
            } else {
                0.0
            };
            let (rest, e_rest) = b
                .without_diffuse()
                .map_or((0.0, 0.0), |r| albedo_mc(&r, wo, N, seed + 1000));
            let sigma = (e_full * e_full + e_rest * e_rest).sqrt();
            assert!(
                (full - diffuse - rest).abs() <= 5.0 * sigma + 1e-4,
                "{name} wo={wo}: whole {full:.5} vs diffuse {diffuse:.5} + rest {rest:.5} (σ {sigma:.2e})"
            );
            // delta with probability q, smooth with 1 − q: the same total
            let q = b.delta_probability(wo) as f64;
            assert!((0.0..=1.0).contains(&q), "{name}: q = {q}");
            let (dl, e_dl) = b
                .only_delta()
                .map_or((0.0, 0.0), |r| albedo_mc(&r, wo, N, seed + 2000));
            let (sm, e_sm) = b
                .only_smooth()
                .map_or((0.0, 0.0), |r| albedo_mc(&r, wo, N, seed + 3000));
            let sigma = (e_full * e_full + e_dl * e_dl + e_sm * e_sm).sqrt();
            // only_delta / only_smooth are whole BSDFs restricted to their lobes:
            // their albedos add up to the whole's whatever q is
            assert!(
                (full - dl - sm).abs() <= 5.0 * sigma + 1e-4,
                "{name} wo={wo}: whole {full:.5} vs delta {dl:.5} + smooth {sm:.5}"
            );
            if b.only_delta().is_none() {
                assert_eq!(q, 0.0, "{name}: no delta lobe, q = {q}");
            }
            if b.only_smooth().is_none() {
                assert_eq!(q, 1.0, "{name}: only delta lobes, q = {q}");
            }
        }
    }
}

#[test]
fn every_part_samples_its_own_pdf() {
    let mut seed = 300;
    let mut ps = Vec::new();
    for (name, b) in zoo() {
        // the whole as a control of the binning
        let parts = [
            ("rest", b.without_diffuse()),
            ("smooth", b.only_smooth()),
            ("whole", Some(b)),
        ];
        for (part, p) in parts {
            let Some(p) = p else { continue };
            // a part equal to the whole is chi-square tested in tests/bsdf.rs
            if !p.has_smooth() {
                continue;
            }
            // (not at normal incidence: a transmission peak at the pole of the
            // (cos θ, φ) binning is too narrow for its bins)
            for wo in views().into_iter().skip(1) {
                seed += 1;
                let mut rc = Pcg32::new(seed, 3);
                let pv = chi2_sphere(
                    200_000,
                    16,
                    32,
                    |u| {
                        let s = p.sample(wo, rc.next_f32(), u)?;
                        (!s.delta).then_some(s.wi)
                    },
                    |wi| p.pdf(wo, wi) as f64,
                    seed,
                );
                ps.push((format!("{name} {part} wo={wo}"), pv));
            }
        }
    }
    // Šidák-corrected level over all tests
    let alpha = 1.0 - (1.0 - 1e-3f64).powf(1.0 / ps.len() as f64);
    for (what, p) in &ps {
        assert!(*p > alpha, "{what}: chi-square p = {p:.2e} < {alpha:.2e}");
    }
    // the test can fail: a pdf off by 20 % in one hemisphere
    let b = zoo()[3].1.without_diffuse().unwrap();
    let wo = dir(30.0, 0.0);
    let mut rc = Pcg32::new(1, 3);
    let obs_p = chi2_sphere(
        200_000,
        16,
        32,
        |u| b.sample(wo, rc.next_f32(), u).map(|s| s.wi),
        |wi| b.pdf(wo, wi) as f64 * if wi.x > 0.0 { 1.2 } else { 0.8 },
        9,
    );
    assert!(obs_p < 1e-6, "a wrong pdf passed: p = {obs_p}");
    let _ = chi2_pvalue;
}

#[test]
fn lambertian_principled_is_lambert() {
    let base = Vec3::new(0.7, 0.4, 0.1);
    let p = principled(PrincipledParams {
        base_color: base,
        roughness: 1.0,
        specular_ior_level: 0.0,
        ior: 1.0,
        ..PrincipledParams::default()
    });
    let l = Bsdf::Lambert { albedo: base };
    assert!(p.without_diffuse().is_none());
    let mut rng = Pcg32::new(2, 2);
    for _ in 0..1000 {
        let wo = common_dir(Vec2::new(rng.next_f32(), rng.next_f32()));
        let wi = common_dir(Vec2::new(rng.next_f32(), rng.next_f32()));
        assert_eq!(p.diffuse_albedo(wo), base);
        assert_eq!(p.eval(wo, wi), l.eval(wo, wi));
        assert_eq!(p.pdf(wo, wi), l.pdf(wo, wi));
        let (uc, u) = (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()));
        match (p.sample(wo, uc, u), l.sample(wo, uc, u)) {
            (Some(a), Some(b)) => {
                assert!((a.wi - b.wi).length() < 1e-6 && (a.pdf - b.pdf).abs() < 1e-6);
                close(a.f, b.f, "sample f");
            }
            (None, None) => {}
            (a, b) => panic!("one sampled, the other not: {a:?} {b:?}"),
        }
    }
}
