//! The kind of ray a scattering makes (Cycles' ray types): transmission when the direction
//! crosses the surface, else diffuse or glossy by the BSDF. Visibility masks are tested
//! with it (`RenderScene::intersect`, next-event estimation's light options).

use crate::bsdf::Bsdf;
use crate::scene::RayKind;
use glam::Vec3;

/// The kind of a ray leaving toward `wi` from a vertex seen from `wo` (both local to the
/// shading frame); `delta`: sampled from a delta lobe. A Principled surface's reflection is
/// glossy only when it is a delta (mirror) reflection: its layers are not told apart here.
#[inline]
pub fn scatter_kind(bsdf: &Bsdf, wo: Vec3, wi: Vec3, delta: bool) -> RayKind {
    if wo.z * wi.z < 0.0 {
        return RayKind::Transmission;
    }
    match bsdf {
        Bsdf::Lambert { .. } => RayKind::Diffuse,
        Bsdf::Conductor(_) | Bsdf::Dielectric(_) => RayKind::Glossy,
        Bsdf::Principled(_) | Bsdf::Mix(_) if delta => RayKind::Glossy,
        Bsdf::Principled(_) | Bsdf::Mix(_) => RayKind::Diffuse,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_by_side_and_bsdf() {
        let lambert = Bsdf::Lambert {
            albedo: Vec3::splat(0.5),
        };
        let up = Vec3::Z;
        let r = Vec3::new(0.3, 0.0, 0.9).normalize();
        let t = Vec3::new(0.3, 0.0, -0.9).normalize();
        assert_eq!(scatter_kind(&lambert, up, r, false), RayKind::Diffuse);
        assert_eq!(scatter_kind(&lambert, up, t, false), RayKind::Transmission);
        assert_eq!(scatter_kind(&lambert, -up, -r, false), RayKind::Diffuse);
    }
}
