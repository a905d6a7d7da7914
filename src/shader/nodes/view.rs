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

/// Light Path outputs, Blender's names (appended over the sessions: a program's register
/// layout keeps the old ones in place).
pub const LIGHT_PATH_OUTPUTS: [(&str, crate::shader::Ty); 14] = [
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
    ("is_singular_ray", crate::shader::Ty::Float),
    ("is_volume_scatter_ray", crate::shader::Ty::Float),
    ("transparent_depth", crate::shader::Ty::Float),
];

/// Output bits of Light Path that read the path (length, depths, singular, transparent
/// depth): a hit of a program with them carries its path's [`PathDepth`] (stamped by the
/// method that traced it, [`crate::world::Interaction::on_path`]).
pub const LIGHT_PATH_PATH_BITS: u32 = 0b10_1111_1100_0000;

/// Where the ray that found a point stands on its path (Cycles' `bounce`,
/// `diffuse_bounce`, `glossy_bounce`, `transmission_bounce`, `transparent_bounce` and
/// `PATH_RAY_SINGULAR`). Counted on every path that has a defined depth:
/// - camera paths of every method (pt, bdpt's and mlt's camera subpaths, the camera and
///   final-gather paths of ic / photon / vpl / pbgi, ao's camera hits): bounces since the
///   camera, as Cycles;
/// - light subpaths (lt, bdpt, mlt, the photon / vpl light paths): Cycles has none, and a
///   light vertex's depth seen from the camera is not known while the light path is
///   traced. Ray Depth there is 1 + the bounces since the light ([`PathDepth::OFF_CAMERA`]),
///   Diffuse / Glossy / Transmission Depth the bounces since the light by kind, and the ray
///   is a diffuse ray; where a light vertex is joined to the camera (lt, bdpt's t = 1) it
///   reads as the camera sees it: a camera ray, depths 0. So outputs that tell "seen by
///   the camera" from "not" agree with `pt` in every method; finer depth switches agree on
///   camera paths only (measured in tests/light_path18.rs);
/// - surfels (pbgi's point cloud): a diffuse ray at [`PathDepth::OFF_CAMERA`] (the cloud's
///   bounces are one radiance, not told apart by depth).
///
/// Saturating counts (255 at most). Transparent pass-throughs (cut-outs, alpha, per-hit
/// transparent mixes) count in `transparent` only and keep the ray's kind and singular
/// flag, as Cycles' transparent bounces do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathDepth {
    pub depth: u8,
    pub diffuse: u8,
    pub glossy: u8,
    pub transmission: u8,
    pub transparent: u8,
    /// The last bounce sampled a delta (singular) lobe.
    pub singular: bool,
}

impl PathDepth {
    /// Where a light path's first ray stands (and a point lit for a cache of its own, e.g.
    /// a surfel): Ray Depth 1, other depths 0. A light-path vertex not joined to the
    /// camera is at least one bounce from it, so "seen by the camera" switches (Ray Depth
    /// 0, Is Camera Ray) read the same on light paths as on camera paths.
    pub const OFF_CAMERA: PathDepth = PathDepth {
        depth: 1,
        diffuse: 0,
        glossy: 0,
        transmission: 0,
        transparent: 0,
        singular: false,
    };

    /// The depths after one more bounce of kind `k`; `delta`: sampled from a delta lobe.
    #[inline]
    pub fn after(self, k: crate::ray_kind::RayKind, delta: bool) -> PathDepth {
        use crate::ray_kind::RayKind as K;
        let inc = |x: u8, y: bool| x.saturating_add(y as u8);
        PathDepth {
            depth: inc(self.depth, true),
            diffuse: inc(self.diffuse, k == K::Diffuse),
            glossy: inc(self.glossy, k == K::Glossy),
            transmission: inc(self.transmission, k == K::Transmission),
            transparent: self.transparent,
            singular: delta,
        }
    }

    /// The depths after `n` more transparent pass-throughs.
    #[inline]
    pub fn through(self, n: u8) -> PathDepth {
        PathDepth {
            transparent: self.transparent.saturating_add(n),
            ..self
        }
    }
}

/// Light Path: 1 / 0 per "Is … Ray" output of [`LIGHT_PATH_OUTPUTS`] from the ray kind (all
/// 0 without a ray; a reflection ray is a diffuse or glossy one, as in Cycles), then the
/// ray's length ([`ShadePoint::ray_length`]) and the path's depths. Is Volume Scatter Ray
/// is always 0: the engine has no volumes.
pub fn light_path(sp: &ShadePoint) -> [f32; 14] {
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
        d.singular as u8 as f32,
        0.0,
        d.transparent as f32,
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
