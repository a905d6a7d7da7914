//! All lights of a render: analytic lights, emissive triangles and the
//! environment, chosen by power.

use super::Light;
use crate::geometry::accel::RenderInstance;
use crate::sampling::Distribution1D;
use crate::scene::{LightDesc, LightOptions, RayKind, Scene};
use glam::{DVec3, Vec3, Vec4Swizzles};

pub struct LightSet {
    pub lights: Vec<Light>,
    pub names: Vec<String>,
    /// Per light: visibility, shadows, MIS, bounces (emissive triangles: their instance's
    /// ray visibility).
    pub options: Vec<LightOptions>,
    /// Some light has options other than the defaults (the services test them).
    pub has_options: bool,
    /// Per light: (position, r²) of a point or spot light of radius r with Soft Falloff.
    falloff: Vec<Option<(Vec3, f32)>>,
    dist: Distribution1D,
    /// Next-event estimation's choice by where the shading point is (two or more finite lights).
    spatial: Option<super::spatial::SpatialPicker>,
    /// Per instance: triangle → light index (`u32::MAX` if not emissive).
    tri_light: Vec<Vec<u32>>,
    /// Lights with a shape that rays can hit (sphere, rect, disk).
    analytic: Vec<u32>,
    pub environment: Option<u32>,
    /// Lights at infinity that escaping rays can see (environment, sun discs).
    pub infinite: Vec<u32>,
    pub emissive_triangles: usize,
    /// Emissive triangles whose radiance a node program gives (light indices).
    pub shaded: Vec<u32>,
}

const NONE: u32 = u32::MAX;

impl LightSet {
    pub fn build(
        scene: &Scene,
        instances: &[RenderInstance],
        origin: DVec3,
        scene_radius: f32,
    ) -> LightSet {
        let mut lights = Vec::new();
        let mut names = Vec::new();
        let mut options = Vec::new();
        let to_r = |p: DVec3| (p - origin).as_vec3();
        for (name, desc) in &scene.lights {
            let light = match desc {
                LightDesc::Point {
                    position,
                    intensity,
                } => Light::Point {
                    pos: to_r(*position),
                    intensity: *intensity,
                },
                LightDesc::Sphere {
                    position,
                    radius,
                    radiance,
                } => Light::Sphere {
                    center: to_r(*position),
                    radius: *radius as f32,
                    radiance: *radiance,
                },
                LightDesc::Rect {
                    transform,
                    width,
                    height,
                    radiance,
                    two_sided,
                } => {
                    let (center, ex, ey, n) = planar(transform, width * 0.5, height * 0.5, origin);
                    let area = 4.0 * ex.cross(ey).length();
                    Light::Rect {
                        center,
                        ex,
                        ey,
                        n,
                        area,
                        radiance: *radiance,
                        two_sided: *two_sided,
                    }
                }
                LightDesc::Disk {
                    transform,
                    radius,
                    radiance,
                    two_sided,
                } => {
                    let (center, ex, ey, n) = planar(transform, *radius, *radius, origin);
                    let area = std::f32::consts::PI * ex.cross(ey).length();
                    Light::Disk {
                        center,
                        ex,
                        ey,
                        n,
                        area,
                        radiance: *radiance,
                        two_sided: *two_sided,
                    }
                }
                LightDesc::Spot {
                    transform,
                    intensity,
                    cone_angle,
                    blend,
                    ..
                } => {
                    let pos = to_r(transform.w_axis.xyz());
                    let dir = transform
                        .transform_vector3(DVec3::NEG_Z)
                        .normalize()
                        .as_vec3();
                    let cos_half = (*cone_angle as f32).cos();
                    // Cycles: the smooth edge spans blend · (1 − cos half-angle) in cos θ
                    let smooth = (1.0 - cos_half) * *blend as f32;
                    Light::Spot {
                        pos,
                        dir,
                        intensity: *intensity,
                        cos_half,
                        smooth,
                    }
                }
                LightDesc::Distant {
                    direction,
                    irradiance,
                    angle,
                } => {
                    let cos_half = if *angle > 0.0 {
                        ((*angle * 0.5).cos() as f32).min(1.0 - 1e-7)
                    } else {
                        1.0
                    };
                    Light::Distant {
                        dir: direction.as_vec3(),
                        irradiance: *irradiance,
                        cos_half,
                        radius: scene_radius.max(1e-3),
                    }
                }
            };
            lights.push(light);
            names.push(name.clone());
            options.push(
                scene
                    .light_options
                    .get(lights.len() - 1)
                    .copied()
                    .unwrap_or_default(),
            );
        }
        let mut tri_light = Vec::with_capacity(instances.len());
        let mut emissive_triangles = 0;
        let mut shaded = Vec::new();
        for (ii, inst) in instances.iter().enumerate() {
            let mesh = &scene.meshes[inst.mesh];
            let tri_options = LightOptions {
                rays: scene
                    .instances
                    .get(ii)
                    .map_or(Default::default(), |i| i.visibility.rays),
                ..Default::default()
            };
            let emissive = |t: usize| {
                scene
                    .materials
                    .get(mesh.material(t) as usize)
                    .filter(|m| m.is_emissive())
            };
            if !(0..mesh.triangle_count()).any(|t| emissive(t).is_some()) {
                tri_light.push(Vec::new());
                continue;
            }
            let mut map = vec![NONE; mesh.triangle_count()];
            for (t, idx) in mesh.indices.iter().enumerate() {
                let Some(mat) = emissive(t) else { continue };
                let lp = idx.map(|i| mesh.positions[i as usize]);
                let local_n = (lp[1] - lp[0]).cross(lp[2] - lp[0]);
                let p = lp.map(|v| inst.to_render.transform_point3(v));
                let area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length();
                let n =
                    Vec3::from(inst.normal_matrix * glam::Vec3A::from(local_n)).normalize_or_zero();
                if !(area > 0.0 && area.is_finite()) || n == Vec3::ZERO {
                    continue;
                }
                map[t] = lights.len() as u32;
                // per-point emission: the mean is estimated once the render scene exists
                // (`set_estimates`); until then the triangle counts as unit radiance
                let shaded = mat.has_shaded_emission().then(|| {
                    shaded.push(lights.len() as u32);
                    super::ShadedRef {
                        instance: ii as u32,
                        prim: t as u32,
                        material: mesh.material(t),
                    }
                });
                lights.push(Light::Triangle {
                    p,
                    n,
                    area,
                    radiance: if shaded.is_some() {
                        crate::Rgb::ONE
                    } else {
                        mat.emission
                    },
                    two_sided: mat.emission_two_sided,
                    shaded,
                });
                names.push(format!("{}[{}]#{}", mesh.name, ii, t));
                options.push(tri_options);
                emissive_triangles += 1;
            }
            tri_light.push(map);
        }
        let mut environment = None;
        if let Some(env) = &scene.environment
            && env.color.max_element() > 0.0
        {
            environment = Some(lights.len() as u32);
            let map = env.texture.map(|t| {
                std::sync::Arc::new(super::envmap::EnvMap::new(
                    scene.textures[t].clone(),
                    env.transform.as_mat3(),
                ))
            });
            lights.push(Light::Environment {
                radiance: env.color,
                radius: scene_radius.max(1e-3),
                map,
            });
            names.push("environment".into());
            let rays = crate::scene::Visibility::ALL.with(RayKind::Camera, env.camera_visible);
            options.push(LightOptions {
                rays,
                ..Default::default()
            });
        }
        let analytic = lights
            .iter()
            .enumerate()
            .filter(|(_, l)| {
                matches!(
                    l,
                    Light::Sphere { .. } | Light::Rect { .. } | Light::Disk { .. }
                )
            })
            .map(|(i, _)| i as u32)
            .collect();
        let infinite = lights
            .iter()
            .enumerate()
            .filter(|(_, l)| l.is_infinite() && !l.is_delta())
            .map(|(i, _)| i as u32)
            .collect();
        let powers: Vec<f32> = lights.iter().map(|l| l.power()).collect();
        let has_options = options.iter().any(|o| *o != LightOptions::default());
        let mut falloff = vec![None; lights.len()];
        for (i, (_, desc)) in scene.lights.iter().enumerate() {
            let r = match desc {
                LightDesc::Sphere { radius, .. } | LightDesc::Spot { radius, .. } => *radius,
                _ => 0.0,
            };
            if r > 0.0 && options[i].soft_falloff {
                let pos = match &lights[i] {
                    Light::Sphere { center, .. } => *center,
                    Light::Spot { pos, .. } => *pos,
                    _ => continue,
                };
                falloff[i] = Some((pos, (r * r) as f32));
            }
        }
        LightSet {
            falloff,
            options,
            has_options,
            dist: Distribution1D::new(&powers),
            spatial: super::spatial::SpatialPicker::build(&lights, &powers),
            lights,
            names,
            tri_light,
            analytic,
            environment,
            infinite,
            emissive_triangles,
            shaded,
        }
    }

    /// Give the emissive triangles whose radiance a node program drives their estimated
    /// mean radiance (light index, radiance), and choose by the new powers — both choices,
    /// by power ([`Self::choose`]) and by place ([`Self::choose_at`]), read the same
    /// powers, so a light's probability is the same whether it is sampled or hit.
    pub fn set_estimates(&mut self, estimates: &[(u32, crate::Rgb)]) {
        for &(i, e) in estimates {
            if let Some(Light::Triangle { radiance, .. }) = self.lights.get_mut(i as usize) {
                *radiance = e;
            }
        }
        let powers: Vec<f32> = self.lights.iter().map(|l| l.power()).collect();
        self.dist = Distribution1D::new(&powers);
        self.spatial = super::spatial::SpatialPicker::build(&self.lights, &powers);
    }

    pub fn is_empty(&self) -> bool {
        self.dist.is_empty()
    }

    /// Choose a light by power: (index, probability).
    pub fn choose(&self, u: f32) -> Option<(u32, f32)> {
        self.dist.sample(u).map(|(i, p)| (i as u32, p))
    }

    pub fn pmf(&self, i: u32) -> f32 {
        self.dist.pmf(i as usize)
    }

    /// Choose a light for next-event estimation at `x` with geometric normal `n` (by power and
    /// by where `x` is, see
    /// [`super::spatial`]): (index, probability). Emitters met by BSDF sampling weigh
    /// themselves with [`LightSet::pmf_at`] of the vertex they were sampled from.
    pub fn choose_at(&self, x: Vec3, n: Vec3, u: f32) -> Option<(u32, f32)> {
        match &self.spatial {
            Some(s) => s.choose(x, n, u),
            None => self.choose(u),
        }
    }

    /// The probability that [`LightSet::choose_at`] at `x` (normal `n`) gives light `i`.
    pub fn pmf_at(&self, x: Vec3, n: Vec3, i: u32) -> f32 {
        match &self.spatial {
            Some(s) => s.pmf(x, n, i),
            None => self.pmf(i),
        }
    }

    pub fn triangle_light(&self, instance: u32, prim: u32) -> Option<u32> {
        let m = &self.tri_light[instance as usize];
        m.get(prim as usize).copied().filter(|&l| l != NONE)
    }

    /// Closest hit with an analytic light shape that a ray of `kind` sees: (light, t, normal).
    pub fn intersect(
        &self,
        o: Vec3,
        d: Vec3,
        tmax: f32,
        kind: RayKind,
    ) -> Option<(u32, f32, Vec3)> {
        let mut best: Option<(u32, f32, Vec3)> = None;
        let mut tm = tmax;
        for &i in &self.analytic {
            if !self.options[i as usize].rays.sees(kind) {
                continue;
            }
            if let Some((t, n)) = self.lights[i as usize].intersect(o, d, tm) {
                tm = t;
                best = Some((i, t, n));
            }
        }
        best
    }

    /// Soft Falloff of light `li` seen from `p`: d²/(d² + r²) for a point or spot light of
    /// radius r at distance d — it lights like a disk of its radius facing `p` (irradiance
    /// I cos θ/(d² + r²) instead of I cos θ/d²), fading where surfaces come close; else 1.
    #[inline]
    pub fn falloff(&self, li: u32, p: Vec3) -> f32 {
        match self.falloff.get(li as usize).copied().flatten() {
            None => 1.0,
            Some((c, r2)) => {
                let d2 = (p - c).length_squared();
                d2 / (d2 + r2)
            }
        }
    }

    pub fn has_analytic(&self) -> bool {
        !self.analytic.is_empty()
    }
}

/// Centre, half-extent vectors and emitting normal (local −Z) of a planar light.
fn planar(m: &glam::DMat4, hx: f64, hy: f64, origin: DVec3) -> (Vec3, Vec3, Vec3, Vec3) {
    let center = (m.w_axis.xyz() - origin).as_vec3();
    let ex = m.transform_vector3(DVec3::new(hx, 0.0, 0.0)).as_vec3();
    let ey = m.transform_vector3(DVec3::new(0.0, hy, 0.0)).as_vec3();
    let nm = glam::DMat3::from_mat4(*m).inverse().transpose();
    let n = (nm * DVec3::NEG_Z).normalize().as_vec3();
    (center, ex, ey, n)
}
