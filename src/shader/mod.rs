//! Materials as node programs. A material's node list (Blender's shader nodes, or a USD /
//! MaterialX network mapped onto them) compiles into a [`Program`]: a flat list of ops over
//! a register file, as Cycles' SVM, evaluated per hit to give the BSDF its inputs.
//!
//! JSON form (the material dict's `nodes` and `inputs` keys):
//! ```json
//! "nodes": [
//!   {"type": "tex_coord"},
//!   {"type": "tex_noise", "inputs": {"vector": [0, "object"], "scale": 4.0}},
//!   {"type": "color_ramp", "elements": [[0.3, [0.1, 0.1, 0.1]], [0.7, [0.9, 0.5, 0.2]]],
//!    "inputs": {"fac": [1, "fac"]}}
//! ],
//! "inputs": {"base_color": [2, "color"], "roughness": [1, "fac"]}
//! ```
//! An input is a constant (number, or `[x, y, z]`) or a link `[node index, "output"]` to
//! an earlier node. Floats, vectors and colours convert as in Blender (a colour read as a
//! float is its Rec. 709 luminance, a vector its component mean).

pub mod nodes;
mod program;
mod valid_normal;

pub use program::{Program, Slot};
pub use valid_normal::{Validity, valid_normal};

use glam::{Vec2, Vec3};

/// The type of a socket.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ty {
    Float,
    Vector,
    Color,
}

/// What a program reads from a hit.
#[derive(Clone, Copy, Debug, Default)]
pub struct ShadePoint {
    pub uv: Vec2,
    /// Object-space position normalised to the mesh's bounding box (Blender's Generated
    /// for an object without a texture space of its own).
    pub generated: Vec3,
    /// Object-space position.
    pub object: Vec3,
    /// World-space shading normal.
    pub normal: Vec3,
    /// The mesh's colour attribute (zero without one).
    pub color: Vec3,
    /// World-space surface derivatives ∂p/∂u, ∂p/∂v (tangent frame of normal maps and bump).
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    /// The same derivatives in object space, and ∂generated/∂object (1 / texture-space size):
    /// how a bump node shifts the point it evaluates its height at.
    pub dodu: Vec3,
    pub dodv: Vec3,
    pub generated_scale: Vec3,
    /// World-space position, the triangle's (true) normal, and Cycles' Geometry tangent
    /// (about the generated coordinates' z axis).
    pub position: Vec3,
    pub true_normal: Vec3,
    pub tangent: Vec3,
    /// The hit object's data (Object Info).
    pub object_info: nodes::object_info::ObjectInfo,
    /// Object-space normal (Texture Coordinate's Normal); zero: the world normal is used.
    pub object_normal: Vec3,
    /// World-space width of a pixel at the hit (the camera's pixel spread at the hit's
    /// distance); zero: unknown (Bump then steps a fixed 10⁻³ in UV).
    pub footprint: f32,
    /// Unit direction toward where the ray came from (Blender's Incoming: the camera, or
    /// the previous path vertex; on light paths toward the light); the shading normal when
    /// no ray is known.
    pub incoming: Vec3,
    /// The ray hit the back (clockwise side) of the face.
    pub backfacing: bool,
    /// The kind of ray that found the point (None: no ray, e.g. surfels, `eval_nodes`).
    pub ray: Option<crate::ray_kind::RayKind>,
    /// Texture Coordinate's Camera (camera space as Cycles': x right, y up, z forward) and
    /// Window (x, y across the frame in [0, 1], z 0); filled for programs that read them.
    pub camera: Vec3,
    pub window: Vec3,
    /// Geometry's Parametric ((1 − u − v, u, 0) over the triangle's corners), Pointiness and
    /// Random Per Island (`scene::mesh_attributes`).
    pub parametric: Vec3,
    pub pointiness: f32,
    pub random_per_island: f32,
    /// Light Path's Ray Length (the hit's distance along its ray; 0 unknown) and the path's
    /// bounce counts ([`nodes::view::PathDepth`]).
    pub ray_length: f32,
    pub path: nodes::view::PathDepth,
}

impl ShadePoint {
    /// The point moved by (du, dv) in UV along the surface.
    pub fn shifted(&self, du: f32, dv: f32) -> ShadePoint {
        let d = self.dodu * du + self.dodv * dv;
        ShadePoint {
            uv: self.uv + Vec2::new(du, dv),
            object: self.object + d,
            generated: self.generated + d * self.generated_scale,
            ..*self
        }
    }
}
