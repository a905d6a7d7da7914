//! Emission a node program drives: a material whose `inputs` map `emission` to a program
//! output (an Emission shader's Color × Strength fed by textures / procedurals), or a mix
//! whose per-hit factor weighs an emissive leaf (Cycles: the emission closure is scaled by
//! the mix weight as every other closure). Such a material emits a radiance that depends on
//! the point: the lights read it per hit and per sampled point
//! ([`crate::world::RenderScene::light_le`]).

use super::Material;
use crate::shader::{ShadePoint, Slot};
use crate::texture::Texture;
use glam::Vec3;
use std::sync::Arc;

/// A program's emitted radiance made safe: finite and ≥ 0 per channel.
#[inline]
pub(super) fn sanitize(e: Vec3) -> Vec3 {
    if e.is_finite() {
        e.max(Vec3::ZERO)
    } else {
        Vec3::ZERO
    }
}

impl Material {
    /// Whether the emitted radiance changes from point to point (a program drives it, or a
    /// per-hit mix factor weighs an emissive leaf).
    pub fn has_shaded_emission(&self) -> bool {
        if let Some(c) = &self.closure {
            return c.has_shaded_emission();
        }
        self.program
            .as_ref()
            .is_some_and(|p| p.program.has(Slot::Emission))
    }

    /// Emitted radiance at `sp` (the constant `emission` unless a program drives it).
    pub fn emission_at(&self, sp: &ShadePoint, textures: &[Arc<Texture>]) -> Vec3 {
        if let Some(c) = &self.closure {
            return if c.has_shaded_emission() {
                c.emission_at(sp, textures)
            } else {
                self.emission
            };
        }
        match &self.program {
            Some(p) if p.program.has(Slot::Emission) => {
                sanitize(p.program.eval(sp, textures)[Slot::Emission as usize])
            }
            _ => self.emission,
        }
    }
}
