//! Connection strategies (s light vertices, t camera vertices) and their MIS
//! weights, written from Veach's thesis (ch. 10) in the ratio form used by
//! pbrt: each strategy's density relative to the one that made the path is
//! a product of reverse/forward density ratios along the path.

use super::Heuristic;
use super::vertex::{Vertex, VertexKind};
use crate::Rgb;
use crate::bsdf::Bsdf;
use crate::geometry::{HIT_ERROR, offset_point};
use crate::sampling::Sampler;
use crate::transport::Stats;
use crate::world::RenderScene;
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Strategy {
    pub s: usize,
    pub t: usize,
}

/// The strategies a method evaluates and how often; MIS weights are taken over exactly
/// these (each strategy's density times its expected number of samples, Veach's
/// multi-sample model). A subset stays unbiased as long as every path keeps a strategy
/// that can sample it: s = 0, s = 1 and t = 1 are always in, and long general connections
/// are dropped only from paths whose first vertex after the light (z₁) can be connected —
/// s = 1 then samples them — not from, e.g., L S D D S E under a point light, which only a
/// general connection reaches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strategies {
    /// General connections (s ≥ 2, t ≥ 2) only on paths of at most this many segments.
    pub max_connection_length: usize,
    /// Expected number of light subpaths per camera subpath (≤ 1: a sample traces one with
    /// this probability and divides what it gives by it): the count of every strategy that
    /// uses a light-subpath vertex (t = 1, and s ≥ 2).
    pub light_paths: f32,
    /// s = 1 chooses its light by where the camera vertex is, as `pt`'s next-event estimation
    /// ([`crate::lights::LightSet::choose_at`]), instead of by power as light subpaths
    /// start; the weights count that strategy's density with this choice
    /// ([`choice_by_place`]).
    pub light_choice_by_place: bool,
}

impl Strategies {
    /// Every (s, t), once each (s = 1 choosing its light by power).
    pub const ALL: Strategies = Strategies {
        max_connection_length: usize::MAX,
        light_paths: 1.0,
        light_choice_by_place: false,
    };

    /// Is strategy (s, t) one of them, on a path whose vertex z₁ (the one after the light)
    /// is `z1_connectible`?
    #[inline]
    pub fn has(&self, s: usize, t: usize, z1_connectible: bool) -> bool {
        s < 2 || t < 2 || s + t - 1 <= self.max_connection_length || !z1_connectible
    }

    /// Expected number of samples of strategy (s, t) per camera sample (0: not used).
    #[inline]
    pub fn count(&self, s: usize, t: usize, z1_connectible: bool) -> f32 {
        if !self.has(s, t, z1_connectible) {
            0.0
        } else if s >= 2 || (t == 1 && s >= 1) {
            self.light_paths
        } else {
            1.0
        }
    }
}

/// A strategy's MIS-weighted contribution; `film` is set for t = 1 (a splat).
#[derive(Clone, Copy, Debug)]
pub struct Connection {
    pub value: Rgb,
    pub weight: f32,
    pub film: Option<Vec2>,
    /// The vertex the strategy sampled: the lens point for t = 1, the light point for
    /// s = 1 (None for the others).
    pub sampled: Option<Vertex>,
}

/// A ray origin at `v` for leaving toward `target` (offset off its surface).
pub fn spawn_toward(v: &Vertex, target: Vec3) -> Vec3 {
    if !v.is_on_surface() {
        return v.p;
    }
    let w = target - v.p;
    let n = if v.ng.dot(w) >= 0.0 { v.ng } else { -v.ng };
    offset_point(v.p, n, v.err.max(HIT_ERROR * v.p.abs().max_element()))
}

/// Two surface vertices joined by an edge, before its visibility: the product of both
/// throughputs and both BSDFs (`f`, the light vertex's in importance mode), and the
/// geometry term `g` = |cos| |cos| / d² (shading normals); the contribution is f · g.
#[derive(Clone, Copy, Debug)]
pub struct Join {
    pub f: Rgb,
    pub g: f32,
}

/// Join light vertex `qs` (BSDF `bq`) to camera vertex `pt` (BSDF `bp`): None when they
/// coincide. Visibility is the caller's ([`visible`]).
#[inline]
pub fn join(
    scene: &RenderScene,
    (qs, bq): (&Vertex, &Bsdf),
    (pt, bp): (&Vertex, &Bsdf),
) -> Option<Join> {
    let w = pt.p - qs.p;
    let d2 = w.length_squared();
    if !(d2 > 0.0) {
        return None;
    }
    let wn = w / d2.sqrt();
    let g = qs.abs_cos(wn) * pt.abs_cos(wn) / d2;
    let f = qs.beta * qs.f_with(scene, bq, pt, true) * pt.f_with(scene, bp, qs, false) * pt.beta;
    Some(Join { f, g })
}

/// Is the segment between `a` and `b` unoccluded (`light`: the light `b` lies on, which
/// does not block)? One shadow ray.
pub fn visible(
    scene: &RenderScene,
    a: &Vertex,
    b: &Vertex,
    light: Option<u32>,
    stats: &mut Stats,
) -> bool {
    stats.rays += 1;
    let o = spawn_toward(a, b.p);
    let target = spawn_toward(b, a.p);
    !scene.occluded_to(o, target, light)
}

/// Evaluate strategy (s, t) on the given subpaths. `sampler` supplies the
/// extra sample of s = 1 (a light point) and t = 1 (a lens point), from `dim`.
/// `heuristic` None: no MIS (weight 1, for methods using a single strategy).
pub fn connect(
    scene: &RenderScene,
    light: &[Vertex],
    camera: &[Vertex],
    st: Strategy,
    (sampler, dim): (&mut impl Sampler, u32),
    heuristic: Option<Heuristic>,
    stats: &mut Stats,
) -> Option<Connection> {
    let mis = heuristic.map(|h| (h, Strategies::ALL));
    connect_over(scene, light, camera, st, (sampler, dim), mis, stats)
}

/// The unoccluded value of a general connection (s ≥ 2, t ≥ 2): both throughputs, both
/// BSDFs and the geometry term; None when it is zero or cannot be made.
fn general_value(
    scene: &RenderScene,
    light: &[Vertex],
    camera: &[Vertex],
    s: usize,
    t: usize,
) -> Option<Rgb> {
    let (qs, pt) = (&light[s - 1], &camera[t - 1]);
    if !qs.connectible(scene) || !pt.connectible(scene) {
        return None;
    }
    let (bq, bp) = (
        scene.bsdf_ref_at(qs.material?, qs.uv, qs.hit),
        scene.bsdf_ref_at(pt.material?, pt.uv, pt.hit),
    );
    let j = join(scene, (qs, &bq), (pt, &bp))?;
    let v = j.f * j.g;
    (v.max_element() > 0.0).then_some(v)
}

/// `value` weighted by MIS over `mis`'s strategies (None: weight 1); None when not finite.
#[allow(clippy::too_many_arguments)]
fn weighted(
    scene: &RenderScene,
    light: &[Vertex],
    camera: &[Vertex],
    st: Strategy,
    value: Rgb,
    film: Option<Vec2>,
    sampled: Option<Vertex>,
    mis: Option<(Heuristic, Strategies)>,
) -> Option<Connection> {
    if !value.is_finite() {
        return None;
    }
    let weight = match mis {
        Some((h, set)) => mis_weight_over(scene, light, camera, sampled.as_ref(), st, h, set),
        None => 1.0,
    };
    Some(Connection {
        value: value * weight,
        weight,
        film,
        sampled,
    })
}

/// [`connect`] with MIS over a subset of the strategies (`mis`: the heuristic and the
/// strategies the caller evaluates; None: weight 1).
pub fn connect_over(
    scene: &RenderScene,
    light: &[Vertex],
    camera: &[Vertex],
    st: Strategy,
    (sampler, dim): (&mut impl Sampler, u32),
    mis: Option<(Heuristic, Strategies)>,
    stats: &mut Stats,
) -> Option<Connection> {
    let Strategy { s, t } = st;
    if t == 0 || s + t < 2 {
        return None;
    }
    let mut sampled: Option<Vertex> = None;
    let mut film = None;
    let value: Rgb;
    if s == 0 {
        let pt = &camera[t - 1];
        if t < 2 || !pt.is_emitter(scene) {
            return None;
        }
        value = pt.beta * pt.le(scene, &camera[t - 2]);
    } else if t == 1 {
        let qs = &light[s - 1];
        if !qs.connectible(scene) || qs.is_infinite(scene) {
            return None;
        }
        sampler.set_dimension(dim);
        let cs = scene.camera.sample_wi(qs.p, sampler.next_2d())?;
        if cs.pdf <= 0.0 || cs.we <= 0.0 {
            return None;
        }
        let mut cv = Vertex::camera(cs.p, false);
        cv.beta = Rgb::splat(cs.we / cs.pdf);
        let mut v = qs.beta * qs.f(scene, &cv, true) * cv.beta;
        if qs.is_on_surface() {
            v *= qs.ns.dot(cs.wi).abs();
        }
        if v.max_element() <= 0.0
            || !visible(
                scene,
                qs,
                &cv,
                qs.light.filter(|_| qs.kind == VertexKind::Light),
                stats,
            )
        {
            return None;
        }
        value = v;
        film = Some(cs.film);
        sampled = Some(cv);
    } else if s == 1 {
        let pt = &camera[t - 1];
        if !pt.connectible(scene) {
            return None;
        }
        sampler.set_dimension(dim);
        let by_place = mis.is_some_and(|(_, set)| set.light_choice_by_place);
        let ul = sampler.next_1d();
        let (li, pmf) = if by_place {
            scene.lights.choose_at(pt.p, pt.ng, ul)?
        } else {
            scene.lights.choose(ul)?
        };
        let ls = scene.sample_light_li(li, pt.p, sampler.next_2d())?;
        if ls.pdf <= 0.0 || ls.li.max_element() <= 0.0 {
            return None;
        }
        let lv = if ls.infinite {
            let far = pt.p + ls.wi * (2.0 * (scene.radius + (pt.p - scene.center).length()) + 1.0);
            Vertex::light(li, far, -ls.wi, Rgb::ONE, 0.0)
        } else {
            Vertex::light(li, ls.target, ls.n, Rgb::ONE, 0.0)
        };
        let mut v = pt.beta * pt.f(scene, &lv, false) * ls.li * (1.0 / (pmf * ls.pdf));
        if pt.is_on_surface() {
            v *= pt.ns.dot(ls.wi).abs();
        }
        if v.max_element() <= 0.0 {
            return None;
        }
        stats.rays += 1;
        let o = spawn_toward(pt, pt.p + ls.wi);
        let blocked = if ls.infinite {
            scene.occluded_dir(o, ls.wi, f32::INFINITY, Some(li))
        } else {
            let target = if ls.n == Vec3::ZERO {
                ls.target
            } else {
                spawn_toward(&lv, pt.p)
            };
            scene.occluded_to(o, target, Some(li))
        };
        if blocked {
            return None;
        }
        let mut lv = lv;
        // the density by power (the weights scale it for a choice by place)
        lv.pdf_fwd = lv.pdf_light_origin(scene, pt);
        value = v;
        sampled = Some(lv);
    } else {
        let v = general_value(scene, light, camera, s, t)?;
        if !visible(scene, &light[s - 1], &camera[t - 1], None, stats) {
            return None;
        }
        value = v;
    }
    weighted(scene, light, camera, st, value, film, sampled, mis)
}

/// MIS weight of strategy (s, t) for the path made of `light[..s]` and
/// `camera[..t]` (with `sampled` replacing the light vertex for s = 1 or the
/// camera vertex for t = 1).
pub fn mis_weight(
    scene: &RenderScene,
    light: &[Vertex],
    camera: &[Vertex],
    sampled: Option<&Vertex>,
    s: usize,
    t: usize,
    heuristic: Heuristic,
) -> f32 {
    let st = Strategy { s, t };
    mis_weight_over(
        scene,
        light,
        camera,
        sampled,
        st,
        heuristic,
        Strategies::ALL,
    )
}

/// [`mis_weight`] over the strategies of `set` only (the others count as not there).
pub fn mis_weight_over(
    scene: &RenderScene,
    light: &[Vertex],
    camera: &[Vertex],
    sampled: Option<&Vertex>,
    st: Strategy,
    heuristic: Heuristic,
    set: Strategies,
) -> f32 {
    let Strategy { s, t } = st;
    let pick = |v: f32| {
        let v = if v != 0.0 { v } else { 1.0 };
        match heuristic {
            Heuristic::Balance => v,
            Heuristic::Power => v * v,
        }
    };
    // the (up to) four vertices around the connection, with updated densities
    // for (1, 1) the sampled vertex is the lens point: the light vertex is the subpath's own
    let mut qs = (s > 0).then(|| match sampled {
        Some(v) if s == 1 && t > 1 => *v,
        _ => light[s - 1],
    });
    let mut pt = (t > 0).then(|| match sampled {
        Some(v) if t == 1 => *v,
        _ => camera[t - 1],
    });
    let mut qs_minus = (s > 1).then(|| light[s - 2]);
    let mut pt_minus = (t > 1).then(|| camera[t - 2]);
    if let Some(p) = pt.as_mut() {
        p.delta = false;
    }
    if let Some(q) = qs.as_mut() {
        q.delta = false;
    }
    if let Some(p) = pt {
        let rev = match (qs.as_ref(), pt_minus.as_ref()) {
            (Some(q), _) => q.pdf(scene, qs_minus.as_ref(), &p),
            (None, Some(pm)) => p.pdf_light_origin(scene, pm),
            (None, None) => 0.0,
        };
        pt.as_mut().unwrap().pdf_rev = rev;
    }
    if let (Some(pm), Some(p)) = (pt_minus, pt) {
        let rev = match qs.as_ref() {
            Some(q) => p.pdf(scene, Some(q), &pm),
            None => p.pdf_light(scene, &pm),
        };
        pt_minus.as_mut().unwrap().pdf_rev = rev;
    }
    if let (Some(q), Some(p)) = (qs, pt) {
        qs.as_mut().unwrap().pdf_rev = p.pdf(scene, pt_minus.as_ref(), &q);
    }
    if let (Some(qm), Some(q)) = (qs_minus, qs) {
        qs_minus.as_mut().unwrap().pdf_rev = q.pdf(scene, pt.as_ref(), &qm);
    }
    // the path's vertices by index, the four updated ones in place of the subpaths' own
    // (borrowed: a vertex is ~140 bytes and the loops below read three of its fields)
    let cam = |i: usize| -> &Vertex {
        match (pt.as_ref(), pt_minus.as_ref()) {
            (Some(p), _) if i + 1 == t => p,
            (_, Some(pm)) if i + 2 == t => pm,
            _ => &camera[i],
        }
    };
    let lig = |i: usize| -> &Vertex {
        match (qs.as_ref(), qs_minus.as_ref()) {
            (Some(q), _) if i + 1 == s => q,
            (_, Some(qm)) if i + 2 == s => qm,
            _ => &light[i],
        }
    };
    // each other strategy's density relative to this one's, times their counts' ratio
    let z1 = if s >= 2 {
        lig(1)
    } else if s == 1 {
        cam(t - 1)
    } else {
        cam(t - 2)
    };
    let z1_connectible = z1.connectible(scene);
    // s = 1 choosing its light by place (for t ≥ 2; (1, 1) joins the light subpath's own
    // start): its density is the one by power (which the ratios below use) times `k`
    let k = if set.light_choice_by_place {
        let y0 = if s >= 1 { lig(0) } else { cam(t - 1) };
        let k = choice_by_place(scene, y0, z1);
        match heuristic {
            Heuristic::Balance => k,
            Heuristic::Power => k * k,
        }
    } else {
        1.0
    };
    let by_place = |s2: usize, t2: usize| s2 == 1 && t2 >= 2;
    let place = |s2: usize, t2: usize| match (by_place(s, t), by_place(s2, t2)) {
        (false, true) => k,
        (true, false) => 1.0 / k,
        _ => 1.0,
    };
    let own = set.count(s, t, z1_connectible);
    let counted = |s2: usize, t2: usize| {
        let n = set.count(s2, t2, z1_connectible);
        if n == own {
            1.0
        } else {
            let r = n / own;
            match heuristic {
                Heuristic::Balance => r,
                Heuristic::Power => r * r,
            }
        }
    };
    let mut sum = 0.0f32;
    let mut ri = 1.0f32;
    for i in (1..t).rev() {
        let v = cam(i);
        ri *= pick(v.pdf_rev) / pick(v.pdf_fwd);
        // t' = 1 cannot reach a vertex at infinity (the lens is not sampled toward it)
        let impossible = i == 1 && v.is_infinite(scene);
        if !v.delta && !cam(i - 1).delta && !impossible {
            sum += ri * counted(s + t - i, i) * place(s + t - i, i);
        }
    }
    ri = 1.0;
    for i in (0..s).rev() {
        let v = lig(i);
        ri *= pick(v.pdf_rev) / pick(v.pdf_fwd);
        let delta_before = if i > 0 {
            lig(i - 1).delta
        } else {
            v.is_delta_light(scene)
        };
        if !v.delta && !delta_before {
            sum += ri * counted(i, s + t - i) * place(i, s + t - i);
        }
    }
    let w = 1.0 / (1.0 + sum);
    if w.is_finite() { w } else { 0.0 }
}

/// How much more likely light vertex `y0` is under s = 1's choice by place at `z1` (the
/// vertex it joins) than under the choice by power light subpaths start with: the ratio of
/// the two light-origin densities (over every light at infinity for an escaped ray; 1 when
/// the power density is zero or the set chooses by power everywhere).
pub fn choice_by_place(scene: &RenderScene, y0: &Vertex, z1: &Vertex) -> f32 {
    let lights = &scene.lights;
    let ratio = |by_place: f32, by_power: f32| {
        let r = by_place / by_power;
        if by_power > 0.0 && r.is_finite() {
            r
        } else {
            1.0
        }
    };
    let at = |l: u32| lights.pmf_at(z1.p, z1.ng, l);
    if y0.kind == VertexKind::Environment {
        let (mut place, mut power) = (0.0, 0.0);
        for &e in &lights.infinite {
            let d = lights.lights[e as usize].pdf_le(Vec3::ZERO, y0.wo).1;
            place += at(e) * d;
            power += lights.pmf(e) * d;
        }
        return ratio(place, power);
    }
    match y0.light {
        Some(l) => ratio(at(l), lights.pmf(l)),
        None => 1.0,
    }
}
