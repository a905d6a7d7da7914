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

/// Light Path outputs the engine knows (Is Singular / Volume Scatter Ray and Transparent
/// Depth are not carried).
pub const LIGHT_PATH_OUTPUTS: [(&str, crate::shader::Ty); 11] = [
    ("is_camera_ray", crate::shader::Ty::Float),
    ("is_shadow_ray", crate::shader::Ty::Float),
    ("is_diffuse_ray", crate::shader::Ty::Float),
    ("is_glossy_ray", crate::shader::Ty::Float),
    ("is_transmission_ray", crate::shader::Ty::Float),
    ("is_reflection_ray", crate::shader::Ty::Float),
    ("ray_length", crate::shader::Ty::Float),
    ("ray_depth", crate::shader::Ty::Float),
    ("diffuse_depth", crate::shader::Ty::Float),
    ("glossy_depth", crate::shader::Ty::Float),
    ("transmission_depth", crate::shader::Ty::Float),
];

/// Output bits of Light Path that read the path (length, depths): a program with them is
/// evaluated per path vertex, not memoised per hit.
pub const LIGHT_PATH_PATH_BITS: u32 = 0b111_1100_0000;

/// How many bounces a camera path made before the ray that found a point (Cycles'
/// `bounce`, `diffuse_bounce`, `glossy_bounce`, `transmission_bounce`). Known for `pt`'s
/// own path vertices only; elsewhere all zero (a camera ray's first hit is exact).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathDepth {
    pub depth: u16,
    pub diffuse: u16,
    pub glossy: u16,
    pub transmission: u16,
}

impl PathDepth {
    /// The depths after one more bounce of kind `k`.
    #[inline]
    pub fn after(self, k: crate::ray_kind::RayKind) -> PathDepth {
        use crate::ray_kind::RayKind as K;
        let inc = |x: u16, y: bool| x.saturating_add(y as u16);
        PathDepth {
            depth: inc(self.depth, true),
            diffuse: inc(self.diffuse, k == K::Diffuse),
            glossy: inc(self.glossy, k == K::Glossy),
            transmission: inc(self.transmission, k == K::Transmission),
        }
    }
}

/// Light Path: 1 / 0 per "Is … Ray" output of [`LIGHT_PATH_OUTPUTS`] from the ray kind (all
/// 0 without a ray; a reflection ray is a diffuse or glossy one, as in Cycles), then the
/// ray's length ([`ShadePoint::ray_length`]) and the path's depths.
pub fn light_path(sp: &ShadePoint) -> [f32; 11] {
    use crate::ray_kind::RayKind as K;
    let k = sp.ray;
    let is = |x: K| (k == Some(x)) as u8 as f32;
    let d = sp.path;
    [
        is(K::Camera),
        is(K::Shadow),
        is(K::Diffuse),
        is(K::Glossy),
        is(K::Transmission),
        (is(K::Diffuse) + is(K::Glossy)).min(1.0),
        sp.ray_length,
        d.depth as f32,
        d.diffuse as f32,
        d.glossy as f32,
        d.transmission as f32,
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
