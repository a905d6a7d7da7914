//! A weighted sum of leaf BSDFs: what Blender's Mix Shader and Add Shader make (Cycles'
//! closure list). f = Σ wᵢ fᵢ, pdf = Σ sᵢ pᵢ, where a sample picks leaf i with probability
//! sᵢ ∝ wᵢ · (mean albedo of leaf i, at least 1 %), so a dark leaf is seldom sampled.
//!
//! Weights are not normalised: an Add Shader of two white diffuse leaves reflects twice
//! what it receives, as in Cycles (no clamp; Russian roulette caps its survival
//! probability at 1). Nested mixes are flattened into one list at construction.
//!
//! **A leaf's own normal** (a Normal Map / Bump feeding one shader of the mix, as every
//! Cycles closure has its own N): the leaf then lives in its own frame, given inside the
//! hit's shading frame ([`Mix::build_framed`]). Its directions are turned into that frame
//! for eval / pdf / sample, and its f is scaled by |cos θ_leaf| / |cos θ_hit| at the
//! direction the transport's cosine belongs to (wi for radiance, wo for importance), so
//! that the integrator's cosine about the hit's normal (and, for importance, its shading
//! correction about that normal) becomes the leaf's own: f_leaf·|wi·n_leaf| exactly. This
//! keeps `eval_mode(wo, wi, Importance) == eval_mode(wi, wo, Radiance)`. The solid-angle
//! pdf does not depend on the frame. A mix without leaf frames takes the plain loops.

use super::{Bsdf, BsdfSample, Frame, Lobe, Transport};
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
    /// Each part's own frame inside the hit's shading frame (None: the hit's frame);
    /// empty when no part has one.
    frames: Vec<Option<Frame>>,
}

impl Mix {
    /// The weighted sum of `parts` (nested mixes flattened, weights ≤ 0 dropped): a single
    /// part of weight 1 is returned as itself, nothing at all as a black Lambert.
    pub fn build(parts: impl IntoIterator<Item = (f32, Bsdf)>) -> Bsdf {
        Mix::build_framed(parts.into_iter().map(|(w, b)| (w, b, None)))
    }

    /// [`Mix::build`] where a part may carry its own shading normal, a unit vector in the
    /// hit's shading frame (+Z = the hit's normal): the leaf is evaluated about it. A
    /// single part with a normal stays a mix (its frame is kept).
    pub fn build_framed(parts: impl IntoIterator<Item = (f32, Bsdf, Option<Vec3>)>) -> Bsdf {
        let mut flat = Vec::new();
        for (w, b, n) in parts {
            flatten(w, b, n.map(Frame::from_normal), &mut flat);
        }
        match flat.len() {
            0 => Bsdf::Lambert { albedo: Rgb::ZERO },
            1 if flat[0].0 == 1.0 && flat[0].2.is_none() => flat.pop().expect("one part").1,
            _ => {
                let score: Vec<f32> = flat
                    .iter()
                    .map(|(w, b, _)| w * (b.albedo().element_sum() / 3.0).clamp(0.01, 1.0))
                    .collect();
                let total: f32 = score.iter().sum();
                let select = score.iter().map(|s| s / total).collect();
                let framed = flat.iter().any(|p| p.2.is_some());
                let (parts, frames): (Vec<_>, Vec<_>) =
                    flat.into_iter().map(|(w, b, f)| ((w, b), f)).unzip();
                Bsdf::Mix(Arc::new(Mix {
                    parts,
                    select,
                    frames: if framed { frames } else { Vec::new() },
                }))
            }
        }
    }

    /// The parts (weight, leaf).
    pub fn parts(&self) -> &[(f32, Bsdf)] {
        &self.parts
    }

    /// Part `i`'s own shading normal in the hit's frame (None: the hit's normal).
    pub fn normal(&self, i: usize) -> Option<Vec3> {
        self.frames.get(i).copied().flatten().map(|f| f.n)
    }

    /// A mix of `f` applied to every leaf (leaves mapped to None are dropped; None when
    /// none is left); each leaf keeps its frame.
    pub fn map(&self, f: impl Fn(&Bsdf) -> Option<Bsdf>) -> Option<Bsdf> {
        let parts: Vec<(f32, Bsdf, Option<Vec3>)> = self
            .parts
            .iter()
            .enumerate()
            .filter_map(|(i, (w, b))| f(b).map(|b| (*w, b, self.normal(i))))
            .collect();
        (!parts.is_empty()).then(|| Mix::build_framed(parts))
    }

    /// Σ wᵢ ρ_d,ᵢ(view), each leaf seen from `view` turned into its own frame.
    pub fn diffuse_albedo(&self, view: Vec3) -> Rgb {
        self.parts
            .iter()
            .enumerate()
            .fold(Rgb::ZERO, |a, (i, (w, b))| {
                a + *w * b.diffuse_albedo(self.to_leaf(i, view))
            })
    }

    /// `v` (in the hit's frame) in part `i`'s frame.
    #[inline]
    fn to_leaf(&self, i: usize, v: Vec3) -> Vec3 {
        match self.frames.get(i) {
            Some(Some(f)) => f.to_local(v),
            _ => v,
        }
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
        if self.frames.is_empty() {
            return self
                .parts
                .iter()
                .map(|(w, b)| *w * b.eval_mode(wo, wi, mode))
                .fold(Rgb::ZERO, |a, x| a + x);
        }
        self.parts
            .iter()
            .zip(&self.frames)
            .map(|((w, b), f)| match f {
                None => *w * b.eval_mode(wo, wi, mode),
                Some(f) => *w * framed_eval(f, b, wo, wi, mode),
            })
            .fold(Rgb::ZERO, |a, x| a + x)
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3) -> f32 {
        if self.frames.is_empty() {
            return self
                .parts
                .iter()
                .zip(&self.select)
                .map(|((_, b), s)| s * b.pdf(wo, wi))
                .sum();
        }
        self.parts
            .iter()
            .zip(&self.select)
            .zip(&self.frames)
            .map(|(((_, b), s), f)| match f {
                None => s * b.pdf(wo, wi),
                Some(f) => s * b.pdf(f.to_local(wo), f.to_local(wi)),
            })
            .sum()
    }

    pub fn delta_probability(&self, wo: Vec3) -> f32 {
        self.parts
            .iter()
            .zip(&self.select)
            .enumerate()
            .map(|(i, ((_, b), s))| s * b.delta_probability(self.to_leaf(i, wo)))
            .sum()
    }

    pub fn sampled_lobe(&self, wo: Vec3, uc: f32, delta: bool) -> Lobe {
        let (i, u) = self.pick(uc);
        self.parts[i].1.sampled_lobe(self.to_leaf(i, wo), u, delta)
    }

    pub fn sample(&self, wo: Vec3, uc: f32, u: Vec2, mode: Transport) -> Option<BsdfSample> {
        let (i, uci) = self.pick(uc);
        let (w, leaf) = &self.parts[i];
        let frame = self.frames.get(i).copied().flatten();
        let s = match frame {
            None => leaf.sample_mode(wo, uci, u, mode)?,
            Some(fr) => {
                let lo = fr.to_local(wo);
                let s = leaf.sample_mode(lo, uci, u, mode)?;
                let wi = fr.to_world(s.wi);
                // a delta direction across the hit's surface carries nothing (a smooth one
                // is weighed by the whole mix below: the other leaves may reflect there)
                if s.delta && (!sides_agree(lo, wo) || !sides_agree(s.wi, wi)) {
                    return None;
                }
                let c = cosine_ratio(s.wi, wi, lo, wo, mode);
                BsdfSample {
                    wi,
                    f: s.f * c,
                    ..s
                }
            }
        };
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

/// Leaf `b` in its frame `f`: f_leaf · the cosine ratio (see the module documentation);
/// 0 where a direction is on one side of the leaf's surface and on the other of the hit's.
#[inline]
fn framed_eval(f: &Frame, b: &Bsdf, wo: Vec3, wi: Vec3, mode: Transport) -> Rgb {
    let (lo, li) = (f.to_local(wo), f.to_local(wi));
    if !sides_agree(lo, wo) || !sides_agree(li, wi) {
        return Rgb::ZERO;
    }
    let c = cosine_ratio(li, wi, lo, wo, mode);
    if c == 0.0 {
        return Rgb::ZERO;
    }
    b.eval_mode(lo, li, mode) * c
}

/// Is `v` on the same side of the leaf's surface (`leaf`: in its frame) as of the hit's
/// (`hit`: in the hit's frame)? The integrators keep the hit's side on the geometric
/// normal's; this keeps the leaf's there too, as they do for a material's own normal.
#[inline]
fn sides_agree(leaf: Vec3, hit: Vec3) -> bool {
    leaf.z * hit.z > 0.0
}

/// |cos θ| in the leaf's frame over |cos θ| in the hit's, at wi (radiance) or wo
/// (importance); 0 where the hit's cosine is 0 (the integrator's cosine is 0 there too).
#[inline]
fn cosine_ratio(li: Vec3, wi: Vec3, lo: Vec3, wo: Vec3, mode: Transport) -> f32 {
    let (leaf, hit) = match mode {
        Transport::Radiance => (li.z, wi.z),
        Transport::Importance => (lo.z, wo.z),
    };
    if hit == 0.0 { 0.0 } else { (leaf / hit).abs() }
}

/// Push `b` of weight `w` in frame `f` (inside the hit's frame), nested mixes flattened
/// with their leaves' frames composed.
fn flatten(w: f32, b: Bsdf, f: Option<Frame>, out: &mut Vec<(f32, Bsdf, Option<Frame>)>) {
    if !(w > 0.0) || !w.is_finite() {
        return;
    }
    match b {
        Bsdf::Mix(m) => {
            for (i, (v, leaf)) in m.parts.iter().enumerate() {
                let inner = m.frames.get(i).copied().flatten();
                let fi = match (f, inner) {
                    (Some(o), Some(i)) => Some(Frame::from_normal(o.to_world(i.n).normalize())),
                    (o, i) => o.or(i),
                };
                flatten(w * v, leaf.clone(), fi, out);
            }
        }
        leaf => out.push((w, leaf, f)),
    }
}
