//! Mapping node: scale, Euler XYZ rotation and translation of points, texture
//! coordinates (the inverse), vectors and normals.

use glam::{Mat3, Vec3};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MappingType {
    Point,
    Texture,
    Vector,
    Normal,
}

impl MappingType {
    pub fn parse(s: &str) -> Option<MappingType> {
        Some(match s.to_ascii_lowercase().as_str() {
            "point" => MappingType::Point,
            "texture" => MappingType::Texture,
            "vector" => MappingType::Vector,
            "normal" => MappingType::Normal,
            _ => return None,
        })
    }
}

/// Rotation about X, then Y, then Z (Blender's XYZ Euler).
pub fn euler_xyz(r: Vec3) -> Mat3 {
    Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x)
}

fn safe_div(a: Vec3, b: Vec3) -> Vec3 {
    let d = |a: f32, b: f32| if b != 0.0 { a / b } else { 0.0 };
    Vec3::new(d(a.x, b.x), d(a.y, b.y), d(a.z, b.z))
}

pub fn mapping(t: MappingType, v: Vec3, loc: Vec3, rot: Vec3, scale: Vec3) -> Vec3 {
    let r = euler_xyz(rot);
    match t {
        MappingType::Point => r * (v * scale) + loc,
        MappingType::Texture => safe_div(r.transpose() * (v - loc), scale),
        MappingType::Vector => r * (v * scale),
        MappingType::Normal => r.mul_vec3(safe_div(v, scale)).normalize_or_zero(),
    }
}
