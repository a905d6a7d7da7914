//! The scene analysis behind `-m auto`, `penumbra info` and the report: what the scene
//! contains (specular chains, delta lights, environment, …), probe rays that tell where
//! photon methods win, and what the build skipped because nothing needs it.

use crate::scene::RayKind;
use crate::transport::start_light_path;
use crate::world::RenderScene;
use glam::Vec2;
use serde_json::{Value, json};

impl RenderScene<'_> {
    /// Can light reach a diffuse surface through a specular (delta) or transmissive
    /// surface (L S+ D paths: caustics)? Some light, some such surface and some rough one.
    pub fn caustic_paths(&self) -> bool {
        let specular = self
            .materials
            .iter()
            .any(|m| !m.bsdf.has_smooth() || m.bsdf.has_dielectric());
        let rough = self.materials.iter().any(|m| m.bsdf.has_smooth());
        !self.lights.is_empty() && specular && rough
    }

    /// Share of a 16 × 16 grid of camera rays that reach a rough surface through at least one
    /// specular (delta) bounce: where the camera sees caustics through glass or water (the
    /// L S D S E paths that only photon methods render from point lights).
    pub fn specular_views_rough(&self) -> f64 {
        use crate::bsdf::Frame;
        const N: u32 = 16;
        let (w, h) = (self.camera.width as f32, self.camera.height as f32);
        let mut seen = 0;
        for j in 0..N {
            for i in 0..N {
                let film = glam::Vec2::new(
                    (i as f32 + 0.5) / N as f32 * w,
                    (j as f32 + 0.5) / N as f32 * h,
                );
                let (mut o, mut d) = self.camera.generate_ray(film, glam::Vec2::splat(0.5));
                // alternate the lobe choice at glass (reflection / refraction) over the grid
                let uc = if (i + j) % 2 == 0 { 0.05 } else { 0.95 };
                for bounce in 0..8 {
                    let kind = if bounce == 0 {
                        RayKind::Camera
                    } else {
                        RayKind::Glossy
                    };
                    let Some(si) = self.intersect(o, d, f32::INFINITY, kind) else {
                        break;
                    };
                    let Some(bsdf) = self.bsdf(&si) else { break };
                    if bsdf.has_smooth() {
                        seen += (bounce > 0) as u32;
                        break;
                    }
                    let frame = Frame::from_normal(si.ns);
                    let Some(bs) = bsdf.sample(frame.to_local(-d), uc, glam::Vec2::splat(0.5))
                    else {
                        break;
                    };
                    d = frame.to_world(bs.wi).normalize();
                    o = si.spawn(d);
                }
            }
        }
        seen as f64 / (N * N) as f64
    }

    /// Share of 256 emitted light rays (chosen by power, stratified) whose first hit is a
    /// specular (delta) surface: lights inside glass fixtures or behind mirrors.
    pub fn lights_behind_specular(&self) -> f64 {
        const N: u32 = 16;
        if self.lights.is_empty() {
            return 0.0;
        }
        let (mut hits, mut specular) = (0u32, 0u32);
        for j in 0..N {
            for i in 0..N {
                let u = |k: u32| ((k as f32 + 0.5) / N as f32).min(0.999_9);
                let ul = (((j * N + i) as f32) + 0.5) / (N * N) as f32;
                let (up, ud) = (Vec2::new(u(i), u(j)), Vec2::new(u(j), u(i)));
                let Some(start) = start_light_path(self, ul, up, ud) else {
                    continue;
                };
                let Some(si) =
                    self.intersect(start.origin, start.es.dir, f32::INFINITY, RayKind::Diffuse)
                else {
                    continue;
                };
                let Some(bsdf) = self.bsdf(&si) else { continue };
                hits += 1;
                specular += (!bsdf.has_smooth()) as u32;
            }
        }
        if hits == 0 {
            0.0
        } else {
            specular as f64 / hits as f64
        }
    }

    /// What the engine did not build for this scene because nothing needs it.
    pub fn skipped(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.lights.environment.is_none() {
            out.push("environment light (none in the scene)".to_string());
        } else if self
            .scene
            .environment
            .as_ref()
            .is_none_or(|e| e.texture.is_none())
        {
            out.push("environment importance tables (constant environment)".to_string());
        }
        if self.lights.emissive_triangles == 0 {
            out.push("emissive-triangle light sampling (no emissive meshes)".to_string());
        }
        if self.accel.shared_instances() == 0 {
            out.push("two-level BVH traversal (no shared meshes)".to_string());
        }
        if !self.cutout {
            out.push("cut-out coverage tests (no alpha < 1)".to_string());
        }
        out
    }

    /// What the scene contains, and so what a method needs to build.
    pub fn analysis(&self) -> Value {
        use crate::lights::Light;
        let count = |f: &dyn Fn(&Light) -> bool| self.lights.lights.iter().filter(|l| f(l)).count();
        json!({
            "delta_lights": count(&|l| l.is_delta()),
            "area_lights": count(&|l| matches!(l, Light::Sphere{..} | Light::Rect{..} | Light::Disk{..})),
            "emissive_triangles": self.lights.emissive_triangles,
            // of which a node program gives the radiance per point (src/world/emitter.rs)
            "emissive_triangles_per_point": self.lights.shaded.len(),
            "environment": self.lights.environment.is_some(),
            "environment_map": self.scene.environment.as_ref().is_some_and(|e| e.texture.is_some()),
            "lights_at_infinity": self.lights.lights.iter().filter(|l| l.is_infinite()).count(),
            "specular": self.materials.iter().any(|m| !m.bsdf.has_smooth()),
            "glossy": self.materials.iter().any(|m| m.bsdf.has_smooth() && !matches!(m.bsdf, crate::bsdf::Bsdf::Lambert { .. })),
            "transmission": self.materials.iter().any(|m| m.bsdf.has_dielectric()),
            "caustic_paths": self.caustic_paths(),
            "specular_views_rough": self.specular_views_rough(),
            "lights_behind_specular": self.lights_behind_specular(),
            "shared_instances": self.accel.shared_instances(),
            "textures": !self.scene.textures.is_empty(),
            "cutout": self.cutout,
            "degenerate_triangles": self.degenerate_triangles,
            "bvh_bytes": self.accel.bytes(),
            "camera": format!("{:?}", self.camera.lens).split([' ', '{']).next().unwrap_or("").to_lowercase(),
        })
    }
}
