//! A weighted sum of leaf BSDFs: what Blender's Mix Shader and Add Shader make (Cycles'
//! closure list). f = Σ wᵢ fᵢ, pdf = Σ sᵢ pᵢ, where a sample picks leaf i with probability
//! sᵢ ∝ wᵢ · (mean albedo of leaf i, at least 1 %), so a dark leaf is seldom sampled.
//!
//! Weights are not normalised: an Add Shader of two white diffuse leaves reflects twice
//! what it receives, as in Cycles (no clamp; Russian roulette caps its survival
//! probability at 1). Nested mixes are flattened into one list at construction.

use super::{Bsdf, BsdfSample, Lobe, Transport};
use crate::Rgb;
use glam::{Vec2, Vec3};
use std::sync::Arc;

/// Leaves and their weights, with the selection distribution.
#[derive(Clone, Debug, PartialEq)]
pub struct Mix {
    /// (weight, leaf): no leaf is itself a mix; every weight > 0.
    parts: Vec<(f32, Bsdf)>,
    /// Selection probability of each part (sums to 1).
    select: Vec<f32>,
}

impl Mix {
    /// The weighted sum of `parts` (nested mixes flattened, weights ≤ 0 dropped): a single
    /// part of weight 1 is returned as itself, nothing at all as a black Lambert.
    pub fn build(parts: impl IntoIterator<Item = (f32, Bsdf)>) -> Bsdf {
        let mut flat = Vec::new();
        for (w, b) in parts {
            flatten(w, b, &mut flat);
        }
        match flat.len() {
            0 => Bsdf::Lambert { albedo: Rgb::ZERO },
            1 if flat[0].0 == 1.0 => flat.pop().expect("one part").1,
            _ => {
                let score: Vec<f32> = flat
                    .iter()
                    .map(|(w, b)| w * (b.albedo().element_sum() / 3.0).clamp(0.01, 1.0))
                    .collect();
                let total: f32 = score.iter().sum();
                let select = score.iter().map(|s| s / total).collect();
                Bsdf::Mix(Arc::new(Mix {
                    parts: flat,
                    select,
                }))
            }
        }
    }

    /// The parts (weight, leaf).
    pub fn parts(&self) -> &[(f32, Bsdf)] {
        &self.parts
    }

    /// A mix of `f` applied to every leaf (leaves mapped to None are dropped; None when
    /// none is left).
    pub fn map(&self, f: impl Fn(&Bsdf) -> Option<Bsdf>) -> Option<Bsdf> {
        let parts: Vec<(f32, Bsdf)> = self
            .parts
            .iter()
            .filter_map(|(w, b)| f(b).map(|b| (*w, b)))
            .collect();
        (!parts.is_empty()).then(|| Mix::build(parts))
    }

    /// The part lobe sample `uc` picks, and `uc` rescaled to [0, 1) within it.
    fn pick(&self, uc: f32) -> (usize, f32) {
        let mut lo = 0.0;
        for (i, s) in self.select.iter().enumerate() {
            if uc < lo + s || i + 1 == self.select.len() {
                let u = if *s > 0.0 { (uc - lo) / s } else { 0.0 };
                return (i, u.clamp(0.0, 1.0 - f32::EPSILON / 2.0));
            }
            lo += s;
        }
        (0, uc)
    }

    pub fn eval(&self, wo: Vec3, wi: Vec3, mode: Transport) -> Rgb {
        self.parts
            .iter()
            .map(|(w, b)| *w * b.eval_mode(wo, wi, mode))
            .fold(Rgb::ZERO, |a, x| a + x)
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        self.parts
            .iter()
            .zip(&self.select)
            .map(|((_, b), s)| s * b.pdf(wo, wi))
            .sum()
    }

    pub fn delta_probability(&self, wo: Vec3) -> f32 {
        self.parts
            .iter()
            .zip(&self.select)
            .map(|((_, b), s)| s * b.delta_probability(wo))
            .sum()
    }

    pub fn sampled_lobe(&self, wo: Vec3, uc: f32, delta: bool) -> Lobe {
        let (i, u) = self.pick(uc);
        self.parts[i].1.sampled_lobe(wo, u, delta)
    }

    pub fn sample(&self, wo: Vec3, uc: f32, u: Vec2, mode: Transport) -> Option<BsdfSample> {
        let (i, uci) = self.pick(uc);
        let (w, leaf) = &self.parts[i];
        let s = leaf.sample_mode(wo, uci, u, mode)?;
        if s.delta {
            // no other leaf has a delta at this very direction (measure zero)
            return Some(BsdfSample {
                f: *w * s.f,
                pdf: self.select[i] * s.pdf,
                ..s
            });
        }
        Some(BsdfSample {
            f: self.eval(wo, s.wi, mode),
            pdf: self.pdf(wo, s.wi),
            ..s
        })
    }
}

fn flatten(w: f32, b: Bsdf, out: &mut Vec<(f32, Bsdf)>) {
    if !(w > 0.0) || !w.is_finite() {
        return;
    }
    match b {
        Bsdf::Mix(m) => {
            for (v, leaf) in &m.parts {
                flatten(w * v, leaf.clone(), out);
            }
        }
        leaf => out.push((w, leaf)),
    }
}
