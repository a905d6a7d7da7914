//! What the Object Info node reads: per-object data carried from the scene to the hit.

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectInfo {
    /// World-space location of the object's origin.
    pub location: Vec3,
    /// The object's colour (Blender's Object > Viewport Display colour) and alpha.
    pub color: Vec3,
    pub alpha: f32,
    /// Blender's object pass index.
    pub object_index: f32,
    /// A number in [0, 1) per object (Blender: from the object's random id).
    pub random: f32,
}

impl Default for ObjectInfo {
    fn default() -> Self {
        ObjectInfo {
            location: Vec3::ZERO,
            color: Vec3::ONE,
            alpha: 1.0,
            object_index: 0.0,
            random: 0.0,
        }
    }
}
