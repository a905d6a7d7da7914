//! A camera path's light passes while a per-pixel method traces it. The vertex the camera
//! sees is split between its diffuse lobe and the rest by their shares of f toward the next
//! vertex (Cycles' definition of its Diffuse and Glossy passes), so the path carries two
//! branches from there, each with its share of the light; later vertices are labelled by the
//! lobe they sampled. `pt`, `ic`'s walk and `pbgi` keep one of these per path.

use super::PathState;
use super::nee::{Direct, SplitDirect};
use super::shading::ShadingPoint;
use super::{EyePath, Stats};
use crate::Rgb;
use crate::bsdf::Lobe;
use crate::film::passes::PassSample;
use crate::lpe::{PassSet, PathPasses, Symbol};
use crate::sampling::Sampler;
use crate::world::RenderScene;

#[derive(Clone, Copy)]
pub struct CameraPasses<'a> {
    /// (branch, its share of the path's light) × 2
    branches: [(PathPasses<'a>, Rgb); 2],
}

/// Passes reached by light that arrives later (a cache read, a gather): per branch, the
/// pass bits and the branch's share.
pub type PassMask = [(u32, Rgb); 2];

/// Add `value` to the passes of `mask`.
pub fn add_masked(mask: &PassMask, value: Rgb, out: &mut PassSample) {
    for (bits, w) in mask {
        let mut b = *bits;
        while b != 0 {
            let k = b.trailing_zeros() as usize;
            out.values[k] += value * *w;
            b &= b - 1;
        }
    }
}

/// The emitter symbol of light from a light at infinity or not.
pub fn end_of(infinite: bool) -> Symbol {
    if infinite {
        Symbol::Background
    } else {
        Symbol::Light
    }
}

/// Add a next-event estimate `dl` at `x`, times `beta`, to the passes of the path `p` that
/// reached `x`: split between the lobes that reflect it.
pub fn direct_passes(
    p: &PathPasses,
    x: &ShadingPoint,
    dl: &Direct,
    beta: Rgb,
    out: &mut PassSample,
) {
    let end = end_of(dl.infinite);
    for (lobe, crossed, v) in dl.split(x) {
        p.add_through(Symbol::scatter(lobe, crossed), end, beta * v, out);
    }
}

impl<'a> CameraPasses<'a> {
    /// A path that has left the camera.
    pub fn new(set: &'a PassSet) -> Self {
        let p = PathPasses::new(set);
        CameraPasses {
            branches: [(p, Rgb::ONE), (p, Rgb::ZERO)],
        }
    }

    /// Light `value` reaches the path's end from an emitter `end` (Light or Background).
    pub fn add(&self, end: Symbol, value: Rgb, out: &mut PassSample) {
        for (p, w) in &self.branches {
            p.add(end, value * *w, out);
        }
    }

    /// Light `value` reaches the path's end through one more vertex `s` from `end`.
    pub fn add_through(&self, s: Symbol, end: Symbol, value: Rgb, out: &mut PassSample) {
        for (p, w) in &self.branches {
            p.add_through(s, end, value * *w, out);
        }
    }

    /// A next-event estimate `dl` at `x`, times `beta`: split by the lobes that reflect it.
    pub fn add_direct(&self, dl: &Direct, x: &ShadingPoint, beta: Rgb, out: &mut PassSample) {
        for (p, w) in &self.branches {
            direct_passes(p, x, dl, beta * *w, out);
        }
    }

    /// A next-event estimate for a BSDF's diffuse part and its rest apart ([`SplitDirect`]),
    /// times `beta`.
    pub fn add_split(&self, dl: &SplitDirect, x: &ShadingPoint, beta: Rgb, out: &mut PassSample) {
        let end = end_of(dl.infinite);
        let crossed = x.wo.z * dl.wi.z < 0.0;
        let rest = Symbol::scatter(Lobe::Glossy, crossed);
        self.add_through(Symbol::Reflect(Lobe::Diffuse), end, beta * dl.diffuse, out);
        self.add_through(rest, end, beta * (dl.total - dl.diffuse), out);
    }

    /// The passes light reaches through the vertices `through` and then an emitter `end`:
    /// for light known only later ([`add_masked`]).
    pub fn mask_through(&self, through: &[Symbol], end: Symbol) -> PassMask {
        self.branches.map(|(p, w)| {
            let mut p = p;
            for s in through {
                p.scatter(*s);
            }
            (p.accepting(end), w)
        })
    }

    /// The path has scattered at `x` (`path.scatter` returned true): label the vertex.
    pub fn scattered(&mut self, path: &PathState, x: &ShadingPoint) {
        let [(a, wa), (b, wb)] = &mut self.branches;
        let sym = path.last_symbol(x);
        match path.last_diffuse_share(x).filter(|_| path.depth == 1) {
            Some(share) => {
                a.scatter(Symbol::Reflect(Lobe::Diffuse));
                b.scatter(Symbol::Reflect(Lobe::Glossy));
                (*wa, *wb) = (share, Rgb::ONE - share);
            }
            None => {
                a.scatter(sym);
                b.scatter(sym);
                // one branch: the other carries nothing
                if path.depth == 1 {
                    (*wa, *wb) = (Rgb::ONE, Rgb::ZERO);
                }
            }
        }
    }

    /// The path went on through `s` without sampling it from a [`PathState`] (a part of the
    /// BSDF handled apart, as `ic`'s cached diffuse part): both branches step.
    pub fn step(&mut self, s: Symbol) {
        for (p, _) in &mut self.branches {
            p.scatter(s);
        }
    }
}

/// Next-event estimation at `x` as [`super::direct_light`] does (`mis` against BSDF
/// sampling); with light passes (`lp`) its value, times `beta`, also goes to them.
pub fn direct_light_passes(
    scene: &RenderScene,
    x: &ShadingPoint,
    mis: bool,
    (sampler, stats): (&mut impl Sampler, &mut Stats),
    lp: Option<(&CameraPasses, &mut PassSample)>,
    beta: Rgb,
) -> Rgb {
    match lp {
        None => super::direct_light(scene, x, mis, sampler, stats),
        Some((lp, out)) => match super::direct_light_from(scene, x, mis, sampler, stats) {
            Some(dl) => {
                lp.add_direct(&dl, x, beta, out);
                dl.value
            }
            None => Rgb::ZERO,
        },
    }
}

/// The camera path of a sample through pixel `px` ([`super::camera_path`]); with light passes
/// (`set`) the emission it sees along its specular chain also goes to them.
pub fn camera_path_passes(
    scene: &RenderScene,
    px: glam::UVec2,
    (sampler, stats): (&mut impl Sampler, &mut Stats),
    set: Option<&PassSet>,
    out: &mut PassSample,
) -> EyePath {
    match set {
        None => super::camera_path(scene, px, sampler, stats),
        Some(set) => super::camera_path_with(scene, px, sampler, stats, &mut |chain, end, e| {
            PathPasses::after_chain(set, chain).add(end, e, out)
        }),
    }
}
