//! Emitted radiance of the lights as the shared service every method reads: at a point a
//! path hit, at a point next-event estimation sampled, at the start of a light path. For
//! emissive triangles whose radiance a node program drives (an Emission shader fed by an
//! image texture or a procedural, a per-hit mix over an emissive leaf) the program runs at
//! that very point — UV, position and normals there, the view (Incoming, Fresnel, …) from
//! the other end of the ray — so a hit and a sample of the same point see the same
//! radiance. The light choice by power reads each such triangle's mean radiance, estimated
//! once per render at a fixed set of points ([`RenderScene::estimate_shaded_emitters`]).

use super::{HitRef, RenderScene, uv_at};
use crate::Rgb;
use crate::lights::emit::EmissionSample;
use crate::lights::{LightSample, ShadedRef};
use crate::sampling::warp;
use glam::{Vec2, Vec3};

/// Most program runs the estimate of all emitters' means may take (points per triangle
/// shrink from [`ESTIMATE_POINTS`] to 1 as triangles grow in number).
const ESTIMATE_BUDGET: usize = 1 << 18;
/// Points per triangle of the mean-radiance estimate (the centroid and a Hammersley set).
const ESTIMATE_POINTS: usize = 16;
/// A triangle whose estimate is below this share of its material's mean keeps that share:
/// a program may emit where the fixed points saw nothing, so no emitter gets probability 0.
const ESTIMATE_FLOOR: f32 = 0.01;

impl RenderScene<'_> {
    /// Radiance light `li` emits at its point `q` toward `w_out` (unit); `n`: the surface
    /// normal there (analytic shapes), `seen`: the hit of the ray that found the point (its
    /// kind, length and path, which Light Path reads; None for a sampled point). For an
    /// emissive triangle with a program, the program at `q`.
    pub fn light_le(&self, li: u32, q: Vec3, n: Vec3, w_out: Vec3, seen: Option<&HitRef>) -> Rgb {
        let light = &self.lights.lights[li as usize];
        match light.shaded() {
            None => light.le(n, w_out),
            Some((tri, s)) => {
                if !light.emits_toward(w_out) {
                    return Rgb::ZERO;
                }
                let b = barycentrics(tri, q);
                self.shaded_le(s, b, w_out, seen)
            }
        }
    }

    /// Sample a point of light `li` as seen from `x` ([`crate::lights::Light::sample_li`]),
    /// its radiance from the program at that point where one drives it.
    pub fn sample_light_li(&self, li: u32, x: Vec3, u: Vec2) -> Option<LightSample> {
        let light = &self.lights.lights[li as usize];
        let mut ls = light.sample_li(x, u)?;
        if let Some((tri, s)) = light.shaded() {
            ls.li = self.shaded_le(s, barycentrics(tri, ls.target), -ls.wi, None);
        }
        Some(ls)
    }

    /// Sample a ray leaving light `li` ([`crate::lights::Light::sample_le`]), its radiance
    /// from the program at the start point where one drives it.
    pub fn sample_light_le(&self, li: u32, u_pos: Vec2, u_dir: Vec2) -> Option<EmissionSample> {
        let light = &self.lights.lights[li as usize];
        let mut es = light.sample_le(u_pos, u_dir, self.center)?;
        if let Some((tri, s)) = light.shaded() {
            es.le = self.shaded_le(s, barycentrics(tri, es.p), es.dir, None);
        }
        Some(es)
    }

    /// The program's emission at barycentrics `b` of the triangle `s`, seen along `w_out`
    /// by the ray whose hit is `seen` (None: a sampled point).
    fn shaded_le(&self, s: ShadedRef, b: Vec2, w_out: Vec3, seen: Option<&HitRef>) -> Rgb {
        let Some(inst) = self.accel.instances.get(s.instance as usize) else {
            return Rgb::ZERO;
        };
        let mesh = &self.scene.meshes[inst.mesh];
        let hit = HitRef {
            instance: s.instance,
            prim: s.prim,
            b1: b.x,
            b2: b.y,
            dir: HitRef::encode_dir(-w_out),
            kind: seen.map_or(0, |h| h.kind),
            length: seen.map_or(0.0, |h| h.length),
            path: seen.map_or(HitRef::NONE.path, |h| h.path),
        };
        let sp = self.shade_point(uv_at(mesh, s.prim as usize, b.x, b.y), hit);
        let m = (s.material as usize).min(self.materials.len() - 1);
        self.materials[m].emission_at(&sp, &self.scene.textures)
    }

    /// Estimate the mean radiance of every emissive triangle with a program (its value at
    /// the centroid and a fixed Hammersley set, seen along its normal) and let the lights
    /// be chosen by it. Deterministic: fixed points, in light order.
    pub(super) fn estimate_shaded_emitters(&mut self) {
        let shaded = &self.lights.shaded;
        if shaded.is_empty() {
            return;
        }
        let k = (ESTIMATE_BUDGET / shaded.len()).clamp(1, ESTIMATE_POINTS);
        let mut est: Vec<(u32, Rgb, f32, u32)> = Vec::with_capacity(shaded.len());
        for &li in shaded {
            let light = &self.lights.lights[li as usize];
            let (Some((_, s)), crate::lights::Light::Triangle { n, area, .. }) =
                (light.shaded(), light)
            else {
                continue;
            };
            let mut sum = Rgb::ZERO;
            for j in 0..k {
                sum += self.shaded_le(s, estimate_point(j, k), *n, None);
            }
            est.push((li, sum / k as f32, *area, s.material));
        }
        // the floor: a share of the material's mean (of all emitters' without one)
        let mean = |e: &Rgb| (e.x + e.y + e.z) / 3.0;
        let mut by_mat: std::collections::BTreeMap<u32, (f64, f64)> = Default::default();
        let (mut all, mut all_area) = (0.0f64, 0.0f64);
        for (_, e, a, m) in &est {
            let w = by_mat.entry(*m).or_default();
            w.0 += (mean(e) * a) as f64;
            w.1 += *a as f64;
            all += (mean(e) * a) as f64;
            all_area += *a as f64;
        }
        let global = if all > 0.0 { all / all_area } else { 1.0 };
        let out: Vec<(u32, Rgb)> = est
            .iter()
            .map(|(li, e, _, m)| {
                let (s, a) = by_mat[m];
                let material_mean = if s > 0.0 { s / a } else { global };
                let floor = ESTIMATE_FLOOR * material_mean as f32;
                let e = if mean(e) < floor && floor > 0.0 {
                    Rgb::splat(floor)
                } else {
                    *e
                };
                (*li, e)
            })
            .collect();
        self.lights.set_estimates(&out);
    }
}

/// Point `j` of `k` of the estimate, as barycentrics: the centroid, then a Hammersley set
/// warped onto the triangle.
fn estimate_point(j: usize, k: usize) -> Vec2 {
    if j == 0 {
        return Vec2::splat(1.0 / 3.0);
    }
    let u = Vec2::new(
        (j as f32 - 0.5) / (k - 1).max(1) as f32,
        (j as u32).reverse_bits() as f32 * (1.0 / 4_294_967_296.0),
    );
    warp::uniform_triangle(u)
}

/// Barycentrics (b1, b2) of `q` in the triangle `p` (clamped into it).
fn barycentrics(p: &[Vec3; 3], q: Vec3) -> Vec2 {
    let (e1, e2, d) = (p[1] - p[0], p[2] - p[0], q - p[0]);
    let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let (d1, d2) = (d.dot(e1), d.dot(e2));
    let det = d11 * d22 - d12 * d12;
    if !(det > 0.0) {
        return Vec2::splat(1.0 / 3.0);
    }
    let b1 = ((d22 * d1 - d12 * d2) / det).max(0.0);
    let b2 = ((d11 * d2 - d12 * d1) / det).max(0.0);
    let s = b1 + b2;
    if s > 1.0 {
        Vec2::new(b1 / s, b2 / s)
    } else {
        Vec2::new(b1, b2)
    }
}
