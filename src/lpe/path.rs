//! A camera path's place in every pass's expression while it is built: stepped at each
//! scattering vertex, asked at each contribution (an emitter hit, an escaped ray, a
//! next-event estimate) which passes the completed path belongs to.

use super::event::{Symbol, Symbols};
use super::passes::{ColorClass, MAX_PASSES, PassSet};
use crate::Rgb;
use crate::bsdf::Bsdf;
use crate::film::passes::PassSample;
use glam::Vec3;

#[derive(Clone, Copy)]
pub struct PathPasses<'a> {
    set: &'a PassSet,
    states: [u16; MAX_PASSES],
}

impl<'a> PathPasses<'a> {
    /// A path that has left the camera.
    pub fn new(set: &'a PassSet) -> Self {
        let mut states = [0u16; MAX_PASSES];
        for (st, e) in states.iter_mut().zip(&set.exprs) {
            *st = e.step(e.start(), Symbol::Camera);
        }
        PathPasses { set, states }
    }

    /// A path that has left the camera and passed the specular chain `chain`.
    pub fn after_chain(set: &'a PassSet, chain: Symbols) -> Self {
        PathPasses::new(set).through_chain(chain)
    }

    /// This path continued through the vertices of `chain`.
    pub fn through_chain(mut self, chain: Symbols) -> Self {
        for s in chain.iter() {
            self.scatter(s);
        }
        self
    }

    /// The path continues through a scattering vertex `s`.
    pub fn scatter(&mut self, s: Symbol) {
        for (st, e) in self.states.iter_mut().zip(&self.set.exprs) {
            *st = e.step(*st, s);
        }
    }

    /// Light `value` reaches the path's end from an emitter `end` (Light or Background).
    pub fn add(&self, end: Symbol, value: Rgb, out: &mut PassSample) {
        for (k, (st, e)) in self.states.iter().zip(&self.set.exprs).enumerate() {
            if e.accepts(e.step(*st, end)) {
                out.values[k] += value;
            }
        }
    }

    /// The passes (bits) that accept the path ended by an emitter `end`.
    pub fn accepting(&self, end: Symbol) -> u32 {
        let mut bits = 0u32;
        for (k, (st, e)) in self.states.iter().zip(&self.set.exprs).enumerate() {
            if e.accepts(e.step(*st, end)) {
                bits |= 1 << k;
            }
        }
        bits
    }

    /// Light `value` reaches the path's end through one more vertex `s` (next-event
    /// estimation there) from an emitter `end`.
    pub fn add_through(&self, s: Symbol, end: Symbol, value: Rgb, out: &mut PassSample) {
        let mut p = *self;
        p.scatter(s);
        p.add(end, value, out);
    }
}

/// Record the colours of a path's first surface seen from `wo` (local): its diffuse lobe's
/// albedo (DiffCol) and the rest of its albedo (GlossCol and TransCol alike: the BSDF's
/// albedo less the diffuse part).
pub fn first_surface_colors(bsdf: &Bsdf, wo: Vec3, out: &mut PassSample) {
    let diffuse = bsdf.diffuse_albedo(wo);
    let rest = (bsdf.albedo() - diffuse).max(Rgb::ZERO);
    out.colors[ColorClass::Diffuse.index()] = diffuse;
    out.colors[ColorClass::Glossy.index()] = rest;
    out.colors[ColorClass::Transmission.index()] = rest;
}
