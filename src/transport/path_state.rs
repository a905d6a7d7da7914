//! A camera path between bounces, and its continuation: the BSDF step with
//! the one side test, then Russian roulette.

use super::emission::{Prev, PrevVertex, emitted_radiance_after};
use super::ray_kind::scatter_kind;
use super::roulette::survival_by_throughput;
use super::scatter::sample_bsdf;
use super::shading::ShadingPoint;
use crate::Rgb;
use crate::bsdf::{Bsdf, Transport};
use crate::lpe::Symbol;
use crate::sampling::Sampler;
use crate::scene::RayKind;
use crate::world::{Interaction, RenderScene};
use glam::Vec3;

/// The ray, its throughput, the previous vertex (MIS on emitter hits) and the path length.
pub struct PathState {
    pub o: Vec3,
    pub d: Vec3,
    pub beta: Rgb,
    /// Product of η² over refractions (Russian roulette uses throughput · η²).
    pub eta_scale: f32,
    pub prev: PrevVertex,
    pub depth: i64,
    /// What the ray is for (camera, or the kind of the last scattering): visibility masks.
    pub kind: RayKind,
    /// The last scattering's lobe sample, delta flag and whether it crossed the surface
    /// (light passes classify the vertex from them, [`PathState::last_symbol`]).
    last: (f32, bool, bool),
    /// The last scattering's f(wo, wi) ([`PathState::last_diffuse_share`]).
    last_f: Rgb,
    /// Bounces so far by kind (Light Path's depths).
    pub bounces: crate::shader::nodes::view::PathDepth,
}

impl PathState {
    pub fn new(o: Vec3, d: Vec3) -> Self {
        PathState {
            o,
            d,
            beta: Rgb::ONE,
            eta_scale: 1.0,
            prev: None,
            depth: 0,
            kind: RayKind::Camera,
            last: (0.0, false, false),
            last_f: Rgb::ZERO,
            bounces: Default::default(),
        }
    }

    /// The light-path symbol of the vertex `x` this path last scattered at.
    pub fn last_symbol(&self, x: &ShadingPoint) -> Symbol {
        let (uc, delta, crossed) = self.last;
        Symbol::scatter(x.bsdf.sampled_lobe(x.wo, uc, delta), crossed)
    }

    /// The share of the last scattering's f(wo, wi) that the Lambertian lobe of `x` (the
    /// vertex it left) gives, per channel; None after a delta or a transmitted sample, which
    /// that lobe never gives. Light passes split a path by it at its first vertex, as
    /// Cycles splits its Diffuse and Glossy passes by the closures' shares of the BSDF.
    pub fn last_diffuse_share(&self, x: &ShadingPoint) -> Option<Rgb> {
        let (_, delta, crossed) = self.last;
        if delta || crossed {
            return None;
        }
        Some(x.bsdf.diffuse_share(x.wo, self.last_f))
    }

    /// The shading point at `si`, the hit of this path's ray, with its bounce count.
    #[inline]
    pub fn shading_point<'a>(&self, si: &'a Interaction, bsdf: &'a Bsdf) -> ShadingPoint<'a> {
        ShadingPoint::new(si, bsdf, self.d).after(self.depth as u32)
    }

    /// Emission this path finds at `si` (MIS-weighted, lights' Max Bounces applied).
    #[inline]
    pub fn emitted(&self, scene: &RenderScene, si: &Interaction) -> Rgb {
        emitted_radiance_after(scene, si, self.d, self.prev, Some(self.depth as u32))
    }

    /// The closest surface this path's ray sees (ray visibility by its kind), with the
    /// path's depths stamped on it (Light Path); the transparent surfaces the ray passed
    /// count on.
    #[inline]
    pub fn intersect(&mut self, scene: &RenderScene) -> Option<Interaction> {
        let mut si = scene.intersect(self.o, self.d, f32::INFINITY, self.kind)?;
        let passed = si.passed();
        si.on_path(self.bounces);
        self.bounces = self.bounces.through(passed);
        Some(si)
    }

    /// Continue from `x` (reached along this path's ray) by sampling its BSDF (the sampler
    /// at this bounce's lobe dimension), then Russian roulette from `rr_depth` on; false
    /// when the path ends here.
    pub fn scatter(&mut self, x: &ShadingPoint, rr_depth: i64, sampler: &mut impl Sampler) -> bool {
        let si = x.si;
        let uc = sampler.next_1d();
        let u = sampler.next_2d();
        let Some(s) = sample_bsdf(x, uc, u, Transport::Radiance) else {
            return false;
        };
        self.beta *= s.weight;
        self.eta_scale *= s.bs.eta * s.bs.eta;
        self.prev = Some(Prev {
            p: si.p,
            n: si.ng,
            pdf: s.bs.pdf,
            delta: s.bs.delta,
        });
        self.kind = scatter_kind(x.bsdf, x.wo, s.bs.wi, s.bs.delta);
        self.bounces = self.bounces.after(self.kind, s.bs.delta);
        self.last = (uc, s.bs.delta, x.wo.z * s.bs.wi.z < 0.0);
        self.last_f = s.bs.f;
        self.o = si.spawn(s.wi);
        self.d = s.wi;
        self.depth += 1;
        if self.depth >= rr_depth {
            let q = survival_by_throughput(self.beta, self.eta_scale);
            if sampler.next_1d() >= q {
                return false;
            }
            self.beta /= q;
        }
        self.beta.max_element() > 0.0 && self.beta.is_finite()
    }
}
