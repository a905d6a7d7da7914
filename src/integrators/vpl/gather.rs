//! Indirect light at a receiver from one pass's VPLs: every VPL (or a lightcut through
//! their tree) with a shadow ray each, the receiver's full BSDF × the VPL's BSDF × G, the
//! geometry term clamped to `g_max`; and the bias compensation (Kollig & Keller 2004) that
//! re-gathers what the clamp removed with a BSDF ray from the receiver.

use super::set::Vpl;
use crate::Rgb;
use crate::bsdf::{Bsdf, Transport};
use crate::light_tree::{CutEval, LightTree, Node, cos_bound, emitter_cos_bound, lightcut};
use crate::sampling::{Sampler, dims};
use crate::subpath::{Vertex, join, visible};
use crate::transport::{ShadingPoint, Stats, direct_light, sample_bsdf, scatter_kind};
use crate::world::{Interaction, RenderScene};
use glam::Vec3;

/// How one pass gathers from its VPLs.
pub struct Gather<'a> {
    pub scene: &'a RenderScene<'a>,
    pub vpls: &'a [Vpl],
    /// The light tree over `vpls` (None: the brute-force sum).
    pub tree: Option<&'a LightTree>,
    /// Bound of the geometry term (∞: no clamping).
    pub g_max: f32,
    pub error_ratio: f32,
    pub max_cut: usize,
    /// Path length limit in segments (−1: none).
    pub max_depth: i64,
}

/// A surface point gathering light: its vertex (throughput from the camera in `beta`), the
/// BSDF it scatters with, and its path length from the camera in segments.
pub struct Receiver<'a> {
    pub v: Vertex,
    pub bsdf: &'a Bsdf,
    pub depth: u32,
    /// Light passes: its diffuse part alone (Lambertian, its albedo toward the viewer), to
    /// split what it gathers between that part and the rest. None: no split.
    pub lambert: Option<Bsdf>,
}

/// What a gather found: the (clamped) VPL light, the part the clamp removed, how many VPLs
/// (or cut nodes) it evaluated.
#[derive(Clone, Copy, Debug, Default)]
pub struct Gathered {
    pub value: Rgb,
    pub clamped: Rgb,
    pub evaluated: usize,
    /// With [`Receiver::lambert`]: the share of `value` its diffuse part gives, and the share
    /// that crossed the receiver's surface (transmission; brute force only).
    pub diffuse: Rgb,
    pub transmitted: Rgb,
}

/// One VPL at a receiver: its light (visibility included), what the clamp removed, and with
/// [`Receiver::lambert`] the receiver's diffuse part of the light and whether it crossed.
#[derive(Clone, Copy, Debug, Default)]
struct One {
    v: Rgb,
    clamped: Rgb,
    diffuse: Rgb,
    crossed: bool,
}

impl Gather<'_> {
    /// VPL `i`'s contribution at `r`.
    fn one(&self, r: &Receiver, i: u32, stats: &mut Stats) -> One {
        let vpl = &self.vpls[i as usize];
        if self.max_depth >= 0 && (vpl.depth + 1 + r.depth) as i64 > self.max_depth {
            return One::default();
        }
        let Some(j) = join(self.scene, (&vpl.v, &vpl.bsdf), (&r.v, r.bsdf)) else {
            return One::default();
        };
        let g = j.g.min(self.g_max);
        let v = j.f * g;
        if !(v.max_element() > 0.0)
            || !v.is_finite()
            || !visible(self.scene, &vpl.v, &r.v, None, stats)
        {
            return One::default();
        }
        let (diffuse, crossed) = match &r.lambert {
            Some(lb) => {
                let d = join(self.scene, (&vpl.v, &vpl.bsdf), (&r.v, lb))
                    .map_or(Rgb::ZERO, |j| j.f * g);
                let n = r.v.ns;
                (d.min(v), n.dot(r.v.wo) * n.dot(vpl.v.p - r.v.p) < 0.0)
            }
            None => (Rgb::ZERO, false),
        };
        One {
            v,
            clamped: j.f * (j.g - g),
            diffuse,
            crossed,
        }
    }

    /// The VPL light at `r`.
    pub fn gather(&self, r: &Receiver, stats: &mut Stats) -> Gathered {
        match self.tree {
            None => {
                let mut out = Gathered {
                    evaluated: self.vpls.len(),
                    ..Default::default()
                };
                for i in 0..self.vpls.len() as u32 {
                    let o = self.one(r, i, stats);
                    out.value += o.v;
                    out.clamped += o.clamped;
                    out.diffuse += o.diffuse;
                    if o.crossed {
                        out.transmitted += o.v;
                    }
                }
                out
            }
            Some(tree) => {
                let mut at = CutAt::new(self, r, stats);
                let c = lightcut(tree, &mut at, self.error_ratio, self.max_cut);
                // the diffuse part: a cut of its own (at most the whole's light)
                let diffuse = match &r.lambert {
                    Some(lb) => {
                        let rd = Receiver {
                            bsdf: lb,
                            lambert: None,
                            ..*r
                        };
                        let mut at = CutAt::new(self, &rd, at.stats);
                        let d = lightcut(tree, &mut at, self.error_ratio, self.max_cut);
                        d.value.min(c.value)
                    }
                    None => Rgb::ZERO,
                };
                Gathered {
                    value: c.value,
                    clamped: c.clamped,
                    evaluated: c.size,
                    diffuse,
                    transmitted: Rgb::ZERO,
                }
            }
        }
    }

    /// The clamp's residual at `r` (hit `si`), compensation bounce `k`: a BSDF ray to y,
    /// continued with probability 1 − g_max / G(x, y) (the share of G the clamp removed; 0
    /// where G ≤ g_max), where the light leaving y toward x is estimated as at a receiver —
    /// next-event estimation, the VPL gather, and y's own residual. Emission found there is
    /// direct light (next-event estimation's), not counted.
    /// With [`Receiver::lambert`], `split` receives the receiver's diffuse share of the
    /// sampled direction and whether it crossed the surface (light passes).
    pub fn compensate(
        &self,
        r: &Receiver,
        si: &Interaction,
        (sampler, stats): (&mut impl Sampler, &mut Stats),
        k: i64,
        split: Option<&mut (Rgb, bool)>,
    ) -> Rgb {
        let scene = self.scene;
        let too_long = self.max_depth >= 0 && r.depth as i64 + 2 > self.max_depth;
        if !self.g_max.is_finite() || k >= dims::VPL_MAX_COMPENSATION || too_long {
            return Rgb::ZERO;
        }
        let dim = dims::bounce(dims::VPL_COMPENSATION, k);
        sampler.set_dimension(dim + dims::LOBE);
        let x = ShadingPoint::new(si, r.bsdf, -r.v.wo);
        let uc = sampler.next_1d();
        let u = sampler.next_2d();
        let Some(s) = sample_bsdf(&x, uc, u, Transport::Radiance) else {
            return Rgb::ZERO;
        };
        if s.bs.delta {
            return Rgb::ZERO; // no VPL estimate along a delta direction: nothing was clamped
        }
        if let Some(out) = split {
            let crossed = x.wo.z * s.bs.wi.z < 0.0;
            let share = if crossed {
                Rgb::ZERO
            } else {
                r.bsdf.diffuse_share(x.wo, r.bsdf.eval(x.wo, s.bs.wi))
            };
            *out = (share, crossed);
        }
        stats.rays += 1;
        let kind = scatter_kind(r.bsdf, x.wo, s.bs.wi, false);
        let Some(mut hit) = scene.intersect(si.spawn(s.wi), s.wi, f32::INFINITY, kind) else {
            return Rgb::ZERO;
        };
        hit.on_path(s.depth_after(&x));
        let Some(bsdf) = scene.bsdf(&hit) else {
            return Rgb::ZERO;
        };
        if !bsdf.has_smooth() {
            return Rgb::ZERO;
        }
        let d2 = (hit.p - si.p).length_squared();
        let g = si.ns.dot(s.wi).abs() * hit.ns.dot(s.wi).abs() / d2;
        if !(g > self.g_max) {
            return Rgb::ZERO;
        }
        let residual = 1.0 - self.g_max / g;
        if sampler.next_1d() >= residual {
            return Rgb::ZERO;
        }
        let beta = r.v.beta * s.weight; // the residual share is the survival probability
        let y = Receiver {
            v: Vertex::surface(&hit, -s.wi, beta),
            bsdf: &bsdf,
            depth: r.depth + 1,
            lambert: None,
        };
        let next = dims::bounce(dims::VPL_COMPENSATION, k + 1);
        sampler.set_dimension(next + dims::LIGHT_CHOICE);
        let at_y = ShadingPoint::new(&hit, &bsdf, s.wi).after(r.depth);
        let direct = beta * direct_light(scene, &at_y, false, sampler, stats);
        let further = self.compensate(&y, &hit, (sampler, &mut *stats), k + 1, None);
        direct + self.gather(&y, stats).value + further
    }
}

/// A receiver seen by the lightcut: its exact VPL evaluations and the bounds of a box.
struct CutAt<'g, 'r, 's> {
    g: &'g Gather<'g>,
    r: &'r Receiver<'r>,
    stats: &'s mut Stats,
    /// Normal on the side light arrives from (None: the BSDF transmits; cos bound 1).
    n: Option<Vec3>,
    frame: crate::bsdf::Frame,
    wo: Vec3,
    /// Throughput to the receiver × (Lambertian) BSDF bound.
    lambert: Option<f32>,
}

impl<'g, 'r, 's> CutAt<'g, 'r, 's> {
    fn new(g: &'g Gather<'g>, r: &'r Receiver<'r>, stats: &'s mut Stats) -> Self {
        let ns = r.v.ns;
        let frame = crate::bsdf::Frame::from_normal(ns);
        let wo = frame.to_local(r.v.wo);
        let lambert = match r.bsdf {
            Bsdf::Lambert { albedo } => Some(albedo.max_element() / std::f32::consts::PI),
            _ => None,
        };
        let n = match r.bsdf {
            Bsdf::Lambert { .. } | Bsdf::Conductor(_) => {
                Some(if ns.dot(r.v.wo) >= 0.0 { ns } else { -ns })
            }
            _ => None,
        };
        CutAt {
            g,
            r,
            stats,
            n,
            frame,
            wo,
            lambert,
        }
    }
}

impl CutEval for CutAt<'_, '_, '_> {
    fn light(&mut self, i: u32) -> (Rgb, Rgb) {
        let o = self.g.one(self.r, i, self.stats);
        (o.v, o.clamped)
    }

    /// Material bound (Lambertian: exact; otherwise the BSDF toward the box's centre, at
    /// least its diffuse part: an estimate) × G bound (receiver cosine bound / the box's
    /// nearest distance², at most the clamp; the VPLs' cosine bounded by their normal cone).
    fn bound(&self, node: &Node) -> f32 {
        let (lo, hi) = (node.lo, node.hi);
        let p = self.r.v.p;
        let d2 = (lo - p).max(p - hi).max(Vec3::ZERO).length_squared();
        let cos = match self.n {
            Some(n) => cos_bound(p, n, lo, hi),
            None => 1.0,
        } * emitter_cos_bound(node, p);
        if cos <= 0.0 {
            return 0.0;
        }
        let g = if d2 > 0.0 { cos / d2 } else { f32::INFINITY }.min(self.g.g_max);
        let m = match self.lambert {
            Some(f) => f,
            None => {
                let c = 0.5 * (lo + hi) - p;
                let wi = self.frame.to_local(c.normalize_or_zero());
                let f = self.r.bsdf.eval(self.wo, wi).max_element();
                f.max(self.r.bsdf.diffuse_albedo(self.wo).max_element() / std::f32::consts::PI)
            }
        };
        self.r.v.beta.max_element() * m * g
    }
}
