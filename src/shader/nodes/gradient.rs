//! Gradient Texture: Blender's seven profiles, the factor clamped to [0, 1].

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gradient {
    Linear,
    Quadratic,
    Easing,
    Diagonal,
    Radial,
    QuadraticSphere,
    Spherical,
}

impl Gradient {
    pub fn parse(s: &str) -> Option<Gradient> {
        Some(match s.to_ascii_lowercase().as_str() {
            "linear" => Gradient::Linear,
            "quadratic" => Gradient::Quadratic,
            "easing" => Gradient::Easing,
            "diagonal" => Gradient::Diagonal,
            "radial" => Gradient::Radial,
            "quadratic_sphere" => Gradient::QuadraticSphere,
            "spherical" => Gradient::Spherical,
            _ => return None,
        })
    }
}

pub fn gradient(kind: Gradient, p: Vec3) -> f32 {
    let f = match kind {
        Gradient::Linear => p.x,
        Gradient::Quadratic => {
            let r = p.x.max(0.0);
            r * r
        }
        Gradient::Easing => {
            let r = p.x.clamp(0.0, 1.0);
            let t = r * r;
            3.0 * t - 2.0 * t * r
        }
        Gradient::Diagonal => (p.x + p.y) * 0.5,
        Gradient::Radial => p.y.atan2(p.x) / std::f32::consts::TAU + 0.5,
        Gradient::QuadraticSphere => {
            let r = (1.0 - p.length()).max(0.0);
            r * r
        }
        Gradient::Spherical => (1.0 - p.length()).max(0.0),
    };
    f.clamp(0.0, 1.0)
}
