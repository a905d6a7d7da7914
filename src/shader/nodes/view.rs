//! View-dependent nodes: Fresnel and Layer Weight (Blender's formulas, as Cycles evaluates
//! them). They read the direction toward where the ray came from ([`ShadePoint::incoming`]:
//! the camera or the previous path vertex — for light paths the previous vertex toward the
//! light, as Cycles does) and whether the ray hit the back of the face.

use super::super::ShadePoint;
use glam::Vec3;

/// Unpolarised Fresnel reflectance of a dielectric of relative IOR `eta` at incidence cosine
/// `cosi` (1 under total internal reflection).
pub fn fresnel_dielectric_cos(cosi: f32, eta: f32) -> f32 {
    let c = cosi.abs();
    let g = eta * eta - 1.0 + c * c;
    if g <= 0.0 {
        return 1.0;
    }
    let g = g.sqrt();
    let a = (g - c) / (g + c);
    let b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
    0.5 * a * a * (1.0 + b * b)
}

/// The normal a view node uses: its input, which by default is the hit's shading normal —
/// flipped toward the ray on a back face, as Cycles' `sd->N` (a linked normal is used as is).
fn facing_normal(n: Vec3, sp: &ShadePoint) -> Vec3 {
    if sp.backfacing && n == sp.normal {
        -n
    } else {
        n
    }
}

/// Fresnel node: `ior`, `normal` → fac.
pub fn fresnel(ior: f32, n: Vec3, sp: &ShadePoint) -> f32 {
    let n = facing_normal(n, sp);
    let eta = ior.max(1e-5);
    let eta = if sp.backfacing { 1.0 / eta } else { eta };
    fresnel_dielectric_cos(sp.incoming.dot(n), eta)
}

/// Layer Weight node: `blend`, `normal` → (fresnel, facing).
pub fn layer_weight(blend: f32, n: Vec3, sp: &ShadePoint) -> (f32, f32) {
    let n = facing_normal(n, sp);
    let cosi = sp.incoming.dot(n);
    let eta = (1.0 - blend).max(1e-5);
    let eta = if sp.backfacing { eta } else { 1.0 / eta };
    let fres = fresnel_dielectric_cos(cosi, eta);
    let mut facing = cosi.abs();
    if blend != 0.5 {
        let b = blend.clamp(0.0, 1.0 - 1e-5);
        let b = if b < 0.5 { 2.0 * b } else { 0.5 / (1.0 - b) };
        facing = facing.powf(b);
    }
    (fres, 1.0 - facing)
}

/// Light Path outputs the engine knows (ray depths and lengths are not carried).
pub const LIGHT_PATH_OUTPUTS: [(&str, crate::shader::Ty); 6] = [
    ("is_camera_ray", crate::shader::Ty::Float),
    ("is_shadow_ray", crate::shader::Ty::Float),
    ("is_diffuse_ray", crate::shader::Ty::Float),
    ("is_glossy_ray", crate::shader::Ty::Float),
    ("is_transmission_ray", crate::shader::Ty::Float),
    ("is_reflection_ray", crate::shader::Ty::Float),
];

/// Light Path: 1 / 0 per output of [`LIGHT_PATH_OUTPUTS`] from the ray kind (all 0 without
/// a ray). A reflection ray is a diffuse or glossy one, as in Cycles.
pub fn light_path(sp: &ShadePoint) -> [f32; 6] {
    use crate::ray_kind::RayKind as K;
    let k = sp.ray;
    let is = |x: K| (k == Some(x)) as u8 as f32;
    [
        is(K::Camera),
        is(K::Shadow),
        is(K::Diffuse),
        is(K::Glossy),
        is(K::Transmission),
        (is(K::Diffuse) + is(K::Glossy)).min(1.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fresnel_limits() {
        // normal incidence: ((n − 1) / (n + 1))²
        assert!((fresnel_dielectric_cos(1.0, 1.5) - 0.04).abs() < 1e-6);
        // grazing: 1
        assert!((fresnel_dielectric_cos(1e-6, 1.5) - 1.0).abs() < 1e-3);
        // total internal reflection
        assert_eq!(fresnel_dielectric_cos(0.2, 1.0 / 1.5), 1.0);
        let sp = ShadePoint {
            incoming: Vec3::Z,
            normal: Vec3::Z,
            ..Default::default()
        };
        let (f, facing) = layer_weight(0.5, Vec3::Z, &sp);
        // blend 0.5: eta 1/0.5 = 2 → F0 = 1/9; facing 1 − |cos| = 0
        assert!((f - 1.0 / 9.0).abs() < 1e-6 && facing.abs() < 1e-6);
        assert!((fresnel(1.45, Vec3::Z, &sp) - (0.45f32 / 2.45).powi(2)).abs() < 1e-6);
    }
}
