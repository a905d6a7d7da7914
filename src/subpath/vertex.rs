//! Path vertices and the densities between them.

use crate::Rgb;
use crate::bsdf::Lobe;
use crate::bsdf::{Bsdf, Frame, Transport};
use crate::lpe::Symbol;
use crate::transport::shading_correction;
use crate::world::{HitRef, Interaction, RenderScene};
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VertexKind {
    /// A point on the lens.
    Camera,
    /// The first vertex of a light subpath (or a light point sampled for s = 1).
    Light,
    /// A scattering (or emitting) surface point.
    Surface,
    /// A camera ray that escaped to the environment (a vertex at infinity).
    Environment,
}

#[derive(Clone, Copy, Debug)]
pub struct Vertex {
    pub kind: VertexKind,
    pub p: Vec3,
    /// Geometric normal (zero when not on a surface).
    pub ng: Vec3,
    /// Shading normal (zero when not on a surface).
    pub ns: Vec3,
    pub material: Option<u32>,
    /// The light this vertex lies on (light vertices; emissive surfaces).
    pub light: Option<u32>,
    /// Unit direction toward the previous vertex of its subpath.
    pub wo: Vec3,
    /// Throughput of the subpath up to this vertex. For a light vertex it is
    /// 1 / (light choice · position density): emission enters through `f`.
    pub beta: Rgb,
    /// Density of sampling this vertex from the previous one (area measure;
    /// solid angle for vertices at infinity).
    pub pdf_fwd: f32,
    /// Density of sampling it from the next one, in the same measure.
    pub pdf_rev: f32,
    /// Sampled by a delta BSDF lobe (or a delta camera direction): cannot be connected.
    pub delta: bool,
    /// Texture coordinate (for textured BSDFs).
    pub uv: Vec2,
    /// The triangle and barycentrics (for node programs).
    pub hit: HitRef,
    /// Bound on the floating-point error of `p` (for ray offsets).
    pub err: f32,
    /// How the subpath went on from here: the lobe sample `uc` its direction was drawn
    /// with and whether it crossed the surface ([`Vertex::scatter_symbol`]: light passes
    /// classify the vertex by it; kept raw so walks without passes pay nothing).
    pub scatter: Option<(f32, bool)>,
}

impl Vertex {
    pub fn camera(p: Vec3, delta_direction: bool) -> Vertex {
        Vertex {
            kind: VertexKind::Camera,
            p,
            ng: Vec3::ZERO,
            ns: Vec3::ZERO,
            material: None,
            light: None,
            wo: Vec3::ZERO,
            beta: Rgb::ONE,
            pdf_fwd: 0.0,
            pdf_rev: 0.0,
            delta: delta_direction,
            uv: Vec2::ZERO,
            hit: HitRef::NONE,
            err: 0.0,
            scatter: None,
        }
    }

    pub fn light(light: u32, p: Vec3, n: Vec3, beta: Rgb, pdf_fwd: f32) -> Vertex {
        Vertex {
            kind: VertexKind::Light,
            p,
            ng: n,
            ns: n,
            material: None,
            light: Some(light),
            wo: Vec3::ZERO,
            beta,
            pdf_fwd,
            pdf_rev: 0.0,
            delta: false,
            uv: Vec2::ZERO,
            hit: HitRef::NONE,
            err: 0.0,
            scatter: None,
        }
    }

    /// A scattering vertex at hit `si`, seen from the unit world direction `wo` (toward the
    /// previous vertex), with throughput `beta` (densities unset).
    pub fn surface(si: &Interaction, wo: Vec3, beta: Rgb) -> Vertex {
        Vertex {
            kind: VertexKind::Surface,
            p: si.p,
            ng: si.ng,
            ns: si.ns,
            material: si.material,
            light: si.light,
            wo,
            beta,
            pdf_fwd: 0.0,
            pdf_rev: 0.0,
            delta: false,
            uv: si.uv,
            hit: si.hit,
            err: si.err,
            scatter: None,
        }
    }

    /// A light-subpath surface vertex as radiance leaving it toward `view` (unit) sees it:
    /// a view-dependent shading normal (a normal map / bump kept valid for its viewer,
    /// [`RenderScene::program_normal`]) and what view-dependent nodes read (the hit's ray
    /// direction) taken for that view rather than for the light's ray that reached it. The
    /// same vertex otherwise (itself where its material has neither).
    /// (Borrowed, without a copy, where neither changes.)
    pub fn seen_from(&self, scene: &RenderScene, view: Vec3) -> std::borrow::Cow<'_, Vertex> {
        use std::borrow::Cow;
        let Some(m) = self.material.filter(|_| self.kind == VertexKind::Surface) else {
            return Cow::Borrowed(self);
        };
        let mat = &scene.materials[m as usize];
        let reads_normal = mat
            .program
            .as_ref()
            .is_some_and(|p| p.program.has(crate::shader::Slot::Normal));
        if self.hit.dir == 0 && !reads_normal {
            return Cow::Borrowed(self);
        }
        let mut v = *self;
        if self.hit.dir != 0 {
            v.hit.dir = HitRef::encode_dir(-view);
        }
        if let Some(ns) = scene.program_normal(mat, (v.uv, v.hit, v.p), v.ng, view) {
            v.ns = ns;
        }
        Cow::Owned(v)
    }

    pub fn is_on_surface(&self) -> bool {
        self.ng != Vec3::ZERO && !self.is_infinite_any()
    }

    fn is_infinite_any(&self) -> bool {
        self.kind == VertexKind::Environment
    }

    /// The light-path symbol of the scattering its subpath continued with (None if it did
    /// not continue from here).
    pub fn scatter_symbol(&self, scene: &RenderScene) -> Option<Symbol> {
        let (uc, crossed) = self.scatter?;
        let lobe = match self.material {
            Some(m) => {
                let wo = Frame::from_normal(self.ns).to_local(self.wo);
                scene
                    .bsdf_ref_at(m, self.uv, self.hit)
                    .sampled_lobe(wo, uc, self.delta)
            }
            None => Lobe::Diffuse,
        };
        Some(Symbol::scatter(lobe, crossed))
    }

    /// A vertex at infinity: the escaped camera ray, or a light vertex of the environment.
    pub fn is_infinite(&self, scene: &RenderScene) -> bool {
        match self.kind {
            VertexKind::Environment => true,
            VertexKind::Light => self
                .light
                .is_some_and(|l| scene.lights.lights[l as usize].is_infinite()),
            _ => false,
        }
    }

    /// Whether this vertex emits (s = 0 strategies end on it).
    pub fn is_emitter(&self, scene: &RenderScene) -> bool {
        match self.kind {
            VertexKind::Environment => !scene.lights.infinite.is_empty(),
            VertexKind::Light => true,
            VertexKind::Surface => self.light.is_some(),
            VertexKind::Camera => false,
        }
    }

    pub fn is_delta_light(&self, scene: &RenderScene) -> bool {
        self.kind == VertexKind::Light
            && self
                .light
                .is_some_and(|l| scene.lights.lights[l as usize].is_delta())
    }

    /// Can a deterministic connection end here?
    pub fn connectible(&self, scene: &RenderScene) -> bool {
        match self.kind {
            VertexKind::Camera => !scene.camera.is_delta_direction(),
            VertexKind::Light => true,
            VertexKind::Environment => false,
            VertexKind::Surface => self
                .material
                .is_some_and(|m| scene.materials[m as usize].bsdf.has_smooth()), // textures do not change lobes
        }
    }

    /// Radiance emitted from this vertex toward `toward` (s = 0 strategies).
    pub fn le(&self, scene: &RenderScene, toward: &Vertex) -> Rgb {
        let lights = &scene.lights;
        match self.kind {
            // every light at infinity seen along this direction
            VertexKind::Environment => lights
                .infinite
                .iter()
                .map(|&e| lights.lights[e as usize].le(Vec3::ZERO, self.wo))
                .sum(),
            VertexKind::Surface | VertexKind::Light => match self.light {
                Some(l) => {
                    let w = (toward.p - self.p).normalize_or_zero();
                    // a camera subpath's hit: the ray that found it (Light Path)
                    let seen = (self.kind == VertexKind::Surface).then_some(&self.hit);
                    scene.light_le(l, self.p, self.ng, w, seen)
                }
                None => Rgb::ZERO,
            },
            VertexKind::Camera => Rgb::ZERO,
        }
    }

    /// Scattering toward `next`: the BSDF at a surface (times the shading-normal
    /// correction in importance mode), the emitted radiance at a light vertex.
    pub fn f(&self, scene: &RenderScene, next: &Vertex, importance: bool) -> Rgb {
        match (self.kind, self.material) {
            (VertexKind::Surface, Some(m)) => {
                let hit = self.hit_toward(scene, next);
                self.f_with(scene, &scene.bsdf_ref_at(m, self.uv, hit), next, importance)
            }
            (VertexKind::Surface, None) => Rgb::ZERO,
            _ => self.f_with(
                scene,
                &Bsdf::Lambert { albedo: Rgb::ZERO },
                next,
                importance,
            ),
        }
    }

    /// The hit a surface vertex shades with toward `next`: joined to the camera (lt,
    /// bdpt's t = 1) the point as the camera sees it, else the ray that found it.
    fn hit_toward(&self, scene: &RenderScene, next: &Vertex) -> HitRef {
        if next.kind == VertexKind::Camera {
            self.seen_by(scene, next)
        } else {
            self.hit
        }
    }

    /// This vertex's hit as the camera vertex `eye` sees it (lt, bdpt's t = 1): a camera
    /// ray, depths 0, through the transparent surfaces between them (counted as the
    /// join's shadow ray decides them, [`super::connect::visible`]).
    /// (Unchanged at a surface whose material reads no ray.)
    fn seen_by(&self, scene: &RenderScene, eye: &Vertex) -> HitRef {
        if self.kind == VertexKind::Surface && self.hit.dir == 0 {
            return self.hit;
        }
        let mut h = self.hit.seen_from(eye.p, self.p);
        let o = super::connect::spawn_toward(self, eye.p);
        let target = super::connect::spawn_toward(eye, self.p);
        h.path.transparent = scene.passes_between(o, target);
        h
    }

    /// [`Vertex::f`] with the surface's BSDF given (`bsdf` is ignored at a light vertex):
    /// for callers that keep it (virtual point lights evaluate theirs many times).
    pub fn f_with(&self, scene: &RenderScene, bsdf: &Bsdf, next: &Vertex, importance: bool) -> Rgb {
        match self.kind {
            VertexKind::Surface => {
                let w = self.direction_to(scene, next);
                let Some((wo, wi)) = self.local_pair(w) else {
                    return Rgb::ZERO;
                };
                let mut f = bsdf.eval_mode(wo, wi, transport_of(importance));
                if importance {
                    f *= shading_correction(self.ng, self.ns, self.wo, w);
                }
                f
            }
            _ => self.f_pdf_with(scene, bsdf, next, importance).0,
        }
    }

    /// `wo` and the world direction `w` in the local shading frame; None where geometric
    /// and shading normals disagree on either side.
    #[inline]
    fn local_pair(&self, w: Vec3) -> Option<(Vec3, Vec3)> {
        let frame = Frame::from_normal(self.ns);
        let (wo, wi) = (frame.to_local(self.wo), frame.to_local(w));
        if self.wo.dot(self.ng) * wo.z <= 0.0 || w.dot(self.ng) * wi.z <= 0.0 {
            None
        } else {
            Some((wo, wi))
        }
    }

    /// [`Vertex::f`] and, at a surface, the solid-angle densities of the BSDF between the
    /// direction the vertex was reached from (`wo`) and `next` (one BSDF pass,
    /// [`Bsdf::eval_pdf`]): what the MIS weight of a connection through this vertex reads.
    pub fn f_pdf(
        &self,
        scene: &RenderScene,
        next: &Vertex,
        importance: bool,
    ) -> (Rgb, Option<EndPdf>) {
        match (self.kind, self.material) {
            (VertexKind::Surface, Some(m)) => {
                let hit = self.hit_toward(scene, next);
                self.f_pdf_with(scene, &scene.bsdf_ref_at(m, self.uv, hit), next, importance)
            }
            _ => (self.f(scene, next, importance), None),
        }
    }

    /// [`Vertex::f_pdf`] with the surface's BSDF given.
    pub fn f_pdf_with(
        &self,
        scene: &RenderScene,
        bsdf: &Bsdf,
        next: &Vertex,
        importance: bool,
    ) -> (Rgb, Option<EndPdf>) {
        let w = self.direction_to(scene, next);
        match self.kind {
            VertexKind::Surface => {
                let Some((wo, wi)) = self.local_pair(w) else {
                    return (Rgb::ZERO, None);
                };
                let (mut f, fwd, rev) = bsdf.eval_pdf(wo, wi, transport_of(importance));
                if importance {
                    f *= shading_correction(self.ng, self.ns, self.wo, w);
                }
                (f, Some(EndPdf { fwd, rev }))
            }
            VertexKind::Light => match self.light {
                Some(l) => {
                    // joined to the camera (lt's t = 1): the light as the camera sees it
                    let seen = (next.kind == VertexKind::Camera).then(|| self.seen_by(scene, next));
                    (scene.light_le(l, self.p, self.ng, w, seen.as_ref()), None)
                }
                None => (Rgb::ZERO, None),
            },
            _ => (Rgb::ZERO, None),
        }
    }

    /// Unit direction from this vertex to `next` (for vertices at infinity: their direction).
    pub fn direction_to(&self, scene: &RenderScene, next: &Vertex) -> Vec3 {
        if next.kind == VertexKind::Environment {
            return -next.wo;
        }
        if self.kind == VertexKind::Environment {
            return self.wo; // light from the environment travels toward the scene
        }
        if self.is_infinite(scene) {
            return self.ng; // an environment light vertex: ng holds the ray direction
        }
        (next.p - self.p).normalize_or_zero()
    }

    /// |cos| of the connection direction `w` at this vertex (1 if not on a surface).
    pub fn abs_cos(&self, w: Vec3) -> f32 {
        if self.is_on_surface() {
            self.ns.dot(w).abs()
        } else {
            1.0
        }
    }

    /// Solid-angle density `pdf` of leaving toward `next`, as a density of `next`
    /// (area measure; unchanged for vertices at infinity).
    pub fn convert_density(&self, scene: &RenderScene, pdf: f32, next: &Vertex) -> f32 {
        if next.is_infinite(scene) {
            return pdf;
        }
        let w = next.p - self.p;
        let d2 = w.length_squared();
        if d2 <= 0.0 {
            return 0.0;
        }
        let mut out = pdf / d2;
        if next.is_on_surface() {
            out *= next.ng.dot(w / d2.sqrt()).abs();
        }
        out
    }

    /// Density (in `next`'s measure) of sampling `next` from this vertex,
    /// reached from `prev`.
    pub fn pdf(&self, scene: &RenderScene, prev: Option<&Vertex>, next: &Vertex) -> f32 {
        match self.kind {
            VertexKind::Light => self.pdf_light(scene, next),
            VertexKind::Camera => {
                let w = self.direction_to(scene, next);
                let (_, pdf_dir) = scene.camera.pdf_we(self.p, w);
                self.convert_density(scene, pdf_dir, next)
            }
            VertexKind::Surface => {
                let Some(prev) = prev else { return 0.0 };
                let Some(m) = self.material else { return 0.0 };
                let frame = Frame::from_normal(self.ns);
                let wo = frame.to_local(self.direction_to(scene, prev));
                let wi = frame.to_local(self.direction_to(scene, next));
                let pdf = scene.bsdf_ref_at(m, self.uv, self.hit).pdf(wo, wi);
                self.convert_density(scene, pdf, next)
            }
            VertexKind::Environment => 0.0,
        }
    }

    /// Density of `next` when this vertex (on a light) emits toward it.
    pub fn pdf_light(&self, scene: &RenderScene, next: &Vertex) -> f32 {
        let Some(l) = self.light else { return 0.0 };
        let light = &scene.lights.lights[l as usize];
        let w = self.direction_to(scene, next);
        let mut pdf = if self.is_infinite(scene) {
            light.pdf_le(self.ng, w).0 // planar density on the scene-bounding disk
        } else {
            let (_, pdf_dir) = light.pdf_le(self.ng, w);
            let d2 = (next.p - self.p).length_squared();
            if d2 <= 0.0 {
                return 0.0;
            }
            pdf_dir / d2
        };
        if next.is_on_surface() {
            pdf *= next.ng.dot(w).abs();
        }
        pdf
    }

    /// Density of this vertex as the origin of a light subpath continued
    /// toward `next`: light choice × position density (for the environment,
    /// choice × direction density).
    pub fn pdf_light_origin(&self, scene: &RenderScene, next: &Vertex) -> f32 {
        let lights = &scene.lights;
        if self.kind == VertexKind::Environment {
            // summed over the lights at infinity that could have emitted it
            return lights
                .infinite
                .iter()
                .map(|&e| lights.pmf(e) * lights.lights[e as usize].pdf_le(Vec3::ZERO, self.wo).1)
                .sum();
        }
        let Some(l) = self.light else { return 0.0 };
        let light = &lights.lights[l as usize];
        if self.is_infinite(scene) {
            return lights.pmf(l) * light.pdf_le(Vec3::ZERO, self.ng).1;
        }
        let w = self.direction_to(scene, next);
        lights.pmf(l) * light.pdf_le(self.ng, w).0
    }
}

/// The transport a vertex's BSDF evaluates in (light subpaths: importance).
#[inline]
fn transport_of(importance: bool) -> Transport {
    if importance {
        Transport::Importance
    } else {
        Transport::Radiance
    }
}

/// The BSDF's solid-angle densities at a connection's surface vertex, from the evaluation
/// that gave the connection's value: `fwd` of scattering from the direction the vertex
/// was reached from toward the other end, `rev` the reverse (toward its predecessor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndPdf {
    pub fwd: f32,
    pub rev: f32,
}
