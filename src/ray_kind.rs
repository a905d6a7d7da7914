//! What a ray is for (camera, diffuse / glossy / transmission bounce, shadow): the kind the
//! scene's ray-visibility masks ([`crate::scene::Visibility`]) and the shader's Light Path
//! node both read. A leaf module, so that neither depends on the other for it.

/// What a ray is for, as the previous vertex made it: from the camera, after a diffuse,
/// glossy (reflection) or transmission (refraction) bounce, or a shadow ray.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    Camera,
    Diffuse,
    Glossy,
    Transmission,
    Shadow,
}

impl RayKind {
    pub const ALL: [RayKind; 5] = [
        RayKind::Camera,
        RayKind::Diffuse,
        RayKind::Glossy,
        RayKind::Transmission,
        RayKind::Shadow,
    ];

    /// The dictionary key (and Blender's `visible_<key>` suffix).
    pub fn key(self) -> &'static str {
        match self {
            RayKind::Camera => "camera",
            RayKind::Diffuse => "diffuse",
            RayKind::Glossy => "glossy",
            RayKind::Transmission => "transmission",
            RayKind::Shadow => "shadow",
        }
    }

    #[inline]
    pub(crate) fn bit(self) -> u8 {
        match self {
            RayKind::Camera => 1,
            RayKind::Diffuse => 2,
            RayKind::Glossy => 4,
            RayKind::Transmission => 8,
            RayKind::Shadow => 16,
        }
    }
}
