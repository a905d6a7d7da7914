//! Cameras in render space (the camera sits at the render-space origin).
//! Image coordinates: pixels, x to the right, y down from the top row.

pub mod importance;

use crate::sampling::warp;
use crate::scene::{CameraDesc, Projection};
use glam::{DMat4, DVec3, Mat3, Vec2, Vec3};

#[derive(Clone, Copy, Debug)]
pub enum Lens {
    Pinhole,
    ThinLens { radius: f32, focus: f32 },
    Orthographic { half: Vec2 },
}

#[derive(Clone, Debug)]
pub struct Camera {
    pub lens: Lens,
    /// Camera→render rotation (orthonormal columns x, y, z; the camera looks along −z).
    pub basis: Mat3,
    /// tan of the half field of view along x and y.
    pub tan_half: Vec2,
    /// Lens shift in tan units (perspective) or metres (orthographic).
    pub shift: Vec2,
    pub width: u32,
    pub height: u32,
    /// World-space camera position: the render-space origin.
    pub origin: DVec3,
}

impl Camera {
    /// World size of one pixel at `distance` along a camera path (render space: the camera
    /// at the origin): the pixel's angular size times the distance, or the orthographic
    /// pixel size. Cache radii and photon radii are given in these units.
    pub fn pixel_footprint(&self, distance: f32) -> f32 {
        let w = self.width.max(1) as f32;
        match self.lens {
            Lens::Orthographic { half } => 2.0 * half.x / w,
            _ => 2.0 * self.tan_half.x / w * distance,
        }
    }

    pub fn new(desc: &CameraDesc, width: u32, height: u32) -> Camera {
        let m: DMat4 = desc.transform;
        let origin = m.w_axis.truncate();
        let x = m.x_axis.truncate().normalize();
        let y = m.y_axis.truncate().normalize();
        let z = m.z_axis.truncate().normalize();
        let basis = Mat3::from_cols(x.as_vec3(), y.as_vec3(), z.as_vec3());
        let aspect = width as f32 / height as f32;
        let t = (desc.fov as f32 * 0.5).tan();
        let tan_half = if desc.fov_axis_x {
            Vec2::new(t, t / aspect)
        } else {
            Vec2::new(t * aspect, t)
        };
        let axis_extent = |half: Vec2| 2.0 * if desc.fov_axis_x { half.x } else { half.y };
        let (lens, shift) = match desc.projection {
            Projection::Pinhole => (
                Lens::Pinhole,
                Vec2::from(desc.shift) * axis_extent(tan_half),
            ),
            Projection::ThinLens {
                aperture_radius,
                focus_distance,
            } => (
                Lens::ThinLens {
                    radius: aperture_radius as f32,
                    focus: focus_distance as f32,
                },
                Vec2::from(desc.shift) * axis_extent(tan_half),
            ),
            Projection::Orthographic { size } => {
                let s = size as f32 * 0.5;
                let half = if desc.fov_axis_x {
                    Vec2::new(s, s / aspect)
                } else {
                    Vec2::new(s * aspect, s)
                };
                (
                    Lens::Orthographic { half },
                    Vec2::from(desc.shift) * axis_extent(half),
                )
            }
        };
        Camera {
            lens,
            basis,
            tan_half,
            shift,
            width,
            height,
            origin,
        }
    }

    /// Area of the full-frame image plane at distance 1 (for importance W_e).
    pub fn image_plane_area(&self) -> f32 {
        4.0 * self.tan_half.x * self.tan_half.y
    }

    pub fn is_delta_direction(&self) -> bool {
        matches!(self.lens, Lens::Orthographic { .. })
    }

    /// Ray (origin, unit direction) in render space through image point `film`
    /// (pixels, full frame) using lens sample `u`.
    pub fn generate_ray(&self, film: Vec2, u: Vec2) -> (Vec3, Vec3) {
        let ndc = Vec2::new(
            2.0 * film.x / self.width as f32 - 1.0,
            1.0 - 2.0 * film.y / self.height as f32,
        );
        match self.lens {
            Lens::Pinhole => {
                let d = Vec3::new(
                    ndc.x * self.tan_half.x + self.shift.x,
                    ndc.y * self.tan_half.y + self.shift.y,
                    -1.0,
                );
                (Vec3::ZERO, (self.basis * d).normalize())
            }
            Lens::ThinLens { radius, focus } => {
                let d = Vec3::new(
                    ndc.x * self.tan_half.x + self.shift.x,
                    ndc.y * self.tan_half.y + self.shift.y,
                    -1.0,
                );
                let focus_pt = d * focus;
                let l = warp::uniform_disk(u) * radius;
                let o = Vec3::new(l.x, l.y, 0.0);
                (self.basis * o, (self.basis * (focus_pt - o)).normalize())
            }
            Lens::Orthographic { half } => {
                let o = Vec3::new(
                    ndc.x * half.x + self.shift.x,
                    ndc.y * half.y + self.shift.y,
                    0.0,
                );
                (self.basis * o, self.basis * Vec3::NEG_Z)
            }
        }
    }

    /// World-space direction the camera looks along (render space = world rotation).
    pub fn forward(&self) -> Vec3 {
        -self.basis.z_axis
    }

    /// Render-space point `p` in Cycles' camera space (x right, y up, z forward):
    /// Texture Coordinate's Camera.
    pub fn camera_space(&self, p: Vec3) -> Vec3 {
        let l = self.basis.transpose() * p;
        Vec3::new(l.x, l.y, -l.z)
    }

    /// Render-space point `p` projected onto the frame, x and y in [0, 1] from the bottom
    /// left (Texture Coordinate's Window, Cycles' world-to-NDC; a thin lens projects as its
    /// pinhole), z 0.
    pub fn window(&self, p: Vec3) -> Vec3 {
        let l = self.basis.transpose() * p;
        let ndc = match self.lens {
            Lens::Orthographic { half } => (Vec2::new(l.x, l.y) - self.shift) / half,
            _ => (Vec2::new(l.x, l.y) / -l.z - self.shift) / self.tan_half,
        };
        (ndc * 0.5 + 0.5).extend(0.0)
    }
}
