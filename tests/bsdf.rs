//! BSDF tests: chi-square of `sample` against `pdf` over the whole sphere,
//! consistency of `sample` with `eval`/`pdf`, reciprocity and the adjoint,
//! energy (importance-sampled and brute-force directional albedo), the white
//! furnace with multiple-scattering compensation, smooth dielectric Fresnel,
//! delta flags, and the material dicts.

mod common;

use common::{chi2_pvalue, chi2_sphere};
use glam::{Vec2, Vec3};
use penumbra::bsdf::{
    Bsdf, Conductor, ConductorFresnel, Dielectric, Frame, Ggx, Principled, PrincipledParams,
    Transport,
};
use penumbra::sampling::hash::Pcg32;
use penumbra::scene::Material;
use serde_json::json;
use std::f64::consts::PI;

const N: usize = 400_000;
const ALPHA: f64 = 1e-4;

// ---------------------------------------------------------------- helpers

/// Direction at polar angle θ (degrees from +Z; > 90 is below) and azimuth φ.
fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
}

fn conductor(f0: f32, roughness: f32, anisotropic: f32, ms: bool) -> Bsdf {
    Bsdf::Conductor(Conductor::new(
        Ggx::from_roughness(roughness, anisotropic),
        ConductorFresnel::Schlick {
            f0: Vec3::splat(f0),
        },
        ms,
    ))
}

fn dielectric(ior: f32, roughness: f32, thin: bool) -> Bsdf {
    Bsdf::Dielectric(Dielectric::new(
        ior,
        Ggx::from_roughness(roughness, 0.0),
        thin,
        Vec3::ONE,
    ))
}

fn principled(p: PrincipledParams) -> Bsdf {
    Bsdf::Principled(Principled::new(&p))
}

/// A binning frame whose pole is horizontal and perpendicular to the plane of
/// incidence: the reflection and refraction peaks lie on its equator (where
/// cos-θ bins are narrow in angle), and the surface plane z = 0 is the
/// meridian φ' = ±90° (a bin boundary when the φ count is a multiple of 4).
fn aligned_frame(wo: Vec3) -> Frame {
    let h = Vec3::new(wo.x, wo.y, 0.0);
    let n = if h.length() < 1e-4 {
        Vec3::Y
    } else {
        Vec3::Z.cross(h).normalize()
    };
    Frame {
        s: Vec3::Z,
        t: n.cross(Vec3::Z),
        n,
    }
}

/// Chi-square of sampled directions against `pdf` on the whole sphere in
/// the bins of `frame` ((cos θ', φ'), `sub`² quadrature points per bin).
#[allow(clippy::too_many_arguments)]
fn chi2_frame(
    n: usize,
    frame: &Frame,
    theta_bins: usize,
    phi_bins: usize,
    sub: usize,
    mut sample: impl FnMut(Vec2) -> Option<Vec3>,
    pdf: impl Fn(Vec3) -> f64,
    seed: u64,
) -> f64 {
    let nb = theta_bins * phi_bins;
    let mut obs = vec![0.0f64; nb];
    let mut rng = Pcg32::new(seed, 11);
    for _ in 0..n {
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        if let Some(w) = sample(u) {
            let l = frame.to_local(w.normalize());
            let ct = ((1.0 - l.z as f64) / 2.0 * theta_bins as f64)
                .floor()
                .clamp(0.0, theta_bins as f64 - 1.0) as usize;
            let mut phi = (l.y as f64).atan2(l.x as f64);
            if phi < 0.0 {
                phi += 2.0 * PI;
            }
            let pb = (phi / (2.0 * PI) * phi_bins as f64)
                .floor()
                .clamp(0.0, phi_bins as f64 - 1.0) as usize;
            obs[ct * phi_bins + pb] += 1.0;
        }
    }
    let mut exp = vec![0.0f64; nb];
    let area = 2.0 / theta_bins as f64 * 2.0 * PI / phi_bins as f64;
    for t in 0..theta_bins {
        for p in 0..phi_bins {
            let mut acc = 0.0;
            for i in 0..sub {
                let z = 1.0 - 2.0 * (t as f64 + (i as f64 + 0.5) / sub as f64) / theta_bins as f64;
                let r = (1.0 - z * z).max(0.0).sqrt();
                for j in 0..sub {
                    let phi =
                        2.0 * PI * (p as f64 + (j as f64 + 0.5) / sub as f64) / phi_bins as f64;
                    let w = frame.to_world(Vec3::new(
                        (r * phi.cos()) as f32,
                        (r * phi.sin()) as f32,
                        z as f32,
                    ));
                    acc += pdf(w);
                }
            }
            exp[t * phi_bins + p] = acc / (sub * sub) as f64 * area * n as f64;
        }
    }
    chi2_pvalue(&obs, &exp)
}

/// Chi-square of the non-delta part of `b` at `wo` (delta samples are dropped:
/// `pdf` integrates to the non-delta probability).
fn chi2_bsdf(b: &Bsdf, wo: Vec3, seed: u64) -> f64 {
    let mut rc = Pcg32::new(seed, 3);
    chi2_frame(
        N,
        &aligned_frame(wo),
        20,
        40,
        20,
        |u| {
            let s = b.sample(wo, rc.next_f32(), u)?;
            (!s.delta).then_some(s.wi)
        },
        |wi| b.pdf(wo, wi) as f64,
        seed,
    )
}

/// Importance-sampled directional albedo ∫ f |cos θi| dωi (delta lobes included).
fn albedo_mc(b: &Bsdf, wo: Vec3, mode: Transport, n: usize, seed: u64) -> [f64; 3] {
    let mut rng = Pcg32::new(seed, 5);
    let mut acc = [0.0f64; 3];
    for _ in 0..n {
        let uc = rng.next_f32();
        let u = Vec2::new(rng.next_f32(), rng.next_f32());
        if let Some(s) = b.sample_mode(wo, uc, u, mode) {
            let w = s.f * (s.wi.z.abs() / s.pdf);
            assert!(w.is_finite(), "non-finite sample weight {w} at wo {wo}");
            for c in 0..3 {
                acc[c] += w[c] as f64;
            }
        }
    }
    acc.map(|x| x / n as f64)
}

/// Brute-force midpoint quadrature of the same integral (non-delta part) over
/// the sphere, on a fine grid of the aligned frame.
fn albedo_quad(b: &Bsdf, wo: Vec3, mode: Transport, nt: usize, np: usize) -> [f64; 3] {
    let frame = aligned_frame(wo);
    let mut acc = [0.0f64; 3];
    let dw = 2.0 / nt as f64 * 2.0 * PI / np as f64;
    for i in 0..nt {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / nt as f64;
        let r = (1.0 - z * z).max(0.0).sqrt();
        for j in 0..np {
            let phi = 2.0 * PI * (j as f64 + 0.5) / np as f64;
            let w = frame.to_world(Vec3::new(
                (r * phi.cos()) as f32,
                (r * phi.sin()) as f32,
                z as f32,
            ));
            let f = b.eval_mode(wo, w, mode) * w.z.abs();
            for c in 0..3 {
                acc[c] += f[c] as f64 * dw;
            }
        }
    }
    acc
}

fn mean3(a: [f64; 3]) -> f64 {
    (a[0] + a[1] + a[2]) / 3.0
}

fn check_p(name: &str, p: f64) {
    assert!(
        p > ALPHA,
        "{name}: chi-square rejects the sampler against its pdf (p = {p:.3e})"
    );
}

/// (name, bsdf) for every non-delta lobe set used by several tests.
fn rough_zoo() -> Vec<(String, Bsdf)> {
    let mut z: Vec<(String, Bsdf)> = Vec::new();
    for r in [0.2f32, 0.5, 1.0] {
        z.push((format!("conductor r={r}"), conductor(0.9, r, 0.0, true)));
    }
    z.push((
        "conductor r=0.4 aniso=0.8".into(),
        conductor(0.7, 0.4, 0.8, true),
    ));
    z.push((
        "conductor complex (gold) r=0.3".into(),
        Bsdf::Conductor(Conductor::new(
            Ggx::from_roughness(0.3, 0.0),
            ConductorFresnel::Complex {
                eta: Vec3::new(0.143, 0.374, 1.442),
                k: Vec3::new(3.983, 2.385, 1.603),
            },
            true,
        )),
    ));
    for r in [0.2f32, 0.5] {
        z.push((format!("dielectric r={r}"), dielectric(1.5, r, false)));
    }
    z.push((
        "dielectric r=0.35 ior=1.33".into(),
        dielectric(1.33, 0.35, false),
    ));
    z.push(("thin dielectric r=0.3".into(), dielectric(1.5, 0.3, true)));
    let d = PrincipledParams::default();
    z.push(("principled default".into(), principled(d)));
    z.push((
        "principled metallic=0.5 r=0.3 aniso=0.5".into(),
        principled(PrincipledParams {
            base_color: Vec3::new(0.9, 0.5, 0.2),
            metallic: 0.5,
            roughness: 0.3,
            anisotropic: 0.5,
            ..d
        }),
    ));
    z.push((
        "principled transmission=1 r=0.3".into(),
        principled(PrincipledParams {
            base_color: Vec3::new(0.9, 0.95, 1.0),
            transmission: 1.0,
            roughness: 0.3,
            ..d
        }),
    ));
    z.push((
        "principled transmission=0.5 coat=1 r=0.4".into(),
        principled(PrincipledParams {
            transmission: 0.5,
            coat: 1.0,
            coat_roughness: 0.25,
            roughness: 0.4,
            specular_ior_level: 0.8,
            ..d
        }),
    ));
    z.push((
        "principled black base r=0.25 level=1".into(),
        principled(PrincipledParams {
            base_color: Vec3::ZERO,
            roughness: 0.25,
            specular_ior_level: 1.0,
            ..d
        }),
    ));
    z
}

fn is_transmissive(name: &str) -> bool {
    name.contains("dielectric") || name.contains("transmission")
}

/// Viewing directions: outside, and for transmissive sets also inside
/// (below and beyond the critical angle of IOR 1.5, 41.8°).
fn views(name: &str) -> Vec<Vec3> {
    let mut v = vec![dir(5.0, 20.0), dir(50.0, 110.0), dir(80.0, 250.0)];
    if is_transmissive(name) {
        v.push(dir(180.0 - 25.0, 60.0));
        v.push(dir(180.0 - 65.0, 300.0));
    }
    v
}

// ---------------------------------------------------------------- chi-square

#[test]
fn chi2_rough_lobes_whole_sphere() {
    let mut seed = 100;
    let mut ps = Vec::new();
    for (name, b) in rough_zoo() {
        for wo in views(&name) {
            seed += 1;
            let p = chi2_bsdf(&b, wo, seed);
            ps.push(p);
            check_p(&format!("{name} wo={wo}"), p);
        }
    }
    let min = ps.iter().cloned().fold(1.0, f64::min);
    let mut sorted = ps.clone();
    sorted.sort_by(|a, b| a.partial_cmp(b).unwrap());
    eprintln!(
        "chi2 rough lobes: {} tests, p min {min:.3e}, median {:.3}, max {:.3}",
        ps.len(),
        sorted[sorted.len() / 2],
        sorted[sorted.len() - 1]
    );
}

#[test]
fn chi2_mixed_delta_and_diffuse() {
    // a smooth specular over diffuse: the non-delta part (diffuse) must match pdf
    let b = principled(PrincipledParams {
        roughness: 0.0,
        coat: 0.5,
        coat_roughness: 0.0,
        ..PrincipledParams::default()
    });
    assert!(b.has_smooth());
    for (k, wo) in [dir(30.0, 0.0), dir(75.0, 45.0), dir(120.0, 10.0)]
        .into_iter()
        .enumerate()
    {
        let mut rc = Pcg32::new(7 + k as u64, 3);
        let p = chi2_sphere(
            N,
            20,
            40,
            |u| {
                let s = b.sample(wo, rc.next_f32(), u)?;
                (!s.delta).then_some(s.wi)
            },
            |wi| b.pdf(wo, wi) as f64,
            40 + k as u64,
        );
        check_p(&format!("smooth principled (diffuse part) wo={wo}"), p);
    }
}

#[test]
fn chi2_detects_a_wrong_pdf() {
    // the test must be able to fail: a pdf for roughness 0.5 against samples of 0.4
    let a = conductor(0.9, 0.4, 0.0, true);
    let b = conductor(0.9, 0.5, 0.0, true);
    let wo = dir(40.0, 0.0);
    let mut rc = Pcg32::new(1, 3);
    let p = chi2_frame(
        N,
        &aligned_frame(wo),
        20,
        40,
        20,
        |u| a.sample(wo, rc.next_f32(), u).map(|s| s.wi),
        |wi| b.pdf(wo, wi) as f64,
        9,
    );
    assert!(
        p < 1e-6,
        "chi-square failed to reject a wrong pdf (p = {p:.3e})"
    );
}

// ---------------------------------------------------------------- consistency

fn all_zoo() -> Vec<(String, Bsdf)> {
    let mut z = rough_zoo();
    z.push((
        "lambert".into(),
        Bsdf::Lambert {
            albedo: Vec3::splat(0.5),
        },
    ));
    z.push(("smooth conductor".into(), conductor(0.9, 0.0, 0.0, true)));
    z.push(("smooth dielectric".into(), dielectric(1.5, 0.0, false)));
    z.push(("smooth thin dielectric".into(), dielectric(1.5, 0.0, true)));
    z.push((
        "smooth principled + coat".into(),
        principled(PrincipledParams {
            roughness: 0.0,
            coat: 1.0,
            transmission: 0.3,
            ..PrincipledParams::default()
        }),
    ));
    z.push((
        "principled default coat".into(),
        principled(PrincipledParams {
            coat: 1.0,
            metallic: 0.3,
            ..PrincipledParams::default()
        }),
    ));
    z.push((
        "conductor r=0.01 (sharp)".into(),
        conductor(1.0, 0.05, 0.0, true),
    ));
    z
}

#[test]
fn sample_agrees_with_eval_and_pdf() {
    let mut rng = Pcg32::new(3, 3);
    for (name, b) in all_zoo() {
        for mode in [Transport::Radiance, Transport::Importance] {
            let mut n_ok = 0;
            for i in 0..4000 {
                let wo = if i % 2 == 0 {
                    dir(rng.next_f32() * 89.9, rng.next_f32() * 360.0)
                } else {
                    dir(180.0 - rng.next_f32() * 89.9, rng.next_f32() * 360.0)
                };
                let Some(s) = b.sample_mode(
                    wo,
                    rng.next_f32(),
                    Vec2::new(rng.next_f32(), rng.next_f32()),
                    mode,
                ) else {
                    continue;
                };
                assert!(
                    s.f.is_finite() && s.pdf.is_finite() && s.pdf > 0.0 && s.wi.is_finite(),
                    "{name}: bad sample {s:?}"
                );
                assert!(
                    (s.wi.length() - 1.0).abs() < 1e-4,
                    "{name}: |wi| = {}",
                    s.wi.length()
                );
                let transmitted = s.wi.z * wo.z < 0.0;
                if transmitted {
                    assert!(s.eta > 0.0 && (s.eta != 1.0 || name.contains("thin")));
                } else {
                    assert_eq!(s.eta, 1.0, "{name}: reflection must report eta 1");
                }
                if s.delta {
                    continue;
                }
                n_ok += 1;
                let f = b.eval_mode(wo, s.wi, mode);
                let pdf = b.pdf(wo, s.wi);
                let tol = 2e-3 * f.max_element().max(1e-3);
                assert!(
                    (s.f - f).abs().max_element() <= tol,
                    "{name} {mode:?}: sample f {} vs eval {f} (wo {wo}, wi {})",
                    s.f,
                    s.wi
                );
                assert!(
                    (s.pdf - pdf).abs() <= 2e-3 * pdf.max(1e-3),
                    "{name}: sample pdf {} vs pdf {pdf}",
                    s.pdf
                );
            }
            if b.has_smooth() {
                assert!(n_ok > 1000, "{name}: only {n_ok} non-delta samples");
            }
        }
    }
}

#[test]
fn reciprocity_and_adjoint() {
    let mut rng = Pcg32::new(4, 4);
    let rnd = |rng: &mut Pcg32, below: bool| {
        let t = rng.next_f32() * 88.0 + 1.0;
        dir(if below { 180.0 - t } else { t }, rng.next_f32() * 360.0)
    };
    // every pair within 1 %, and at least 99 % of them within 1e-4 (f32 rounding
    // is amplified where a microfacet sits near the critical angle)
    let mut counts = [(0usize, 0usize); 3];
    let mut check = |k: usize, what: &str, a: Vec3, c: Vec3| {
        let d = (a - c).abs().max_element();
        let m = a.max_element().max(c.max_element());
        assert!(d <= 1e-2 * m + 1e-5, "{what}: {a} vs {c}");
        counts[k].0 += 1;
        if d > 1e-4 * m.max(1e-2) {
            counts[k].1 += 1;
        }
    };
    for (name, b) in all_zoo() {
        let layered = name.contains("principled");
        for _ in 0..3000 {
            let below = rng.next_f32() < 0.5;
            let wo = rnd(&mut rng, below);
            let wr = rnd(&mut rng, below);
            let wt = rnd(&mut rng, !below);
            // the importance-mode BSDF is the adjoint of the radiance-mode one
            for wi in [wr, wt] {
                let a = b.eval_mode(wo, wi, Transport::Radiance);
                let c = b.eval_mode(wi, wo, Transport::Importance);
                check(
                    0,
                    &format!("{name}: adjoint f_rad(wo, wi) vs f_imp(wi, wo) (wo {wo}, wi {wi})"),
                    a,
                    c,
                );
            }
            // plain reciprocity of reflection (layer weights depend on the view: not for principled)
            if !layered {
                let (a, c) = (b.eval(wo, wr), b.eval(wr, wo));
                check(
                    1,
                    &format!("{name}: reflection reciprocity (wo {wo}, wi {wr})"),
                    a,
                    c,
                );
            }
            // refraction: f(wi→wo)/η_o² = f(wo→wi)/η_i² (Veach 1997, eq. 5.14)
            if let Bsdf::Dielectric(d) = b
                && !d.thin_walled
            {
                let (eo, ei) = if wo.z > 0.0 {
                    (1.0, d.eta)
                } else {
                    (d.eta, 1.0)
                };
                let a = b.eval(wo, wt) / (eo * eo);
                let c = b.eval(wt, wo) / (ei * ei);
                check(
                    2,
                    &format!("{name}: generalised reciprocity of refraction (wo {wo}, wi {wt})"),
                    a,
                    c,
                );
            }
        }
    }
    for (k, what) in [
        "adjoint",
        "reflection reciprocity",
        "refraction reciprocity",
    ]
    .iter()
    .enumerate()
    {
        let (n, loose) = counts[k];
        assert!(
            n > 0 && loose * 100 <= n,
            "{what}: {loose} of {n} pairs differ by more than 1e-4"
        );
        eprintln!("{what}: {loose} of {n} pairs beyond 1e-4 relative");
    }
}

// ---------------------------------------------------------------- energy

#[test]
fn directional_albedo_bounded_and_estimates_agree() {
    let mut seed = 500;
    let mut report = Vec::new();
    for (name, b) in rough_zoo() {
        for wo in views(&name) {
            // energy is conserved in importance mode for the interfaces; the
            // view-weighted layering conserves it in radiance mode; radiance
            // mode from outside only compresses (1/η² < 1)
            let layered = name.contains("principled");
            let mode = if layered {
                Transport::Radiance
            } else {
                Transport::Importance
            };
            if layered && wo.z < 0.0 && name.contains("coat") {
                continue;
            }
            let mode = if layered && wo.z < 0.0 {
                Transport::Importance
            } else {
                mode
            };
            seed += 1;
            let mc = albedo_mc(&b, wo, mode, 200_000, seed);
            let q = albedo_quad(&b, wo, mode, 1000, 2000);
            for c in 0..3 {
                assert!(
                    mc[c] <= 1.0 + 1e-3 && q[c] <= 1.0 + 1e-3,
                    "{name} wo={wo}: albedo > 1 (mc {mc:?}, quadrature {q:?})"
                );
                let rel = (mc[c] - q[c]).abs() / q[c].max(0.05);
                assert!(
                    rel < 0.01,
                    "{name} wo={wo}: MC albedo {:.5} vs quadrature {:.5} ({:.2}%)",
                    mc[c],
                    q[c],
                    rel * 100.0
                );
            }
            report.push(format!(
                "{name} θo={:.0}°: {:.4}/{:.4}",
                wo.z.acos().to_degrees(),
                mean3(mc),
                mean3(q)
            ));
        }
    }
    eprintln!("albedo (MC/quadrature):\n  {}", report.join("\n  "));
}

#[test]
fn white_furnace_conductor_with_ms_compensation() {
    let mut worst: f64 = 0.0;
    let mut worst_aniso: f64 = 0.0;
    let mut seed = 900;
    for r in [0.05f32, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0] {
        for theta in [0.0f32, 30.0, 60.0, 75.0, 85.0] {
            seed += 1;
            let wo = dir(theta, 30.0);
            let a = mean3(albedo_mc(
                &conductor(1.0, r, 0.0, true),
                wo,
                Transport::Radiance,
                100_000,
                seed,
            ));
            assert!(
                (a - 1.0).abs() < 0.02,
                "white rough conductor r={r} θo={theta}: albedo {a:.4} (must be within 2% of 1)"
            );
            worst = worst.max((a - 1.0).abs());
            let a = mean3(albedo_mc(
                &conductor(1.0, r, 0.9, true),
                wo,
                Transport::Radiance,
                100_000,
                seed,
            ));
            assert!(
                (a - 1.0).abs() < 0.02,
                "white anisotropic conductor r={r} θo={theta}: albedo {a:.4}"
            );
            worst_aniso = worst_aniso.max((a - 1.0).abs());
        }
    }
    // without compensation the loss is large: the check above is meaningful
    let a = mean3(albedo_mc(
        &conductor(1.0, 1.0, 0.0, false),
        dir(60.0, 0.0),
        Transport::Radiance,
        100_000,
        1,
    ));
    assert!(
        a < 0.85,
        "single scattering should lose energy at r=1, got {a:.4}"
    );
    eprintln!(
        "white furnace: max |albedo - 1| = {worst:.4} (isotropic), {worst_aniso:.4} (anisotropic 0.9); single scattering r=1 θ=60°: {a:.4}"
    );
}

#[test]
fn white_furnace_principled_layers() {
    // base colour 1: specular over diffuse, coat over that, metal, all sum to ~1
    let d = PrincipledParams {
        base_color: Vec3::ONE,
        ..PrincipledParams::default()
    };
    let cases = [
        ("dielectric r=0.5", d),
        (
            "dielectric r=0.2 level=1",
            PrincipledParams {
                roughness: 0.2,
                specular_ior_level: 1.0,
                ..d
            },
        ),
        (
            "coat r=0.3 over dielectric",
            PrincipledParams {
                coat: 1.0,
                coat_roughness: 0.3,
                ..d
            },
        ),
        (
            "metallic r=0.7",
            PrincipledParams {
                metallic: 1.0,
                roughness: 0.7,
                ..d
            },
        ),
        (
            "coat over metallic 0.5",
            PrincipledParams {
                metallic: 0.5,
                coat: 0.7,
                coat_roughness: 0.1,
                ..d
            },
        ),
        (
            "smooth + smooth coat",
            PrincipledParams {
                roughness: 0.0,
                coat: 1.0,
                coat_roughness: 0.0,
                ..d
            },
        ),
    ];
    let mut worst: f64 = 0.0;
    for (k, (name, p)) in cases.iter().enumerate() {
        let b = principled(*p);
        for theta in [0.0f32, 45.0, 70.0, 85.0] {
            let a = mean3(albedo_mc(
                &b,
                dir(theta, 10.0),
                Transport::Radiance,
                100_000,
                70 + k as u64,
            ));
            assert!(
                (a - 1.0).abs() < 0.02,
                "white principled {name} θo={theta}: albedo {a:.4}"
            );
            worst = worst.max((a - 1.0).abs());
        }
    }
    eprintln!("white principled: max |albedo - 1| = {worst:.4}");
}

// ---------------------------------------------------------------- smooth dielectric

/// Fresnel from Snell's law in the sin/tan form (independent of the engine's).
fn fresnel_ref(cos_i: f64, eta: f64) -> f64 {
    let ti = cos_i.acos();
    let st = ti.sin() / eta;
    if st >= 1.0 {
        return 1.0;
    }
    let tt = st.asin();
    if ti < 1e-6 {
        return ((eta - 1.0) / (eta + 1.0)).powi(2);
    }
    let rs = ((ti - tt).sin() / (ti + tt).sin()).powi(2);
    let rp = ((ti - tt).tan() / (ti + tt).tan()).powi(2);
    0.5 * (rs + rp)
}

#[test]
fn smooth_dielectric_fresnel_energy_and_tir() {
    for ior in [1.33f32, 1.5, 2.4] {
        let b = dielectric(ior, 0.0, false);
        assert!(!b.has_smooth());
        for k in 0..=60 {
            let theta = k as f32 * 1.5; // 0..90
            for inside in [false, true] {
                let wo = if inside {
                    dir(180.0 - theta.min(89.9), 33.0)
                } else {
                    dir(theta.min(89.9), 33.0)
                };
                let cos = wo.z.abs() as f64;
                let eta_rel = if inside { 1.0 / ior as f64 } else { ior as f64 };
                let r_ref = fresnel_ref(cos, eta_rel);
                let refl = b
                    .sample_mode(wo, 0.0, Vec2::splat(0.5), Transport::Importance)
                    .unwrap();
                assert!(refl.delta && refl.wi.z * wo.z > 0.0);
                assert!((refl.wi - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-5);
                let r = (refl.f.x * refl.wi.z.abs()) as f64;
                assert!(
                    (r - r_ref).abs() < 2e-5 && (refl.pdf as f64 - r_ref).abs() < 2e-5,
                    "ior {ior} θ={theta} inside={inside}: R = {r}, expected {r_ref}"
                );
                let tr = b.sample_mode(wo, 0.999_999, Vec2::splat(0.5), Transport::Importance);
                if r_ref >= 1.0 - 1e-9 {
                    // total internal reflection: everything reflects
                    assert!(inside, "TIR from outside?");
                    assert!(tr.is_none_or(|s| s.wi.z * wo.z > 0.0));
                    assert!((refl.pdf - 1.0).abs() < 1e-6 && (r - 1.0).abs() < 1e-5);
                    continue;
                }
                let tr = tr.unwrap();
                assert!(
                    tr.delta && tr.wi.z * wo.z < 0.0,
                    "θ={theta}: no transmission"
                );
                let t = (tr.f.x * tr.wi.z.abs()) as f64;
                assert!(
                    (r + t - 1.0).abs() < 1e-5
                        && (tr.pdf as f64 + refl.pdf as f64 - 1.0).abs() < 1e-5,
                    "ior {ior} θ={theta} inside={inside}: R + T = {}",
                    r + t
                );
                assert!((tr.eta as f64 - eta_rel).abs() < 1e-6);
                // Snell's law
                let sin_o = (1.0 - cos * cos).sqrt();
                let sin_i = (1.0 - (tr.wi.z as f64).powi(2)).max(0.0).sqrt();
                assert!(
                    (sin_o - eta_rel * sin_i).abs() < 1e-5,
                    "Snell: {sin_o} vs {eta_rel}·{sin_i}"
                );
                // radiance mode scales transmission by 1/η²
                let trr = b
                    .sample_mode(wo, 0.999_999, Vec2::splat(0.5), Transport::Radiance)
                    .unwrap();
                let ratio = (trr.f.x / tr.f.x) as f64;
                assert!((ratio - 1.0 / (eta_rel * eta_rel)).abs() < 1e-5);
            }
        }
    }
}

#[test]
fn smooth_conductor_fresnel() {
    // Schlick mirror: f·cos/pdf = F0 + (1 − F0)(1 − μ)^5
    let b = conductor(0.6, 0.0, 0.0, true);
    // complex IOR: normal incidence ((n−1)² + k²) / ((n+1)² + k²), and the
    // mirror's weight follows the engine's exact formula at every angle
    let (n, k) = (0.27f32, 3.6f32);
    let c = Bsdf::Conductor(Conductor::new(
        Ggx::from_roughness(0.0, 0.0),
        ConductorFresnel::Complex {
            eta: Vec3::splat(n),
            k: Vec3::splat(k),
        },
        true,
    ));
    let f0 = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
    assert!((penumbra::bsdf::fresnel::conductor_channel(1.0, n, k) - f0).abs() < 1e-5);
    assert!((c.albedo().x - f0).abs() < 1e-5);
    // a conductor with k = 0 is a dielectric: both formulas agree
    for i in 0..=20 {
        let mu = i as f32 / 20.0;
        let a = penumbra::bsdf::fresnel::conductor_channel(mu, 1.7, 0.0) as f64;
        assert!(
            (a - fresnel_ref(mu.max(1e-6) as f64, 1.7)).abs() < 1e-4,
            "μ={mu}: {a}"
        );
    }
    for theta in [0.0f32, 30.0, 60.0, 80.0, 89.0] {
        for wo in [dir(theta, 40.0), dir(180.0 - theta, 40.0)] {
            let s = b.sample(wo, 0.3, Vec2::splat(0.4)).unwrap();
            assert!(s.delta && (s.wi - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-6);
            let w = s.f.x * s.wi.z.abs() / s.pdf;
            let mu = wo.z.abs();
            let schlick = 0.6 + 0.4 * (1.0 - mu).powi(5);
            assert!((w - schlick).abs() < 1e-5, "θ={theta}: {w} vs {schlick}");
            let s = c.sample(wo, 0.3, Vec2::splat(0.4)).unwrap();
            let w = s.f.x * s.wi.z.abs() / s.pdf;
            let e = penumbra::bsdf::fresnel::conductor_channel(mu, n, k);
            // (a metal's reflectance may dip below F0 near its principal angle)
            assert!((w - e).abs() < 1e-5 && w <= 1.0);
        }
    }
}

#[test]
fn thin_walled_smooth_sheet() {
    let b = dielectric(1.5, 0.0, true);
    for theta in [0.0f32, 20.0, 45.0, 70.0, 89.0] {
        for wo in [dir(theta, 10.0), dir(180.0 - theta, 10.0)] {
            let r = b
                .sample_mode(wo, 0.0, Vec2::splat(0.5), Transport::Radiance)
                .unwrap();
            let t = b
                .sample_mode(wo, 0.999_999, Vec2::splat(0.5), Transport::Radiance)
                .unwrap();
            assert!(r.delta && t.delta);
            assert!((t.wi + wo).length() < 1e-6, "straight through");
            assert_eq!(t.eta, 1.0);
            let rr = (r.f.x * r.wi.z.abs()) as f64;
            let tt = (t.f.x * t.wi.z.abs()) as f64;
            assert!((rr + tt - 1.0).abs() < 1e-5, "R + T = {}", rr + tt);
            let r1 = fresnel_ref(wo.z.abs() as f64, 1.5);
            assert!((rr - 2.0 * r1 / (1.0 + r1)).abs() < 1e-5);
        }
    }
}

// ---------------------------------------------------------------- flags

#[test]
fn delta_flags_and_has_smooth() {
    let d = PrincipledParams::default();
    let cases: Vec<(&str, Bsdf, bool)> = vec![
        (
            "lambert",
            Bsdf::Lambert {
                albedo: Vec3::splat(0.5),
            },
            true,
        ),
        ("mirror", conductor(0.9, 0.0, 0.0, true), false),
        ("rough metal", conductor(0.9, 0.3, 0.0, true), true),
        ("glass", dielectric(1.5, 0.0, false), false),
        ("sheet", dielectric(1.5, 0.0, true), false),
        ("rough glass", dielectric(1.5, 0.3, false), true),
        (
            "principled chrome",
            principled(PrincipledParams {
                metallic: 1.0,
                roughness: 0.0,
                ..d
            }),
            false,
        ),
        (
            "principled glass",
            principled(PrincipledParams {
                transmission: 1.0,
                roughness: 0.0,
                ..d
            }),
            false,
        ),
        (
            "principled smooth plastic",
            principled(PrincipledParams {
                roughness: 0.0,
                ..d
            }),
            true,
        ),
        (
            "principled chrome, rough coat",
            principled(PrincipledParams {
                metallic: 1.0,
                roughness: 0.0,
                coat: 1.0,
                coat_roughness: 0.3,
                ..d
            }),
            true,
        ),
    ];
    let mut rng = Pcg32::new(8, 8);
    for (name, b, smooth) in cases {
        assert_eq!(b.has_smooth(), smooth, "{name}: has_smooth");
        assert!(!b.is_black(), "{name}: is_black");
        let a = b.albedo();
        assert!(
            a.is_finite() && a.min_element() >= 0.0 && a.max_element() <= 1.0 + 1e-5,
            "{name}: albedo {a}"
        );
        let mut n_delta = 0;
        for _ in 0..500 {
            let wo = dir(rng.next_f32() * 85.0, rng.next_f32() * 360.0);
            if let Some(s) = b.sample(
                wo,
                rng.next_f32(),
                Vec2::new(rng.next_f32(), rng.next_f32()),
            ) {
                if s.delta {
                    n_delta += 1;
                    // delta directions have no density in eval / pdf
                    if !smooth {
                        assert_eq!(b.pdf(wo, s.wi), 0.0, "{name}");
                        assert_eq!(b.eval(wo, s.wi), Vec3::ZERO, "{name}");
                    }
                }
            }
        }
        if !smooth {
            assert!(
                n_delta > 450,
                "{name}: delta-only BSDF produced {n_delta}/500 delta samples"
            );
        } else if name.starts_with("principled smooth plastic") || name.contains("rough coat") {
            assert!(
                n_delta > 0 && n_delta < 500,
                "{name}: mixes delta and non-delta samples"
            );
        } else {
            assert_eq!(n_delta, 0, "{name}");
        }
    }
    assert!(Bsdf::Lambert { albedo: Vec3::ZERO }.is_black());
    assert!(
        principled(PrincipledParams {
            base_color: Vec3::ZERO,
            specular_ior_level: 0.0,
            ..d
        })
        .is_black()
    );
}

#[test]
fn robust_at_grazing_and_extreme_parameters() {
    let mut zoo = all_zoo();
    zoo.push((
        "conductor r=1 aniso=1".into(),
        conductor(0.5, 1.0, 1.0, true),
    ));
    zoo.push(("dielectric r=1".into(), dielectric(1.5, 1.0, false)));
    zoo.push(("dielectric ior=1".into(), dielectric(1.0, 0.3, false)));
    zoo.push(("dielectric ior<1".into(), dielectric(0.7, 0.3, false)));
    let mut rng = Pcg32::new(12, 1);
    for (name, b) in zoo {
        for wo in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::new(1.0, 0.0, 1e-4).normalize(),
            Vec3::new(0.0, 1.0, -1e-4).normalize(),
            Vec3::new(0.6, 0.8, 1e-7),
        ] {
            for _ in 0..300 {
                let u = Vec2::new(rng.next_f32(), rng.next_f32());
                if let Some(s) = b.sample(wo, rng.next_f32(), u) {
                    assert!(
                        s.f.is_finite() && s.pdf.is_finite() && s.wi.is_finite(),
                        "{name} wo={wo}: {s:?}"
                    );
                    let e = b.eval(wo, s.wi);
                    assert!(e.is_finite() && b.pdf(wo, s.wi).is_finite(), "{name}");
                }
            }
        }
    }
}

// ---------------------------------------------------------------- material dicts

#[test]
fn material_dicts() {
    let m = Material::from_dict("gold", &json!({"type": "conductor", "base_color": [1.0, 0.8, 0.3], "roughness": 0.3, "anisotropic": 0.2})).unwrap();
    assert!(matches!(m.bsdf, Bsdf::Conductor(_)) && m.alpha == 1.0);
    let m = Material::from_dict(
        "cu",
        &json!({"type": "conductor", "eta": [0.27, 0.68, 1.3], "k": [3.6, 2.6, 2.3]}),
    )
    .unwrap();
    assert!(
        matches!(m.bsdf, Bsdf::Conductor(c) if matches!(c.fresnel, ConductorFresnel::Complex { .. }))
    );
    let m = Material::from_dict("glass", &json!({"type": "dielectric", "ior": 1.45, "roughness": 0.1, "thin_walled": true, "transmission_color": [0.9, 1.0, 0.9]})).unwrap();
    assert!(matches!(m.bsdf, Bsdf::Dielectric(d) if d.thin_walled && d.eta == 1.45));
    let m = Material::from_dict("p", &json!({"type": "principled", "base_color": [0.5, 0.5, 0.5], "metallic": 0.5, "roughness": 0.4, "ior": 1.4, "specular_ior_level": 0.6, "transmission": 0.2, "coat": 0.3, "coat_roughness": 0.1, "coat_ior": 1.6, "anisotropic": 0.1, "emission": [1, 2, 3], "emission_two_sided": true, "alpha": 0.25})).unwrap();
    assert!(matches!(m.bsdf, Bsdf::Principled(_)));
    assert_eq!(
        (m.alpha, m.emission, m.emission_two_sided),
        (0.25, Vec3::new(1.0, 2.0, 3.0), true)
    );
    let m =
        Material::from_dict("d", &json!({"base_color": [0.2, 0.3, 0.4], "alpha": 0.0})).unwrap();
    assert!(matches!(m.bsdf, Bsdf::Lambert { .. }) && m.alpha == 0.0);

    let err = |v: serde_json::Value| Material::from_dict("x", &v).unwrap_err().to_string();
    assert!(
        err(json!({"type": "conductor", "roughness": 1.5}))
            .starts_with("material \"x\": 'roughness' must be in [0, 1]")
    );
    assert!(
        err(json!({"type": "principled", "metallic": -0.1}))
            .starts_with("material \"x\": 'metallic' must be in [0, 1]")
    );
    assert!(
        err(json!({"type": "dielectric", "ior": 0.0}))
            .starts_with("material \"x\": 'ior' must be > 0")
    );
    assert!(err(json!({"alpha": 2.0})).starts_with("material \"x\": 'alpha' must be in [0, 1]"));
    assert!(
        err(json!({"type": "diffuse", "roughness": 0.5}))
            .contains("'roughness' does not apply to a diffuse material")
    );
    assert!(err(json!({"type": "dielectric", "metallic": 0.5})).contains("does not apply"));
    assert!(
        err(json!({"type": "principled", "colour": [1, 1, 1]})).contains("unknown key 'colour'")
    );
    assert!(err(json!({"type": "plastic"})).contains("'plastic' is not a material type"));
    assert!(err(json!({"type": "conductor", "eta": [1, 1, 1]})).contains("'k' is required"));
    assert!(
        err(json!({"type": "conductor", "base_color": [1.2, 1, 1]}))
            .contains("'base_color' must be <= 1")
    );
    assert!(
        err(json!({"type": "principled", "roughness": "rough"}))
            .contains("'roughness' must be a number")
    );
    for e in [
        err(json!({"type": "conductor", "roughness": 1.5})),
        err(json!({"type": "diffuse", "ior": 1.5})),
    ] {
        assert!(e.starts_with("material \"x\""), "{e}");
    }
}

/// `eval_pdf` is the three calls it stands for, bit for bit (value in both transport modes,
/// both directions' densities), for every BSDF of the zoos and a mix, over directions on
/// both sides, grazing ones and the pole.
#[test]
fn eval_pdf_is_eval_and_both_pdfs() {
    let mut rng = Pcg32::new(7, 11);
    let mut zoo = all_zoo();
    let d = PrincipledParams::default();
    zoo.push((
        "principled coat=0.6 metallic=0.4 transmission=0.2".into(),
        principled(PrincipledParams {
            coat: 0.6,
            metallic: 0.4,
            transmission: 0.2,
            roughness: 0.35,
            ..d
        }),
    ));
    let parts = zoo.iter().map(|(_, b)| (0.3, b.clone())).take(3);
    zoo.push(("mix".into(), penumbra::bsdf::Mix::build(parts)));
    let mut dirs = vec![Vec3::Z, -Vec3::Z, dir(89.9, 10.0), dir(90.1, 200.0)];
    for _ in 0..60 {
        let z = 2.0 * rng.next_f32() - 1.0;
        let phi = 2.0 * std::f32::consts::PI * rng.next_f32();
        let r = (1.0 - z * z).max(0.0).sqrt();
        dirs.push(Vec3::new(r * phi.cos(), r * phi.sin(), z));
    }
    let mut checked = 0;
    for (name, b) in &zoo {
        for &wo in &dirs {
            for &wi in &dirs {
                for mode in [Transport::Radiance, Transport::Importance] {
                    let (f, p, pr) = b.eval_pdf(wo, wi, mode);
                    let f0 = b.eval_mode(wo, wi, mode);
                    let (p0, pr0) = (b.pdf(wo, wi), b.pdf(wi, wo));
                    let same = f.to_array().map(f32::to_bits) == f0.to_array().map(f32::to_bits)
                        && p.to_bits() == p0.to_bits()
                        && pr.to_bits() == pr0.to_bits();
                    assert!(
                        same,
                        "{name}: wo {wo} wi {wi} {mode:?}: eval_pdf ({f}, {p}, {pr}) vs ({f0}, {p0}, {pr0})"
                    );
                    checked += (f0.max_element() > 0.0) as usize;
                }
            }
        }
    }
    assert!(checked > 10_000, "only {checked} non-zero values compared");
}
