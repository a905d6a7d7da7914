//! A point where the cache is asked for E.

use crate::world::Interaction;
use glam::Vec3;

/// A cache lookup point: the surface hit with its normals turned toward the
/// side the light is gathered on, the pixel footprint there, and a stable id
/// (seeds the record's hemisphere rays).
#[derive(Clone, Copy, Debug)]
pub struct Query {
    pub si: Interaction,
    /// Unit shading normal on the gathering side.
    pub n: Vec3,
    /// Unit geometric normal on the same side.
    pub ng: Vec3,
    /// World size of one pixel at `si.p` (R_min, R_max are multiples of it).
    pub footprint: f32,
    pub id: u64,
    /// Found after a glossy bounce (a path's second or later diffuse-lobe vertex): its
    /// light reaches the image through a glossy layer (irradiance caching may give such a
    /// record fewer rays).
    pub reflected: bool,
}

impl Query {
    /// `si` seen along direction `d` (the gathering side faces −d).
    pub fn new(si: Interaction, d: Vec3, footprint: f32, id: u64) -> Query {
        let (n, ng) = if si.ng.dot(d) > 0.0 {
            (-si.ns, -si.ng)
        } else {
            (si.ns, si.ng)
        };
        Query {
            si,
            n,
            ng,
            footprint,
            id,
            reflected: false,
        }
    }
}
