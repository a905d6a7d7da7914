//! Surfels: one-sided disks sampled over every surface with a diffuse lobe,
//! deterministically for a seed. Each sample point gives two surfels, one
//! per side (a wall lit outside and dark inside is two surfaces), so the
//! rasteriser can cull back faces and still see every wall as an occluder.
//!
//! Density follows the camera: the spacing on a triangle is `spacing_px`
//! pixel footprints at its nearest distance from the camera (about one
//! point per spacing² pixels of projected area), capped at the scene
//! radius / [`FLOOR_DIVISIONS`] so that surfaces far away or off screen keep
//! points (their bounce light still exists), and scaled up together when
//! the total would pass `max_points`.

use crate::Rgb;
use crate::bsdf::Bsdf;
use crate::geometry::HIT_ERROR;
use crate::sampling::hash::{Pcg32, mix64};
use crate::sampling::warp::uniform_triangle;
use crate::world::{HitRef, Interaction, RenderScene, uv_at};
use glam::{Vec2, Vec3};

/// Largest spacing: the scene radius over this (the floor of the density).
pub const FLOOR_DIVISIONS: f32 = 24.0;

/// A one-sided disk of the point cloud.
#[derive(Clone, Copy, Debug)]
pub struct Surfel {
    pub p: Vec3,
    /// Unit normal of the side it represents.
    pub n: Vec3,
    pub r: f32,
    pub area: f32,
    /// Diffuse albedo of that side (seen along the normal).
    pub albedo: Rgb,
    /// Outgoing radiance from direct light (ρ/π · E_direct).
    pub direct: Rgb,
    /// Outgoing radiance the gather reads (direct + the bounces computed so far).
    pub radiance: Rgb,
    /// The material and texture coordinates it was sampled at.
    pub material: u32,
    pub uv: Vec2,
    pub hit: HitRef,
}

/// How densely to sample.
#[derive(Clone, Copy, Debug)]
pub struct Density {
    pub spacing_px: f32,
    pub max_points: u64,
}

struct Tri {
    v: [Vec3; 3],
    bary: [Vec2; 3],
    inst: usize,
    t: usize,
    sub: usize,
    material: u32,
    area: f32,
    spacing: f32,
}

/// Most halvings of a triangle whose distance from the camera varies.
const MAX_SUBDIVISION: u32 = 6;

/// Split `v` into four until the spacing at its nearest and farthest corners differ by
/// less than 2× (a large floor gets dense near the camera, sparse far away); `emit`
/// receives (corners, sub-triangle id, spacing at the nearest point).
fn subdivide(
    v: [Vec3; 3],
    depth: u32,
    spacing: &dyn Fn(f32) -> f32,
    emit: &mut dyn FnMut(Corners, usize, f32),
) {
    let b = [Vec2::ZERO, Vec2::X, Vec2::Y];
    subdivide_id((v, b), depth, 1, spacing, emit)
}

/// A (sub-)triangle's corners: positions and their barycentrics (b1, b2) in the triangle.
type Corners = ([Vec3; 3], [Vec2; 3]);

fn subdivide_id(
    (v, b): Corners,
    depth: u32,
    id: usize,
    spacing: &dyn Fn(f32) -> f32,
    emit: &mut dyn FnMut(Corners, usize, f32),
) {
    let c = (v[0] + v[1] + v[2]) / 3.0;
    let ds = v.map(|p| p.length());
    let d_min = ds
        .iter()
        .chain([&c.length()])
        .fold(f32::INFINITY, |a, &b| a.min(b));
    let d_max = ds.iter().fold(0.0f32, |a, &b| a.max(b));
    let (s_near, s_far) = (spacing(d_min), spacing(d_max));
    let edge = (v[1] - v[0])
        .length()
        .max((v[2] - v[1]).length())
        .max((v[0] - v[2]).length());
    if depth >= MAX_SUBDIVISION || s_far < 2.0 * s_near || edge < 4.0 * s_near {
        emit((v, b), id, s_near);
        return;
    }
    let mid = |i: usize, j: usize| (0.5 * (v[i] + v[j]), 0.5 * (b[i] + b[j]));
    let (m0, m1, m2) = (mid(0, 1), mid(1, 2), mid(2, 0));
    let c0 = (v[0], b[0]);
    let c1 = (v[1], b[1]);
    let c2 = (v[2], b[2]);
    let parts = [[c0, m0, m2], [m0, c1, m1], [m2, m1, c2], [m0, m1, m2]];
    for (k, p) in parts.into_iter().enumerate() {
        let corners = (p.map(|x| x.0), p.map(|x| x.1));
        subdivide_id(corners, depth + 1, id * 4 + k, spacing, emit);
    }
}

/// Sample the surfels (radiance not yet computed) of `scene` for `seed`.
pub fn sample(scene: &RenderScene, density: Density, seed: u64) -> Vec<Surfel> {
    let floor = scene.radius / FLOOR_DIVISIONS;
    let mut tris = Vec::new();
    for (ii, inst) in scene.accel.instances.iter().enumerate() {
        let mesh = &scene.scene.meshes[inst.mesh];
        for (t, idx) in mesh.indices.iter().enumerate() {
            let material = mesh.material(t).min(scene.materials.len() as u32 - 1);
            if !scene.materials[material as usize].bsdf.has_diffuse() {
                continue;
            }
            let v = idx.map(|i| inst.to_render.transform_point3(mesh.positions[i as usize]));
            let spacing = |d: f32| {
                (density.spacing_px * scene.camera.pixel_footprint(d))
                    .min(floor)
                    .max(1e-6)
            };
            subdivide(v, 0, &spacing, &mut |(v, bary), sub, spacing| {
                let area = 0.5 * (v[1] - v[0]).cross(v[2] - v[0]).length();
                if area > 0.0 {
                    tris.push(Tri {
                        v,
                        bary,
                        inst: ii,
                        t,
                        sub,
                        material,
                        area,
                        spacing,
                    });
                }
            });
        }
    }
    let expected: f64 = tris
        .iter()
        .map(|t| (t.area / (t.spacing * t.spacing)) as f64)
        .sum();
    let scale = if expected > density.max_points as f64 {
        (expected / density.max_points as f64).sqrt() as f32
    } else {
        1.0
    };
    let mut out = Vec::new();
    for tri in &tris {
        let s = tri.spacing * scale;
        let c = tri.area / (s * s);
        let mut rng = Pcg32::new(
            seed ^ 0x05ee_d9b1,
            mix64(mix64((tri.inst as u64) << 32 | tri.t as u64) ^ tri.sub as u64),
        );
        // c ≥ 1: ceil(c) points sharing the area; c < 1: one point of area s² with probability c
        let (n, area) = if c >= 1.0 {
            let n = c.ceil() as u32;
            (n, tri.area / n as f32)
        } else {
            ((rng.next_f32() < c) as u32, s * s)
        };
        let shift = Vec2::new(rng.next_f32(), rng.next_f32());
        let [a, b, cc] = tri.v;
        let ng = (b - a).cross(cc - a).normalize();
        let mesh = &scene.scene.meshes[scene.accel.instances[tri.inst].mesh];
        for i in 0..n {
            // the R2 sequence, shifted: stratified over the triangle
            let u = (shift + Vec2::new(0.754_877_7, 0.569_840_3) * i as f32).fract();
            let bc = uniform_triangle(u);
            let p = a * (1.0 - bc.x - bc.y) + b * bc.x + cc * bc.y;
            let tb = tri.bary[0] * (1.0 - bc.x - bc.y) + tri.bary[1] * bc.x + tri.bary[2] * bc.y;
            let uv = uv_at(mesh, tri.t, tb.x, tb.y);
            let hit = HitRef {
                instance: tri.inst as u32,
                prim: tri.t as u32,
                b1: tb.x,
                b2: tb.y,
                // a surfel is lit for diffuse gathers (Light Path: a diffuse ray off the camera)
                kind: HitRef::encode_kind(crate::scene::RayKind::Diffuse),
                path: crate::shader::nodes::view::PathDepth::OFF_CAMERA,
                ..HitRef::NONE
            };
            let bsdf = scene.bsdf_at(tri.material, uv, hit);
            let albedo = bsdf.diffuse_albedo(Vec3::Z);
            let r = (area / std::f32::consts::PI).sqrt();
            for n in [ng, -ng] {
                out.push(Surfel {
                    p,
                    n,
                    r,
                    area,
                    albedo,
                    direct: Rgb::ZERO,
                    radiance: Rgb::ZERO,
                    material: tri.material,
                    uv,
                    hit,
                });
            }
        }
    }
    out
}

/// A hit at the surfel, facing its side (for next-event estimation there).
pub fn interaction(s: &Surfel) -> Interaction {
    Interaction {
        p: s.p,
        t: 1.0,
        ng: s.n,
        ns: s.n,
        uv: s.uv,
        material: Some(s.material),
        light: None,
        err: HIT_ERROR * (4.0 * s.p.abs().max_element() + 1e-3),
        holdout: false,
        hit: s.hit,
    }
}

/// The Lambertian lobe a surfel reflects with.
pub fn lambert(s: &Surfel) -> Bsdf {
    Bsdf::Lambert { albedo: s.albedo }
}
