//! Keeping a perturbed shading normal usable (the correction normal maps and bump need).
//!
//! A normal map or bump can tilt the shading normal N so far that the viewer lies below
//! its hemisphere, or that the mirror direction of the view about N points into the
//! surface: the BSDF, evaluated in N's frame, then returns black where the geometry is lit
//! (black pixels at grazing angles — the classic normal-map artefact). N is bent back toward
//! the geometric normal Ng, on the viewer's side, the smallest amount along the arc from N
//! to Ng (found by bisection) that satisfies, with t = min(0.9·(I·Ng), 0.01) for the unit
//! view direction I:
//! - [`Validity::Specular`] (conductors, glass): the reflection R = 2(N·I)N − I leaves the
//!   surface, R·Ng ≥ t — Cycles' `ensure_valid_specular_reflection` for its glossy closures;
//! - [`Validity::Diffuse`] (Lambert, the Principled lobe set): the viewer is inside N's
//!   hemisphere, N·I ≥ t — Cycles leaves a diffuse closure's normal as it is; this is the
//!   least bend that keeps this engine's two-sided lobes from flipping to the far side.
//!
//! Unperturbed and mildly perturbed normals are left exactly as they are.
//!
//! Lambertian and microfacet lobes in N's frame keep cos θ_N ≤ 1 over the geometric
//! hemisphere, so the corrected normal never adds energy (tests/shader_normals.rs
//! checks a white furnace); the correction depends on the view, so a light path crossing
//! the same point sees the normal its own direction gives (as in Cycles).

use glam::Vec3;

/// Which condition the corrected normal meets (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Validity {
    Diffuse,
    Specular,
}

/// `n` corrected for the view `wi` (unit, toward the viewer) over the geometric normal `ng`;
/// the result is on `ng`'s side.
pub fn valid_normal(ng: Vec3, wi: Vec3, n: Vec3, validity: Validity) -> Vec3 {
    // work on the viewer's side
    let flip = wi.dot(ng) < 0.0;
    let (g, m) = if flip { (-ng, -n) } else { (ng, n) };
    let m = if m.dot(g) < 0.0 {
        // below the geometric surface: mirror it above
        (m - 2.0 * m.dot(g) * g).normalize_or_zero()
    } else {
        m
    };
    let threshold = (0.9 * wi.dot(g).abs()).min(0.01);
    let ok = |m: Vec3| match validity {
        Validity::Specular => (2.0 * m.dot(wi) * m - wi).dot(g) >= threshold,
        Validity::Diffuse => m.dot(wi) >= threshold,
    };
    let out = if m == Vec3::ZERO || !m.is_finite() {
        g
    } else if ok(m) {
        m
    } else {
        let (mut lo, mut hi) = (0.0f32, 1.0f32);
        for _ in 0..20 {
            let mid = 0.5 * (lo + hi);
            if ok((m + (g - m) * mid).normalize()) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        (m + (g - m) * hi).normalize()
    };
    if flip { -out } else { out }
}
