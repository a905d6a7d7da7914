//! Random walks that build camera and light subpaths.

use super::vertex::{Vertex, VertexKind};
use crate::Rgb;
use crate::bsdf::Transport;
use crate::sampling::{Sampler, dims};
use crate::transport::roulette::survival_by_throughput;
use crate::transport::{CameraRay, ShadingPoint, Stats, camera_ray, sample_bsdf, start_light_path};
use crate::world::RenderScene;
use glam::{Vec2, Vec3};

/// A walk's first ray: origin, direction, throughput, the direction's solid-angle density,
/// and what it carries.
#[derive(Clone, Copy, Debug)]
pub struct WalkStart {
    pub o: Vec3,
    pub d: Vec3,
    pub beta: Rgb,
    pub pdf_dir: f32,
    pub mode: Transport,
}

/// A subpath's length limits: vertices (the origin included), the bounce from which
/// Russian roulette may end it, and what throughput its roulette reads.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    pub max_vertices: usize,
    pub rr_depth: usize,
    pub rr_scale: RouletteScale,
}

/// The throughput Russian roulette compares with 1 ([`survival_by_throughput`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RouletteScale {
    /// The throughput itself: a camera walk starts at 1. A light walk starts at the
    /// emitted power over its densities (far above 1), so it survives every bounce with
    /// the cap's 0.95 and runs about 20 bounces past `rr_depth`.
    Absolute,
    /// The throughput relative to the walk's first one (the product of the sampled
    /// scattering weights): a light walk then ends as a camera walk does.
    RelativeToStart,
}

/// Extend `path` (whose last vertex is the origin) by a random walk from
/// (o, d) with solid-angle density `pdf_dir`, until `max_vertices` are in
/// the path, the walk is absorbed, or Russian roulette ends it (after
/// `rr_depth` bounces; MIS densities ignore roulette, which keeps every
/// strategy unbiased). Dimensions start at `dim0`.
pub fn random_walk(
    scene: &RenderScene,
    start: WalkStart,
    lim: Limits,
    (sampler, dim0): (&mut impl Sampler, u32),
    path: &mut Vec<Vertex>,
    stats: &mut Stats,
) {
    let WalkStart {
        mut o,
        mut d,
        mut beta,
        pdf_dir,
        mode,
    } = start;
    let Limits {
        max_vertices,
        rr_depth,
        rr_scale,
    } = lim;
    let rr_norm = match rr_scale {
        RouletteScale::Absolute => 1.0,
        RouletteScale::RelativeToStart => {
            let b = beta.max_element();
            if b > 0.0 && b.is_finite() {
                1.0 / b
            } else {
                1.0
            }
        }
    };
    let mut pdf_fwd = pdf_dir;
    let mut bounces = 0usize;
    let mut eta_scale = 1.0f32;
    // where the walk stands (Light Path's depths: from the camera or from the light)
    use crate::shader::nodes::view::PathDepth;
    let (mut depth, mut kind) = if mode == Transport::Radiance {
        (PathDepth::default(), crate::scene::RayKind::Camera)
    } else {
        (PathDepth::OFF_CAMERA, crate::scene::RayKind::Diffuse)
    };
    while path.len() < max_vertices {
        stats.rays += 1;
        let prev_idx = path.len() - 1;
        // the camera's first segment is a camera ray, later ones are of the kind of the
        // scattering that made them (as pt's); a light walk's rays are diffuse
        let Some(mut si) = scene.intersect(o, d, f32::INFINITY, kind) else {
            if mode == Transport::Radiance && !scene.lights.infinite.is_empty() {
                let mut v = Vertex::camera(o + d, false);
                v.kind = VertexKind::Environment;
                v.wo = -d;
                v.beta = beta;
                v.pdf_fwd = pdf_fwd; // solid angle: a vertex at infinity
                v.light = scene.lights.infinite.first().copied();
                path.push(v);
            }
            break;
        };
        let passed = si.passed();
        si.on_path(depth);
        depth = depth.through(passed);
        let mut v = Vertex::surface(&si, -d, beta);
        v.pdf_fwd = path[prev_idx].convert_density(scene, pdf_fwd, &v);
        path.push(v);
        if path.len() >= max_vertices {
            break;
        }
        let Some(m) = si.material else { break }; // an analytic light's shape absorbs
        let bsdf = &scene.bsdf_ref_at(m, si.uv, si.hit);
        if bsdf.is_black() {
            break;
        }
        sampler.set_dimension(dims::walk_vertex(dim0, bounces));
        let x = ShadingPoint::new(&si, bsdf, d);
        let wo = x.wo;
        let uc = sampler.next_1d();
        let u = sampler.next_2d();
        let Some(s) = sample_bsdf(&x, uc, u, mode) else {
            break;
        };
        let (bs, wi) = (s.bs, s.wi);
        let scattered = crate::transport::scatter_kind(bsdf, wo, bs.wi, bs.delta);
        depth = depth.after(scattered, bs.delta);
        if mode == Transport::Radiance {
            kind = scattered; // light walks' rays stay diffuse (visibility)
        }
        beta *= s.weight;
        if mode == Transport::Radiance {
            eta_scale *= bs.eta * bs.eta;
        }
        let (pdf_rev_dir, delta) = if bs.delta {
            (0.0, true)
        } else {
            (bsdf.pdf(bs.wi, wo), false)
        };
        pdf_fwd = if delta { 0.0 } else { bs.pdf };
        let cur = path.len() - 1;
        path[cur].delta = delta;
        path[cur].scatter = Some((uc, wo.z * bs.wi.z < 0.0));
        let rev = path[cur].convert_density(scene, pdf_rev_dir, &path[prev_idx]);
        path[prev_idx].pdf_rev = rev;
        o = si.spawn(wi);
        d = wi;
        bounces += 1;
        if bounces >= rr_depth {
            let q = match rr_scale {
                RouletteScale::Absolute => survival_by_throughput(beta, eta_scale),
                RouletteScale::RelativeToStart => survival_by_throughput(beta * rr_norm, eta_scale),
            };
            if sampler.next_1d() >= q {
                break;
            }
            beta /= q;
        }
        if !(beta.max_element() > 0.0) || !beta.is_finite() {
            break;
        }
    }
}

/// A camera subpath through pixel corner `film` (full frame) + the sample's jitter: the camera
/// sample's dimensions, then the walk's from [`dims::CAMERA`].
pub fn camera_subpath(
    scene: &RenderScene,
    film: Vec2,
    sampler: &mut impl Sampler,
    lim: Limits,
    path: &mut Vec<Vertex>,
    stats: &mut Stats,
) {
    path.clear();
    let CameraRay { o, d, .. } = camera_ray(scene, film, sampler);
    path.push(Vertex::camera(o, scene.camera.is_delta_direction()));
    let (_, pdf_dir) = scene.camera.pdf_we(o, d);
    let pdf_dir = if scene.camera.is_delta_direction() {
        0.0
    } else {
        pdf_dir
    };
    let start = WalkStart {
        o,
        d,
        beta: Rgb::ONE,
        pdf_dir,
        mode: Transport::Radiance,
    };
    random_walk(scene, start, lim, (sampler, dims::CAMERA), path, stats);
}

/// A light subpath: a light chosen by power, an emitted ray, then a walk.
pub fn light_subpath(
    scene: &RenderScene,
    (sampler, dim0): (&mut impl Sampler, u32),
    lim: Limits,
    path: &mut Vec<Vertex>,
    stats: &mut Stats,
) {
    path.clear();
    if lim.max_vertices == 0 {
        return;
    }
    sampler.set_dimension(dim0);
    let ul = sampler.next_1d();
    let up = sampler.next_2d();
    let ud = sampler.next_2d();
    let Some(start) = start_light_path(scene, ul, up, ud) else {
        return;
    };
    let (es, pmf, infinite) = (start.es, start.pmf, start.infinite);
    let beta0 = Rgb::splat(1.0 / (pmf * es.pdf_pos));
    // for the environment, ng holds the ray direction; pdf_fwd is a direction density
    let v0_pdf = if infinite {
        pmf * es.pdf_dir
    } else {
        pmf * es.pdf_pos
    };
    path.push(Vertex::light(start.light, es.p, es.n, beta0, v0_pdf));
    let beta = es.le * beta0 * (start.cos / es.pdf_dir);
    let o = start.origin;
    let walk = WalkStart {
        o,
        d: es.dir,
        beta,
        pdf_dir: es.pdf_dir,
        mode: Transport::Importance,
    };
    let start = path.len();
    random_walk(
        scene,
        walk,
        lim,
        (sampler, dim0 + dims::LIGHT_START),
        path,
        stats,
    );
    if infinite && path.len() > start {
        // the first hit's density is the planar one on the bounding disk
        let mut pdf = es.pdf_pos;
        if path[start].is_on_surface() {
            pdf *= path[start].ng.dot(es.dir).abs();
        }
        path[start].pdf_fwd = pdf;
    }
}
