//! The render-space world: what every method traces against. Built once per render from
//! the user's [`Scene`]: BVHs, instances shifted so the camera is at the
//! origin, lights, camera, and the hit-point reconstruction.

use crate::bsdf::Bsdf;
use crate::camera::Camera;
use crate::geometry::HIT_ERROR;
use crate::geometry::accel::{Accel, RenderInstance};
use crate::lights::LightSet;
use crate::scene::material::ROUGHNESS_LEVELS;
use crate::scene::{FilmDesc, Material, ObjectVisibility, RayKind, Scene};
use glam::{Vec2, Vec3, Vec3A};
use std::borrow::Cow;

mod catcher;
mod emitter;
mod hit_attributes;
mod interaction;
mod passes;
pub use interaction::{HitRef, Interaction};

pub struct RenderScene<'a> {
    pub scene: &'a Scene,
    pub accel: Accel,
    pub lights: LightSet,
    pub camera: Camera,
    pub materials: Vec<Material>,
    /// Bounding sphere of the geometry in render space.
    pub center: Vec3,
    pub radius: f32,
    pub degenerate_triangles: usize,
    pub bad_normals: usize,
    /// Some material is a cut-out (alpha < 1 or an alpha texture): rays test coverage.
    pub cutout: bool,
    /// Per instance: which rays see it, holdout.
    visibility: Vec<ObjectVisibility>,
    /// Some instance is invisible to some ray kind: rays test the masks.
    masked: bool,
    /// Only shadow-catcher instances exist for every ray (the shadow catcher's second view).
    catcher_only: bool,
    /// The per-mesh BVHs a render session gave [`Self::build_with`] (a second view reuses them).
    kept_blas: Option<Vec<std::sync::Arc<crate::geometry::blas::Blas>>>,
    /// Transparent film, pixel filter.
    pub film: FilmDesc,
    /// Per mesh: the local bounding box's minimum and 1 / extent (generated coordinates).
    mesh_bounds: Vec<(Vec3, Vec3)>,
    /// Distinguishes render scenes in the per-thread memo of node-program BSDFs.
    id: u64,
    /// Some material reads Light Path's depths and some is a cut-out: rays count the
    /// transparent surfaces they pass ([`passes`]).
    counts_passes: bool,
}

/// Each thread's last node-program BSDF: (scene id, material, hit) → BSDF. The first hit
/// asks for it twice (AOV albedo, scattering), path vertices several times (connections,
/// densities); the value is a function of its key, so the memo changes no result.
type ProgramMemo = Option<(u64, u32, HitRef, Bsdf)>;
thread_local! {
    static PROGRAM_MEMO: std::cell::RefCell<ProgramMemo> = const { std::cell::RefCell::new(None) };
}
static SCENE_IDS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl<'a> RenderScene<'a> {
    pub fn build(scene: &'a Scene, width: u32, height: u32) -> RenderScene<'a> {
        Self::build_with(scene, width, height, None)
    }

    /// [`Self::build`]; with `blas` (one per mesh of `scene`, kept by a render session)
    /// every instance goes through the two-level structure over those BVHs and only the
    /// instance-level BVH is built.
    pub fn build_with(
        scene: &'a Scene,
        width: u32,
        height: u32,
        blas: Option<&[std::sync::Arc<crate::geometry::blas::Blas>]>,
    ) -> RenderScene<'a> {
        let check = crate::budget::NoCheck;
        match Self::build_checked(scene, width, height, blas, &check) {
            Ok(rs) => rs,
            Err(e) => unreachable!("an unchecked build does not fail: {e}"),
        }
    }

    /// [`Self::build_with`], the BVH build asking `check` (the render's deadline and
    /// cancel flag, [`crate::budget::build`]).
    pub fn build_checked(
        scene: &'a Scene,
        width: u32,
        height: u32,
        blas: Option<&[std::sync::Arc<crate::geometry::blas::Blas>]>,
        check: &dyn crate::budget::BuildCheck,
    ) -> crate::Result<RenderScene<'a>> {
        let cam_desc = scene.camera.clone().unwrap_or_default();
        let camera = Camera::new(&cam_desc, width, height);
        let origin = camera.origin;
        let instances: Vec<RenderInstance> = scene
            .instances
            .iter()
            .map(|i| RenderInstance::new(i.mesh, i.transform, origin))
            .collect();
        let accel = match blas {
            Some(b) => Accel::two_level(b, instances),
            None => Accel::new_checked(&scene.meshes, instances, check)?,
        };
        let degenerate_triangles = accel.degenerate;
        let (center, radius) = if accel.bounds.valid() {
            let c = Vec3::from(accel.bounds.center());
            (c, (Vec3::from(accel.bounds.diagonal()) * 0.5).length())
        } else {
            (Vec3::ZERO, 1.0)
        };
        check.between("the BVH")?;
        if let Some(t) = scene.environment.as_ref().and_then(|e| e.texture) {
            // a huge environment map's sampling table takes seconds (16384x8192: 8 s here)
            let tex = &scene.textures[t];
            let (w, h) = (tex.width, tex.height);
            let what = format!("the environment map's sampling table ({w}x{h} texels)");
            let probe = || crate::lights::envmap::EnvMap::probe_secs(tex);
            check.before_build(&what, w * h, &probe)?;
        }
        let lights = LightSet::build(scene, &accel.instances, origin, radius + center.length());
        let mut materials = scene.materials.clone();
        if materials.is_empty() {
            materials.push(Material::default_diffuse());
        }
        let cutout = materials.iter().any(|m| m.is_cutout());
        let counts_passes = cutout && materials.iter().any(reads_path);
        let visibility: Vec<ObjectVisibility> =
            scene.instances.iter().map(|i| i.visibility).collect();
        let masked = visibility.iter().any(|v| !v.rays.is_all());
        let mesh_bounds = if materials
            .iter()
            .any(|m| m.program.is_some() || m.closure.is_some())
        {
            scene.meshes.iter().map(generated_bounds).collect()
        } else {
            Vec::new()
        };
        let mut rs = RenderScene {
            counts_passes,
            mesh_bounds,
            id: SCENE_IDS.fetch_add(1, std::sync::atomic::Ordering::Relaxed),
            visibility,
            masked,
            catcher_only: false,
            kept_blas: blas.map(|b| b.to_vec()),
            film: scene.film,
            scene,
            accel,
            lights,
            camera,
            materials,
            center,
            radius,
            degenerate_triangles,
            bad_normals: 0,
            cutout,
        };
        rs.estimate_shaded_emitters();
        Ok(rs)
    }

    /// Closest surface along o + t·d, t in (0, tmax), that a ray of `kind` sees (objects
    /// and lights invisible to it are passed through); `d` is unit length.
    pub fn intersect(&self, o: Vec3, d: Vec3, tmax: f32, kind: RayKind) -> Option<Interaction> {
        if self.counts_passes {
            return self.intersect_counting(o, d, tmax, kind);
        }
        self.intersect_after(o, d, tmax, kind, None)
    }

    /// [`Self::intersect`] with the closest mesh hit found (`passed`: the transparent
    /// surfaces the ray went through, and the distance of the last, when counted).
    #[inline(always)]
    fn intersect_after(
        &self,
        o: Vec3,
        d: Vec3,
        tmax: f32,
        kind: RayKind,
        passed: Option<(Option<crate::geometry::Hit>, u8, f32)>,
    ) -> Option<Interaction> {
        let (mesh_hit, n_passed, t_passed) = match passed {
            Some(p) => p,
            None => (self.closest_mesh_hit(o, d, tmax, kind), 0, 0.0),
        };
        let tm = mesh_hit.map_or(tmax, |h| h.t);
        if self.lights.has_analytic()
            && let Some((li, t, n)) = self.lights.intersect(o, d, tm, kind)
        {
            return Some(Interaction {
                p: o + d * t,
                t,
                ng: n,
                ns: n,
                uv: Vec2::ZERO,
                material: None,
                light: Some(li),
                err: HIT_ERROR * ((o + d * t).abs().max_element() + o.abs().max_element() + t),
                holdout: false,
                hit: HitRef::NONE,
            });
        }
        let h = mesh_hit?;
        let inst = &self.accel.instances[h.instance as usize];
        let mesh = &self.scene.meshes[inst.mesh];
        let t = h.prim as usize;
        let idx = mesh.indices[t];
        let [a, b, c] = idx.map(|i| mesh.positions[i as usize]);
        let b0 = 1.0 - h.b1 - h.b2;
        let local = a * b0 + b * h.b1 + c * h.b2;
        let p = inst.to_render.transform_point3(local);
        let ng =
            Vec3::from(inst.normal_matrix * Vec3A::from((b - a).cross(c - a))).normalize_or_zero();
        let ng = if ng == Vec3::ZERO { -d } else { ng };
        let ns = match mesh.normals.corners(t, idx) {
            Some([na, nb, nc]) => {
                let n =
                    Vec3::from(inst.normal_matrix * Vec3A::from(na * b0 + nb * h.b1 + nc * h.b2));
                let n = n.normalize_or_zero();
                if n.is_finite() && n != Vec3::ZERO {
                    if n.dot(ng) < 0.0 { -n } else { n }
                } else {
                    ng
                }
            }
            None => ng,
        };
        let uv = uv_at(mesh, t, h.b1, h.b2);
        let material = mesh.material(t).min(self.materials.len() as u32 - 1);
        let mat = &self.materials[material as usize];
        // the ray's direction and kind only for materials whose shading reads them (node
        // programs, driven mixes): the encoding is not free and plain scenes never decode it
        let (dir, kind_code) = if reads_hit(mat) {
            (HitRef::encode_dir(d), HitRef::encode_kind(kind))
        } else {
            (0, 0)
        };
        let hit = HitRef {
            instance: h.instance,
            prim: h.prim,
            b1: h.b1,
            b2: h.b2,
            dir,
            kind: kind_code,
            // the length from the last transparent surface passed, as Cycles' ray restarts
            length: h.t - t_passed,
            path: crate::shader::nodes::view::PathDepth {
                transparent: n_passed,
                ..Default::default()
            },
        };
        // a node program's normal map / bump, kept valid for this view
        let ns = self.program_normal(mat, (uv, hit, p), ng, -d).unwrap_or(ns);
        // holdout acts on camera rays only; other rays see the object as it is
        let holdout = kind == RayKind::Camera && self.visibility[h.instance as usize].holdout;
        Some(Interaction {
            p,
            t: h.t,
            ng,
            ns,
            uv,
            material: Some(material),
            light: if holdout {
                None
            } else {
                self.lights.triangle_light(h.instance, h.prim)
            },
            holdout,
            hit,
            err: HIT_ERROR
                * ((a.abs() + b.abs() + c.abs()).max_element() * inst.scale
                    + inst.shift
                    + p.abs().max_element()),
        })
    }

    /// The closest mesh hit a ray of `kind` sees (cut-outs and visibility masks applied).
    #[inline]
    fn closest_mesh_hit(
        &self,
        o: Vec3,
        d: Vec3,
        tmax: f32,
        kind: RayKind,
    ) -> Option<crate::geometry::Hit> {
        if self.cutout || self.masked {
            self.accel.intersect_filtered(o, d, tmax, |i, p, b1, b2| {
                self.sees(i, kind) && self.stops(o, d, kind, i, p, b1, b2)
            })
        } else {
            self.accel.intersect(o, d, tmax)
        }
    }

    /// Is the segment from `o` to `target` blocked (the target's own light excluded)?
    /// A light that casts no shadow is never blocked.
    pub fn occluded_to(&self, o: Vec3, target: Vec3, light: Option<u32>) -> bool {
        if !self.casts_shadow(light) {
            return false;
        }
        let d = target - o;
        if self.mesh_blocks(o, d, 1.0) {
            return true;
        }
        self.analytic_blocks(o, d, 1.0, light)
    }

    /// Is the ray o + t·d, t in (0, tmax), blocked?
    pub fn occluded_dir(&self, o: Vec3, d: Vec3, tmax: f32, light: Option<u32>) -> bool {
        self.casts_shadow(light)
            && (self.mesh_blocks(o, d, tmax) || self.analytic_blocks(o, d, tmax, light))
    }

    #[inline]
    fn casts_shadow(&self, light: Option<u32>) -> bool {
        light.is_none_or(|l| self.lights.options[l as usize].cast_shadow)
    }

    /// Does instance `i` stop a ray of `kind`?
    #[inline]
    fn sees(&self, i: u32, kind: RayKind) -> bool {
        let v = &self.visibility[i as usize];
        v.rays.sees(kind) && (!self.catcher_only || v.shadow_catcher)
    }

    fn mesh_blocks(&self, o: Vec3, d: Vec3, tmax: f32) -> bool {
        if self.cutout || self.masked {
            self.accel.occluded_filtered(o, d, tmax, |i, p, b1, b2| {
                self.sees(i, RayKind::Shadow) && self.stops(o, d, RayKind::Shadow, i, p, b1, b2)
            })
        } else {
            self.accel.occluded(o, d, tmax)
        }
    }

    /// Coverage of triangle `prim` of instance `instance` at barycentrics (b1, b2): the
    /// material's alpha times its alpha texture (1 for opaque and emissive materials).
    /// `d`, `kind`: the ray asking (view-dependent and Light Path nodes read them).
    pub fn coverage(
        &self,
        d: Vec3,
        kind: RayKind,
        instance: u32,
        prim: u32,
        b1: f32,
        b2: f32,
    ) -> f32 {
        let mesh = &self.scene.meshes[self.accel.instances[instance as usize].mesh];
        let t = prim as usize;
        let m = &self.materials[(mesh.material(t) as usize).min(self.materials.len() - 1)];
        if !m.is_cutout() {
            return 1.0;
        }
        let dynamic_mix = m.closure.as_ref().filter(|c| c.is_dynamic());
        if m.program.is_some() || dynamic_mix.is_some() {
            let hit = HitRef {
                instance,
                prim,
                b1,
                b2,
                dir: HitRef::encode_dir(d),
                kind: HitRef::encode_kind(kind),
                ..HitRef::NONE
            };
            let sp = self.shade_point(uv_at(mesh, t, b1, b2), hit);
            if let Some(c) = dynamic_mix {
                return c.coverage_at(&sp, &self.scene.textures);
            }
            if let Some(p) = &m.program {
                return (m.alpha * p.alpha(&sp, &self.scene.textures)).clamp(0.0, 1.0);
            }
        }
        let tex = m
            .alpha_texture
            .and_then(|id| self.scene.textures.get(id))
            .map_or(1.0, |tx| tx.eval_alpha(uv_at(mesh, t, b1, b2)));
        (m.alpha * tex).clamp(0.0, 1.0)
    }

    /// Does the ray (o, d) stop at this hit? Stochastic cut-out: it passes with probability
    /// 1 − coverage, decided by a hash of the ray and the triangle — the same ray always
    /// decides the same way (closest-hit and shadow queries agree; no thread dependence).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn stops(
        &self,
        o: Vec3,
        d: Vec3,
        kind: RayKind,
        instance: u32,
        prim: u32,
        b1: f32,
        b2: f32,
    ) -> bool {
        let c = self.coverage(d, kind, instance, prim, b1, b2);
        if c >= 1.0 {
            return true;
        }
        if c <= 0.0 {
            return false;
        }
        cutout_random(o, d, instance, prim) < c
    }

    fn analytic_blocks(&self, o: Vec3, d: Vec3, tmax: f32, light: Option<u32>) -> bool {
        self.lights.has_analytic()
            && self
                .lights
                .intersect(o, d, tmax * (1.0 - 1e-4), RayKind::Shadow)
                .is_some_and(|(l, _, _)| Some(l) != light)
    }

    /// The shading normal material `mat`'s node program gives at a hit (`at`: its texture
    /// coordinate, mesh point and position), kept valid for the unit direction `view`
    /// toward the viewer (a normal map / bump bent back toward `ng` where needed, on `ng`'s
    /// side); None when no program drives the normal. The view is the direction radiance
    /// leaves along: the ray's origin for a camera path, the next vertex for a light path.
    pub fn program_normal(
        &self,
        mat: &Material,
        (uv, hit, p): (Vec2, HitRef, Vec3),
        ng: Vec3,
        view: Vec3,
    ) -> Option<Vec3> {
        // (the hit's shade point only for a program that drives the normal)
        let prog = mat.program.as_ref()?;
        if !prog.program.has(crate::shader::Slot::Normal) {
            return None;
        }
        let n = prog.normal(&self.bump_point(uv, hit, p), &self.scene.textures)?;
        let n = crate::shader::valid_normal(ng, view, n, prog.validity());
        Some(if n.dot(ng) < 0.0 { -n } else { n })
    }

    /// The BSDF at a hit (with its textures applied).
    pub fn bsdf(&self, si: &Interaction) -> Option<Bsdf> {
        if si.holdout {
            return None;
        }
        si.material.map(|m| self.bsdf_at(m, si.uv, si.hit))
    }

    /// [`Self::bsdf`] borrowed from the material when no texture changes it
    /// (the same value without copying a Principled lobe set per bounce).
    #[inline]
    pub fn bsdf_ref(&self, si: &Interaction) -> Option<Cow<'_, Bsdf>> {
        if si.holdout {
            return None;
        }
        Some(self.bsdf_ref_at(si.material?, si.uv, si.hit))
    }

    /// [`Self::bsdf_at`] borrowed from the material when no texture or program changes it.
    #[inline]
    pub fn bsdf_ref_at(&self, m: u32, uv: Vec2, hit: HitRef) -> Cow<'_, Bsdf> {
        let mat = &self.materials[m as usize];
        if mat.is_static() {
            Cow::Borrowed(&mat.bsdf)
        } else {
            Cow::Owned(self.bsdf_at(m, uv, hit))
        }
    }

    /// Material `m`'s BSDF at texture coordinate `uv` of the point `hit` (which node
    /// programs read; static materials use neither).
    #[inline]
    pub fn bsdf_at(&self, m: u32, uv: Vec2, hit: HitRef) -> Bsdf {
        let mat = &self.materials[m as usize];
        if reads_hit(mat) {
            // one thread-local access for the look-up and the store (each costs a
            // __tls_get_addr in the Python extension)
            return PROGRAM_MEMO.with(|cell| {
                let Ok(mut memo) = cell.try_borrow_mut() else {
                    return self.material_bsdf(mat, uv, &self.shade_point(uv, hit));
                };
                if let Some((id, mm, h, b)) = memo.as_ref()
                    && *id == self.id
                    && *mm == m
                    && *h == hit
                    && hit != HitRef::NONE
                {
                    return b.clone();
                }
                let b = self.material_bsdf(mat, uv, &self.shade_point(uv, hit));
                *memo = Some((self.id, m, hit, b.clone()));
                b
            });
        }
        self.material_bsdf(mat, uv, &crate::shader::ShadePoint::default())
    }

    /// Material `mat`'s BSDF at a hit (`sp`: what its programs read there; unread by static
    /// materials).
    fn material_bsdf(
        &self,
        mat: &crate::scene::Material,
        uv: Vec2,
        sp: &crate::shader::ShadePoint,
    ) -> Bsdf {
        if let Some(c) = &mat.closure {
            if !c.is_dynamic() {
                return mat.bsdf.clone();
            }
            return c.bsdf_at(sp, &self.scene.textures, &|child| {
                self.material_bsdf(child, uv, sp)
            });
        }
        if let Some(p) = &mat.program {
            return p.bsdf(&mat.bsdf, sp, &self.scene.textures);
        }
        let bsdf = match &mat.roughness_texture {
            Some((t, levels)) => match self.scene.textures.get(*t) {
                Some(t) => {
                    let r = t.eval_scalar(uv);
                    let r = if r.is_finite() {
                        r.clamp(0.0, 1.0)
                    } else {
                        0.5
                    };
                    levels[(r * ROUGHNESS_LEVELS as f32).round() as usize].clone()
                }
                None => mat.bsdf.clone(),
            },
            None => mat.bsdf.clone(),
        };
        match mat
            .base_color_texture
            .and_then(|t| self.scene.textures.get(t))
        {
            Some(t) => bsdf.with_base_color(t.eval(uv)),
            None => bsdf,
        }
    }
}

/// A mesh's texture space as Blender computes it: the local bounding box, an axis of zero
/// extent widened to 2 about its centre; returned as (minimum, 1 / size).
fn generated_bounds(mesh: &crate::scene::Mesh) -> (Vec3, Vec3) {
    let lo = mesh.positions.iter().fold(Vec3::MAX, |a, p| a.min(*p));
    let hi = mesh.positions.iter().fold(Vec3::MIN, |a, p| a.max(*p));
    let c = (lo + hi) * 0.5;
    let h = ((hi - lo) * 0.5)
        .to_array()
        .map(|h| if h > 0.0 { h } else { 1.0 });
    let h = Vec3::from(h);
    (c - h, 1.0 / (2.0 * h))
}

impl RenderScene<'_> {
    /// What a node program reads at a point: UV, object-space position, generated
    /// coordinates and the world-space shading normal.
    pub fn shade_point(&self, uv: Vec2, hit: HitRef) -> crate::shader::ShadePoint {
        let mut sp = crate::shader::ShadePoint {
            uv,
            ..Default::default()
        };
        let Some(inst) = self.accel.instances.get(hit.instance as usize) else {
            return sp;
        };
        let mesh = &self.scene.meshes[inst.mesh];
        let t = hit.prim as usize;
        let idx = mesh.indices[t];
        let b0 = 1.0 - hit.b1 - hit.b2;
        let [a, b, c] = idx.map(|i| mesh.positions[i as usize]);
        sp.object = a * b0 + b * hit.b1 + c * hit.b2;
        if let Some(&(lo, inv)) = self.mesh_bounds.get(inst.mesh) {
            sp.generated = (sp.object - lo) * inv;
        }
        let m = mesh.material(t).min(self.materials.len() as u32 - 1) as usize;
        let program = self.materials[m].program.as_ref().map(|p| &p.program);
        // Geometry / Object Info outputs: for a program that reads them, or a mix whose
        // leaves' programs do
        let reads_geometry = match program {
            Some(p) => p.reads_geometry(),
            None => self.materials[m]
                .closure
                .as_ref()
                .is_some_and(|c| c.leaf_geometry),
        };
        // the normal and the view only for programs that read them (and mixes)
        if program.is_none_or(|p| p.reads_view()) {
            let n = match mesh.normals.corners(t, idx) {
                Some([na, nb, nc]) => na * b0 + nb * hit.b1 + nc * hit.b2,
                None => (b - a).cross(c - a),
            };
            sp.normal = Vec3::from(inst.normal_matrix * Vec3A::from(n)).normalize_or_zero();
            sp.object_normal = n.normalize_or_zero();
            // the view: toward where the ray came from (the shading normal without a ray)
            let ng = Vec3::from(inst.normal_matrix * Vec3A::from((b - a).cross(c - a)));
            // a mix whose leaves have their own normals: the geometric normal they are
            // corrected over, and the footprint a Bump takes its step from
            if self.materials[m]
                .closure
                .as_ref()
                .is_some_and(|c| c.leaf_normals)
            {
                sp.true_normal = ng.normalize_or_zero();
                let p = inst.to_render.transform_point3(sp.object);
                sp.footprint = self.camera.pixel_footprint(p.length());
            }
            match hit.ray_dir() {
                Some(d) => {
                    sp.incoming = -d;
                    sp.backfacing = ng.dot(d) > 0.0;
                }
                None => sp.incoming = sp.normal,
            }
        }
        sp.ray = hit.ray_kind();
        sp.ray_length = hit.length;
        sp.path = hit.path;
        if let Some([ca, cb, cc]) = mesh.colors.corners(t, idx) {
            sp.color = ca * b0 + cb * hit.b1 + cc * hit.b2;
        }
        // ∂p/∂u, ∂p/∂v from the triangle's UVs (its barycentric axes without UVs):
        // the surface derivatives only for programs that bump or normal-map (and mixes)
        if program.is_some_and(|p| !p.reads_frame()) {
            if reads_geometry {
                self.geometry_outputs(&mut sp, hit, [a, b, c]);
            }
            return sp;
        }
        let [ua, ub, uc] = mesh
            .uvs
            .corners(t, idx)
            .unwrap_or([Vec2::ZERO, Vec2::X, Vec2::Y]);
        let (d1, d2) = (ub - ua, uc - ua);
        let det = d1.x * d2.y - d1.y * d2.x;
        if det != 0.0 && det.is_finite() {
            let (e1, e2) = (b - a, c - a);
            sp.dodu = (e1 * d2.y - e2 * d1.y) / det;
            sp.dodv = (e2 * d1.x - e1 * d2.x) / det;
            sp.dpdu = inst.to_render.transform_vector3(sp.dodu);
            sp.dpdv = inst.to_render.transform_vector3(sp.dodv);
        }
        if let Some(&(_, inv)) = self.mesh_bounds.get(inst.mesh) {
            sp.generated_scale = inv;
        }
        if reads_geometry {
            self.geometry_outputs(&mut sp, hit, [a, b, c]);
        }
        sp
    }

    /// [`Self::shade_point`] with the pixel footprint at the hit (render space has the
    /// camera at its origin): the step a Bump node takes.
    fn bump_point(&self, uv: Vec2, hit: HitRef, p: Vec3) -> crate::shader::ShadePoint {
        let mut sp = self.shade_point(uv, hit);
        sp.footprint = self.camera.pixel_footprint(p.length());
        sp
    }

    /// Geometry and Object Info: world position, true normal, tangent, object data.
    fn geometry_outputs(&self, sp: &mut crate::shader::ShadePoint, hit: HitRef, tri: [Vec3; 3]) {
        let inst = &self.accel.instances[hit.instance as usize];
        let origin = self.camera.origin.as_vec3();
        sp.position = inst.to_render.transform_point3(sp.object) + origin;
        let [a, b, c] = tri;
        let ng = Vec3::from(inst.normal_matrix * Vec3A::from((b - a).cross(c - a)));
        sp.true_normal = ng.normalize_or_zero();

        // Cycles: the tangent of a circle about the generated z axis, as a normal, then
        // made perpendicular to the shading normal
        let g = sp.generated;
        let r = Vec3::from(inst.normal_matrix * Vec3A::new(0.5 - g.y, g.x - 0.5, 0.0));
        sp.tangent = sp.normal.cross(r.cross(sp.normal).normalize_or_zero());
        if let Some(i) = self.scene.instances.get(hit.instance as usize) {
            sp.object_info = i.info;
        }
        sp.object_info.location = Vec3::from(inst.to_render.translation) + origin;
        self.hit_attributes(sp, hit);
    }
}

/// Does material `m`'s shading read the hit point ([`RenderScene::shade_point`]: a node
/// program or a mix driven per hit)? Only then does a hit carry the ray's direction and kind.
#[inline]
fn reads_hit(m: &Material) -> bool {
    m.program.is_some() || m.closure.as_ref().is_some_and(|c| c.is_dynamic())
}

/// Does material `m` read Light Path's length or depths (a program that does, or a mix
/// driven per hit, whose leaves may)? Rays then count their transparent pass-throughs.
fn reads_path(m: &Material) -> bool {
    m.program.as_ref().is_some_and(|p| p.program.reads_path())
        || m.closure.as_ref().is_some_and(|c| c.is_dynamic())
}

/// Texture coordinates of triangle `t` of `mesh` at barycentrics (b1, b2) (the barycentrics
/// themselves when the mesh has no UVs).
#[inline]
pub fn uv_at(mesh: &crate::scene::Mesh, t: usize, b1: f32, b2: f32) -> Vec2 {
    let idx = mesh.indices[t];
    mesh.uvs
        .corners(t, idx)
        .map_or(Vec2::new(b1, b2), |[ua, ub, uc]| {
            ua * (1.0 - b1 - b2) + ub * b1 + uc * b2
        })
}

/// A uniform number in [0, 1) from a ray and a triangle (SplitMix64 finaliser over their bits).
#[inline]
fn cutout_random(o: Vec3, d: Vec3, instance: u32, prim: u32) -> f32 {
    let mut h: u64 = 0x9e37_79b9_7f4a_7c15 ^ ((instance as u64) << 32 | prim as u64);
    for x in [o.x, o.y, o.z, d.x, d.y, d.z] {
        h = (h ^ x.to_bits() as u64).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        h ^= h >> 31;
    }
    h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^= h >> 31;
    (h >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
}
