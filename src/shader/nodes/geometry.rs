//! Texture Coordinate and Geometry: what a hit knows about itself, as Cycles defines it
//! (`svm_node_tex_coord`, `svm_node_geometry`). On a back-facing hit Cycles flips the
//! shading and true normals toward the ray (`sd->N`, `sd->Ng`), so the normal outputs and
//! Reflection use the flipped ones here too.

use super::super::{ShadePoint, Ty};
use glam::Vec3;

use Ty::{Float as F, Vector as V};

/// Texture Coordinate's outputs (the first four are the original ones; order is the
/// register layout).
pub const TEX_COORD_OUTPUTS: [(&str, Ty); 7] = [
    ("generated", V),
    ("normal", V),
    ("uv", V),
    ("object", V),
    ("camera", V),
    ("window", V),
    ("reflection", V),
];

/// Geometry's outputs.
pub const GEOMETRY_OUTPUTS: [(&str, Ty); 9] = [
    ("position", V),
    ("normal", V),
    ("tangent", V),
    ("true_normal", V),
    ("incoming", V),
    ("backfacing", F),
    ("parametric", V),
    ("pointiness", F),
    ("random_per_island", F),
];

/// Output bits of Geometry computed from the mesh's connectivity (Pointiness, Random Per
/// Island).
pub const GEOMETRY_MESH_BITS: u32 = 0b1_1000_0000;

/// Output bits of Texture Coordinate that read the shading normal or the view (Normal,
/// Reflection).
pub const TEX_COORD_VIEW_BITS: u32 = 0b100_0010;

/// Output bits of Texture Coordinate that need the camera (Camera, Window): the renderer
/// fills [`ShadePoint::camera`] / [`ShadePoint::window`] only for programs reading them.
pub const TEX_COORD_CAMERA_BITS: u32 = 0b11_0000;

#[inline]
fn facing(n: Vec3, sp: &ShadePoint) -> Vec3 {
    if sp.backfacing { -n } else { n }
}

/// Texture Coordinate: `used` is the mask of outputs read.
#[inline]
pub fn tex_coord(sp: &ShadePoint, used: u32, o: &mut [Vec3]) {
    o[0] = sp.generated;
    let n = if sp.object_normal == Vec3::ZERO {
        sp.normal
    } else {
        sp.object_normal
    };
    o[1] = facing(n, sp);
    o[2] = sp.uv.extend(0.0);
    o[3] = sp.object;
    if used & 0b111_0000 != 0 {
        o[4] = sp.camera;
        o[5] = sp.window;
        // world space: the view direction mirrored about the (facing) shading normal
        let n = facing(sp.normal, sp);
        o[6] = 2.0 * n.dot(sp.incoming) * n - sp.incoming;
    }
}

/// Geometry.
#[inline]
pub fn geometry(sp: &ShadePoint, o: &mut [Vec3]) {
    o[0] = sp.position;
    o[1] = facing(sp.normal, sp);
    o[2] = sp.tangent;
    o[3] = facing(sp.true_normal, sp);
    o[4] = sp.incoming;
    o[5] = Vec3::splat(sp.backfacing as u8 as f32);
    o[6] = sp.parametric;
    o[7] = Vec3::splat(sp.pointiness);
    o[8] = Vec3::splat(sp.random_per_island);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn back_faces_flip_normals_and_reflect() {
        let sp = ShadePoint {
            normal: Vec3::Z,
            true_normal: Vec3::Z,
            incoming: Vec3::new(0.6, 0.0, -0.8),
            backfacing: true,
            ..Default::default()
        };
        let mut o = [Vec3::ZERO; 9];
        geometry(&sp, &mut o);
        assert_eq!(o[1], -Vec3::Z);
        assert_eq!(o[3], -Vec3::Z);
        assert_eq!(o[5], Vec3::ONE);
        let mut t = [Vec3::ZERO; 7];
        tex_coord(&sp, u32::MAX, &mut t);
        // N = −z, I = (0.6, 0, −0.8): R = 2 (N·I) N − I = (−0.6, 0, −0.8)
        assert!((t[6] - Vec3::new(-0.6, 0.0, -0.8)).length() < 1e-6);
        assert_eq!(t[1], -Vec3::Z);
    }
}
