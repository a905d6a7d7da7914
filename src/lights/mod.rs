//! Lights in render space: a closed enum, sampled from a shading point
//! (solid-angle pdfs), chosen by power. As with the BSDFs, each light type
//! has its own file and the methods here only dispatch:
//!
//! - `point.rs` (point), `spot.rs` (spot), `sphere.rs` (sphere);
//! - `rect.rs`, `disk.rs`, `triangle.rs` (the area lights' points), with the
//!   emitting side they share in `area.rs`;
//! - `distant.rs` (sun), `environment.rs` (constant or lat-long map, the map
//!   itself in `envmap.rs`).
//!
//! `sample.rs` holds [`LightSample`]; `emit.rs` the emitted-ray sample with
//! the dispatch of `sample_le` / `pdf_le` and the position / direction
//! densities several types share; `shapes.rs` the ray–shape intersections;
//! `set.rs` the light set of a render.

mod area;
mod disk;
mod distant;
pub mod emit;
mod environment;
pub mod envmap;
mod point;
mod rect;
mod sample;
pub mod set;
mod shapes;
mod spatial;
mod sphere;
mod spot;
mod triangle;

pub use sample::LightSample;
pub use set::LightSet;

use crate::Rgb;
use glam::{Vec2, Vec3};

#[derive(Clone, Debug)]
pub enum Light {
    /// Intensity in W/sr.
    Point { pos: Vec3, intensity: Rgb },
    Sphere {
        center: Vec3,
        radius: f32,
        radiance: Rgb,
    },
    /// Parallelogram `center ± ex ± ey` (ex, ey: half extents) emitting along `n`.
    Rect {
        center: Vec3,
        ex: Vec3,
        ey: Vec3,
        n: Vec3,
        area: f32,
        radiance: Rgb,
        two_sided: bool,
    },
    /// Ellipse with semi-axes ex, ey emitting along `n`.
    Disk {
        center: Vec3,
        ex: Vec3,
        ey: Vec3,
        n: Vec3,
        area: f32,
        radiance: Rgb,
        two_sided: bool,
    },
    /// An emissive mesh triangle; `n` is its front (counter-clockwise) normal. With
    /// `shaded`, a node program gives the radiance per point
    /// ([`crate::world::RenderScene::light_le`]) and `radiance` is its estimated mean
    /// (for the choice by power only).
    Triangle {
        p: [Vec3; 3],
        n: Vec3,
        area: f32,
        radiance: Rgb,
        two_sided: bool,
        shaded: Option<ShadedRef>,
    },
    /// Spot light at `pos` around axis `dir`: intensity `intensity` (W/sr) on
    /// the axis, zero beyond the half-angle (cos_half), with a smoothstep
    /// over `smooth` in cos θ at the edge (Cycles' blend).
    Spot {
        pos: Vec3,
        dir: Vec3,
        intensity: Rgb,
        cos_half: f32,
        smooth: f32,
    },
    /// Distant (sun) light: light travels along `dir`; `irradiance` (W/m²) at
    /// normal incidence; a disc of half-angle with cos_half (1 = a delta).
    Distant {
        dir: Vec3,
        irradiance: Rgb,
        cos_half: f32,
        radius: f32,
    },
    /// Radiance from every direction (times a lat-long map if given); `radius` bounds the scene.
    Environment {
        radiance: Rgb,
        radius: f32,
        map: Option<std::sync::Arc<envmap::EnvMap>>,
    },
}

/// The mesh triangle an emissive triangle light stands for, when a node program drives its
/// emission: where its program reads UVs, positions, normals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShadedRef {
    pub instance: u32,
    pub prim: u32,
    pub material: u32,
}

/// Mean of the RGB channels (scalar power for light selection).
#[inline]
fn mean(c: Rgb) -> f32 {
    (c.x + c.y + c.z) / 3.0
}

impl Light {
    /// Scalar power (mean of RGB), for light selection.
    pub fn power(&self) -> f32 {
        match self {
            Light::Point { intensity, .. } => point::power(*intensity),
            Light::Sphere {
                radius, radiance, ..
            } => sphere::power(*radius, *radiance),
            Light::Rect { .. } | Light::Disk { .. } | Light::Triangle { .. } => {
                self.emitter().map_or(0.0, |e| e.power())
            }
            Light::Environment {
                radiance,
                radius,
                map,
            } => environment::power(*radiance, *radius, map),
            Light::Spot {
                intensity,
                cos_half,
                ..
            } => spot::power(*intensity, *cos_half),
            Light::Distant {
                irradiance, radius, ..
            } => distant::power(*irradiance, *radius),
        }
    }

    /// The triangle and mesh point of an emitter whose radiance a node program gives.
    pub fn shaded(&self) -> Option<(&[Vec3; 3], ShadedRef)> {
        match self {
            Light::Triangle {
                p, shaded: Some(s), ..
            } => Some((p, *s)),
            _ => None,
        }
    }

    /// Does the light emit toward `w_out`: for an area light, toward its front (either side
    /// when two-sided); other lights: true.
    pub fn emits_toward(&self, w_out: Vec3) -> bool {
        match self.emitter() {
            Some(e) => e.emits(w_out),
            None => true,
        }
    }

    pub fn is_delta(&self) -> bool {
        match self {
            Light::Point { .. } | Light::Spot { .. } => true,
            Light::Distant { cos_half, .. } => distant::is_delta(*cos_half),
            _ => false,
        }
    }

    /// At infinity (environment, sun): rays that escape the scene can reach it
    /// unless it is a delta.
    pub fn is_infinite(&self) -> bool {
        matches!(self, Light::Environment { .. } | Light::Distant { .. })
    }

    /// The emitting side of an area light (rect, disk, triangle).
    fn emitter(&self) -> Option<area::Emitter> {
        match self {
            Light::Rect {
                n,
                area,
                radiance,
                two_sided,
                ..
            }
            | Light::Disk {
                n,
                area,
                radiance,
                two_sided,
                ..
            }
            | Light::Triangle {
                n,
                area,
                radiance,
                two_sided,
                ..
            } => Some(area::Emitter::new(*n, *area, *radiance, *two_sided)),
            _ => None,
        }
    }

    /// A uniformly distributed point on an area light (rect, disk, triangle)
    /// and its emitting side.
    fn area_point(&self, u: Vec2) -> Option<(Vec3, area::Emitter)> {
        let q = match self {
            Light::Rect { center, ex, ey, .. } => rect::point(*center, *ex, *ey, u),
            Light::Disk { center, ex, ey, .. } => disk::point(*center, *ex, *ey, u),
            Light::Triangle { p, .. } => triangle::point(p, u),
            _ => return None,
        };
        Some((q, self.emitter()?))
    }

    /// Sample a direction toward the light from `p`.
    pub fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        match self {
            Light::Point { pos, intensity } => point::sample_li(*pos, *intensity, p),
            Light::Sphere {
                center,
                radius,
                radiance,
            } => sphere::sample_li(*center, *radius, *radiance, p, u),
            Light::Rect { .. } | Light::Disk { .. } | Light::Triangle { .. } => {
                let (q, e) = self.area_point(u)?;
                e.sample_li(p, q)
            }
            Light::Environment { radiance, map, .. } => environment::sample_li(*radiance, map, u),
            Light::Spot {
                pos,
                dir,
                intensity,
                cos_half,
                smooth,
            } => spot::sample_li(*pos, *dir, *intensity, *cos_half, *smooth, p),
            Light::Distant {
                dir,
                irradiance,
                cos_half,
                ..
            } => distant::sample_li(*dir, *irradiance, *cos_half, u),
        }
    }

    /// Solid-angle pdf that `sample_li` from `p` yields the point `q` (normal
    /// `nq`) at distance `dist` along unit direction `wi`.
    pub fn pdf_li(&self, p: Vec3, wi: Vec3, q: Vec3, nq: Vec3, dist: f32) -> f32 {
        let _ = q;
        match self {
            Light::Point { .. } | Light::Spot { .. } => 0.0,
            Light::Sphere { center, radius, .. } => {
                sphere::pdf_li(*center, *radius, p, nq, wi, dist)
            }
            Light::Rect { area, .. } | Light::Disk { area, .. } | Light::Triangle { area, .. } => {
                area::pdf_li(*area, nq, wi, dist)
            }
            Light::Environment { map, .. } => environment::pdf_dir(map, wi),
            Light::Distant { dir, cos_half, .. } => distant::pdf_li(*dir, *cos_half, wi),
        }
    }

    /// Radiance leaving the light surface at a point with normal `n`, toward `w_out`.
    pub fn le(&self, n: Vec3, w_out: Vec3) -> Rgb {
        match self {
            Light::Point { .. } | Light::Spot { .. } => Rgb::ZERO,
            Light::Sphere { radiance, .. } => sphere::le(*radiance, n, w_out),
            Light::Rect { .. } | Light::Disk { .. } | Light::Triangle { .. } => {
                self.emitter().map_or(Rgb::ZERO, |e| e.le(w_out))
            }
            // w_out is the direction light travels: look up where it comes from
            Light::Environment { radiance, map, .. } => environment::li(*radiance, map, -w_out),
            Light::Distant {
                dir,
                irradiance,
                cos_half,
                ..
            } => distant::le(*dir, *irradiance, *cos_half, w_out),
        }
    }

    /// Ray hit with the light's own shape (not for triangles, which live in the
    /// BVH, nor point lights): (t, outward normal).
    pub fn intersect(&self, o: Vec3, d: Vec3, tmax: f32) -> Option<(f32, Vec3)> {
        match self {
            Light::Sphere { center, radius, .. } => {
                shapes::intersect_sphere(*center, *radius, o, d, tmax)
            }
            Light::Rect {
                center, ex, ey, n, ..
            } => shapes::intersect_parallelogram((*center, *ex, *ey, *n), (o, d, tmax), false),
            Light::Disk {
                center, ex, ey, n, ..
            } => shapes::intersect_parallelogram((*center, *ex, *ey, *n), (o, d, tmax), true),
            _ => None,
        }
    }
}
