//! Connection strategies (s light vertices, t camera vertices) and their MIS
//! weights, written from Veach's thesis (ch. 10) in the ratio form used by
//! pbrt: each strategy's density relative to the one that made the path is
//! a product of reverse/forward density ratios along the path.

use super::Heuristic;
use super::vertex::{EndPdf, Vertex, VertexKind};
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

/// Join light vertex `qs` (BSDF `bq`; its shading normal [`Vertex::seen_from`] `pt`) to
/// camera vertex `pt` (BSDF `bp`): None when they coincide. Visibility is the caller's
/// ([`visible`]).
#[inline]
pub fn join(
    scene: &RenderScene,
    (qs, bq): (&Vertex, &Bsdf),
    (pt, bp): (&Vertex, &Bsdf),
) -> Option<Join> {
    let qs: &Vertex = &qs.seen_from(scene, (pt.p - qs.p).normalize_or_zero());
    let g = geometry_term(qs, pt)?;
    let f = qs.beta * qs.f_with(scene, bq, pt, true) * pt.f_with(scene, bp, qs, false) * pt.beta;
    Some(Join { f, g })
}

/// [`join`] with both ends' BSDF densities from the same evaluations (for the MIS weight);
/// `qs` already [`Vertex::seen_from`] `pt` and `bq` its BSDF there.
fn join_with_ends(
    scene: &RenderScene,
    (qs, bq): (&Vertex, &Bsdf),
    (pt, bp): (&Vertex, &Bsdf),
) -> Option<(Join, Known)> {
    let g = geometry_term(qs, pt)?;
    let (fq, light) = qs.f_pdf_with(scene, bq, pt, true);
    let (fp, camera) = pt.f_pdf_with(scene, bp, qs, false);
    let f = qs.beta * fq * fp * pt.beta;
    Some((
        Join { f, g },
        Known {
            light,
            camera,
            choice: None,
        },
    ))
}

/// |cos| |cos| / d² between two vertices (shading normals); None when they coincide.
#[inline]
fn geometry_term(qs: &Vertex, pt: &Vertex) -> Option<f32> {
    let w = pt.p - qs.p;
    let d2 = w.length_squared();
    if !(d2 > 0.0) {
        return None;
    }
    let wn = w / d2.sqrt();
    Some(qs.abs_cos(wn) * pt.abs_cos(wn) / d2)
}

/// What a connection computed that its MIS weight reads again: the BSDF densities at its
/// end vertices where they are surfaces (`light`: the light subpath's end qs, `camera`:
/// the camera subpath's end pt), from the evaluations that gave its value
/// ([`Vertex::f_pdf`]), and for s = 1 choosing by place the probability of its light there
/// (`choice`; [`crate::lights::LightSet::choose_at`] gives it as `pmf_at` would).
#[derive(Clone, Copy, Debug, Default)]
pub struct Known {
    pub light: Option<EndPdf>,
    pub camera: Option<EndPdf>,
    pub choice: Option<f32>,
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
    let memo = &mut Memo::default();
    connect_over(scene, light, camera, st, (sampler, dim), mis, memo, stats)
}

/// The unoccluded value of a general connection (s ≥ 2, t ≥ 2): both throughputs, both
/// BSDFs and the geometry term; None when it is zero or cannot be made.
fn general_value(
    scene: &RenderScene,
    light: &[Vertex],
    camera: &[Vertex],
    s: usize,
    t: usize,
) -> Option<(Rgb, Known)> {
    let (qs, pt) = (&light[s - 1], &camera[t - 1]);
    if !qs.connectible(scene) || !pt.connectible(scene) {
        return None;
    }
    let qs: &Vertex = &qs.seen_from(scene, (pt.p - qs.p).normalize_or_zero());
    let (bq, bp) = (
        scene.bsdf_ref_at(qs.material?, qs.uv, qs.hit),
        scene.bsdf_ref_at(pt.material?, pt.uv, pt.hit),
    );
    let (j, ends) = join_with_ends(scene, (qs, &bq), (pt, &bp))?;
    let v = j.f * j.g;
    (v.max_element() > 0.0).then_some((v, ends))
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
    (ends, memo): (Known, &mut Memo),
    mis: Option<(Heuristic, Strategies)>,
) -> Option<Connection> {
    if !value.is_finite() {
        return None;
    }
    let weight = match mis {
        Some((h, set)) => {
            let known = (sampled.as_ref(), ends, memo);
            mis_weight_with(scene, light, camera, known, st, h, set)
        }
        None => 1.0,
    };
    Some(Connection {
        value: value * weight,
        weight,
        film,
        sampled,
    })
}

/// What the MIS weights of one sample's connections share, computed at the first that
/// needs it: a new one for each pair of subpaths.
#[derive(Clone, Copy, Debug, Default)]
pub struct Memo {
    /// [`choice_by_place`] of the light subpath's start (y₀ = light[0], z₁ = light[1]):
    /// what every general connection's weight reads.
    light_start: Option<f32>,
}

/// [`connect`] with MIS over a subset of the strategies (`mis`: the heuristic and the
/// strategies the caller evaluates; None: weight 1). `memo`: shared by the connections
/// of one pair of subpaths (a new [`Memo`] for each pair).
#[allow(clippy::too_many_arguments)]
pub fn connect_over(
    scene: &RenderScene,
    light: &[Vertex],
    camera: &[Vertex],
    st: Strategy,
    (sampler, dim): (&mut impl Sampler, u32),
    mis: Option<(Heuristic, Strategies)>,
    memo: &mut Memo,
    stats: &mut Stats,
) -> Option<Connection> {
    let Strategy { s, t } = st;
    if t == 0 || s + t < 2 {
        return None;
    }
    let mut sampled: Option<Vertex> = None;
    let mut film = None;
    let mut ends = Known::default();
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
        let qs: &Vertex = &qs.seen_from(scene, cs.wi);
        let (fq, end) = qs.f_pdf(scene, &cv, true);
        ends.light = end;
        let mut v = qs.beta * fq * cv.beta;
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
        let (fp, end) = pt.f_pdf(scene, &lv, false);
        ends.camera = end;
        ends.choice = by_place.then_some(pmf);
        let mut v = pt.beta * fp * ls.li * (1.0 / (pmf * ls.pdf));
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
        let (v, e) = general_value(scene, light, camera, s, t)?;
        if !visible(scene, &light[s - 1], &camera[t - 1], None, stats) {
            return None;
        }
        value = v;
        ends = e;
    }
    weighted(
        scene,
        light,
        camera,
        st,
        value,
        film,
        sampled,
        (ends, memo),
        mis,
    )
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
    let known = (sampled, Known::default(), &mut Memo::default());
    mis_weight_with(scene, light, camera, known, st, heuristic, set)
}

/// [`mis_weight_over`] with the end vertices' BSDF densities given where the connection
/// evaluated them (`ends`; the others are evaluated here).
fn mis_weight_with(
    scene: &RenderScene,
    light: &[Vertex],
    camera: &[Vertex],
    (sampled, ends, memo): (Option<&Vertex>, Known, &mut Memo),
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
    // the (up to) four vertices around the connection (borrowed: a vertex is ~140 bytes);
    // their updated reverse densities are kept beside them, and the two ends count as
    // not delta
    // for (1, 1) the sampled vertex is the lens point: the light vertex is the subpath's own
    let qs = (s > 0).then(|| match sampled {
        Some(v) if s == 1 && t > 1 => v,
        _ => &light[s - 1],
    });
    let pt = (t > 0).then(|| match sampled {
        Some(v) if t == 1 => v,
        _ => &camera[t - 1],
    });
    let qs_minus = (s > 1).then(|| &light[s - 2]);
    let pt_minus = (t > 1).then(|| &camera[t - 2]);
    // the connection's own BSDF densities where it has them (`fwd`: from the vertex's
    // predecessor toward the other end, `rev`: back), as densities of the vertex reached
    let (end_q, end_p) = (ends.light, ends.camera);
    let own_rev = |v: Option<&Vertex>| v.map_or(0.0, |v| v.pdf_rev);
    let (mut rev_pt, mut rev_pt_minus) = (own_rev(pt), own_rev(pt_minus));
    let (mut rev_qs, mut rev_qs_minus) = (own_rev(qs), own_rev(qs_minus));
    if let Some(p) = pt {
        rev_pt = match (qs, pt_minus, end_q) {
            (Some(q), _, Some(e)) => q.convert_density(scene, e.fwd, p),
            (Some(q), _, None) => q.pdf(scene, qs_minus, p),
            (None, Some(pm), _) => p.pdf_light_origin(scene, pm),
            (None, None, _) => 0.0,
        };
    }
    if let (Some(pm), Some(p)) = (pt_minus, pt) {
        rev_pt_minus = match (qs, end_p) {
            (Some(_), Some(e)) => p.convert_density(scene, e.rev, pm),
            (Some(q), None) => p.pdf(scene, Some(q), pm),
            (None, _) => p.pdf_light(scene, pm),
        };
    }
    if let (Some(q), Some(p)) = (qs, pt) {
        rev_qs = match (end_p, pt_minus) {
            (Some(e), Some(_)) => p.convert_density(scene, e.fwd, q),
            _ => p.pdf(scene, pt_minus, q),
        };
    }
    if let (Some(qm), Some(q)) = (qs_minus, qs) {
        rev_qs_minus = match (end_q, pt) {
            (Some(e), Some(_)) => q.convert_density(scene, e.rev, qm),
            _ => q.pdf(scene, pt, qm),
        };
    }
    // the path's vertices by index (the sampled one in place of the subpath's own), and
    // their (reverse density, forward density, delta) with the four updated ones
    let cam = |i: usize| -> &Vertex {
        match pt {
            Some(p) if i + 1 == t => p,
            _ => &camera[i],
        }
    };
    let lig = |i: usize| -> &Vertex {
        match qs {
            Some(q) if i + 1 == s => q,
            _ => &light[i],
        }
    };
    let cam_d = |i: usize| -> (f32, f32, bool) {
        let v = cam(i);
        if i + 1 == t {
            (rev_pt, v.pdf_fwd, false)
        } else if i + 2 == t {
            (rev_pt_minus, v.pdf_fwd, v.delta)
        } else {
            (v.pdf_rev, v.pdf_fwd, v.delta)
        }
    };
    let lig_d = |i: usize| -> (f32, f32, bool) {
        let v = lig(i);
        if i + 1 == s {
            (rev_qs, v.pdf_fwd, false)
        } else if i + 2 == s {
            (rev_qs_minus, v.pdf_fwd, v.delta)
        } else {
            (v.pdf_rev, v.pdf_fwd, v.delta)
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
        // for s ≥ 2, y₀ and z₁ are the light subpath's first two vertices
        let k = if s >= 2 {
            *memo
                .light_start
                .get_or_insert_with(|| choice_by_place(scene, y0, z1))
        } else {
            match (ends.choice, y0.light) {
                // s = 1's own light, chosen at z₁ = pt: the probability it was chosen with
                (Some(pmf), Some(l)) if s == 1 && t >= 2 => place_ratio(pmf, scene.lights.pmf(l)),
                _ => choice_by_place(scene, y0, z1),
            }
        };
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
        let (rev, fwd, delta) = cam_d(i);
        ri *= pick(rev) / pick(fwd);
        // t' = 1 cannot reach a vertex at infinity (the lens is not sampled toward it)
        let impossible = i == 1 && cam(i).is_infinite(scene);
        if !delta && !cam_d(i - 1).2 && !impossible {
            sum += ri * counted(s + t - i, i) * place(s + t - i, i);
        }
    }
    ri = 1.0;
    for i in (0..s).rev() {
        let (rev, fwd, delta) = lig_d(i);
        ri *= pick(rev) / pick(fwd);
        let delta_before = if i > 0 {
            lig_d(i - 1).2
        } else {
            lig(i).is_delta_light(scene)
        };
        if !delta && !delta_before {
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
    let ratio = place_ratio;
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

/// The ratio of a light's density by place to its density by power (1 where the one by
/// power is zero or the ratio is not finite).
#[inline]
fn place_ratio(by_place: f32, by_power: f32) -> f32 {
    let r = by_place / by_power;
    if by_power > 0.0 && r.is_finite() {
        r
    } else {
        1.0
    }
}
