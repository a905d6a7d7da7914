//! A surface point being shaded: the hit, its BSDF, the shading frame and the
//! direction the path arrived from — what every transport service needs there.

use crate::bsdf::{Bsdf, Frame};
use crate::world::Interaction;
use glam::Vec3;

#[derive(Clone, Copy, Debug)]
pub struct ShadingPoint<'a> {
    pub si: &'a Interaction,
    pub bsdf: &'a Bsdf,
    /// Shading frame around `si.ns`.
    pub frame: Frame,
    /// Unit world direction the path arrived along (toward `si`).
    pub d: Vec3,
    /// −d in the shading frame (toward the viewer).
    pub wo: Vec3,
    /// Scatterings before this vertex (0 at a camera ray's hit): lights' Max Bounces.
    pub bounces: u32,
}

impl<'a> ShadingPoint<'a> {
    /// `si` with its BSDF, reached along the unit world direction `d`.
    #[inline]
    pub fn new(si: &'a Interaction, bsdf: &'a Bsdf, d: Vec3) -> Self {
        let frame = Frame::from_normal(si.ns);
        let wo = frame.to_local(-d);
        ShadingPoint {
            si,
            bsdf,
            frame,
            d,
            wo,
            bounces: 0,
        }
    }

    /// The same point, reached after `bounces` scatterings.
    #[inline]
    pub fn after(mut self, bounces: u32) -> Self {
        self.bounces = bounces;
        self
    }
}
