//! The scene as the user describes it: meshes (stored once), instances with f64
//! transforms, materials, lights, camera, environment. Validated on entry; errors
//! name the object.

pub mod camera;
pub mod closure;
pub mod diagnose;
pub mod dict;
pub mod emission;
pub mod light;
pub mod material;
pub mod mesh;
pub mod mesh_attributes;
pub mod object_info;
pub use crate::texture;
pub mod visibility;

pub use camera::{CameraDesc, Projection};
pub use light::LightDesc;
pub use material::Material;
pub use mesh::{Attr, Mesh};
pub use visibility::{LightOptions, ObjectVisibility, RayKind, Visibility};

use crate::{Result, invalid};
use dict::Dict;
use glam::{DMat4, Vec3};
use serde_json::{Value, json};

#[derive(Clone, Debug)]
pub struct Instance {
    pub name: String,
    pub mesh: usize,
    /// Local→world, column vectors.
    pub transform: DMat4,
    /// Which rays see it, holdout.
    pub visibility: ObjectVisibility,
    /// What the Object Info node reads (location comes from `transform`).
    pub info: crate::shader::nodes::object_info::ObjectInfo,
}

/// How the film records what the camera sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilmDesc {
    /// Camera rays that escape leave the pixel transparent (alpha 0, no background colour).
    pub transparent: bool,
    /// Width of the pixel filter in pixels (the box's width; a Blackman–Harris window
    /// spanning twice this, as Blender's Filter Size; 1 with `filter` "box" is the plain
    /// pixel box).
    pub filter_width: f32,
    pub filter: PixelFilter,
}

/// The pixel filter camera samples are drawn from (filter importance sampling).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PixelFilter {
    Box,
    BlackmanHarris,
}

impl Default for FilmDesc {
    fn default() -> Self {
        FilmDesc {
            transparent: false,
            filter_width: 1.0,
            filter: PixelFilter::Box,
        }
    }
}

pub const FILM_KEYS: &[&str] = &["transparent", "filter", "filter_width"];

#[derive(Clone, Debug)]
pub struct Environment {
    /// Radiance seen by rays that leave the scene (multiplies the texture).
    pub color: Vec3,
    /// A lat-long texture (id from `add_texture`).
    pub texture: Option<usize>,
    /// Environment → world rotation.
    pub transform: glam::DMat3,
    /// Camera rays that escape see it (off: they see black; it still lights the scene).
    pub camera_visible: bool,
}

impl Default for Environment {
    fn default() -> Self {
        Environment {
            color: Vec3::ZERO,
            texture: None,
            transform: glam::DMat3::IDENTITY,
            camera_visible: true,
        }
    }
}

pub const ENVIRONMENT_KEYS: &[&str] = &["color", "texture", "transform", "camera_visible"];

#[derive(Clone, Debug, Default)]
pub struct Scene {
    pub meshes: Vec<Mesh>,
    pub instances: Vec<Instance>,
    pub materials: Vec<Material>,
    pub lights: Vec<(String, LightDesc)>,
    /// Per light (same index as `lights`): visibility, shadows, MIS, bounces, falloff.
    pub light_options: Vec<LightOptions>,
    pub film: FilmDesc,
    pub camera: Option<CameraDesc>,
    pub environment: Option<Environment>,
    pub textures: Vec<std::sync::Arc<texture::Texture>>,
}

impl Scene {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn add_mesh(&mut self, mesh: Mesh) -> usize {
        self.meshes.push(mesh);
        self.meshes.len() - 1
    }

    pub fn add_instance(&mut self, mesh: usize, transform: DMat4, name: &str) -> Result<usize> {
        if mesh >= self.meshes.len() {
            return Err(invalid!(
                "instance \"{name}\": mesh id {mesh} does not exist ({} meshes)",
                self.meshes.len()
            ));
        }
        if !transform.is_finite() {
            return Err(invalid!("instance \"{name}\": transform is not finite"));
        }
        if transform.determinant().abs() < 1e-300 {
            return Err(invalid!("instance \"{name}\": transform is singular"));
        }
        self.instances.push(Instance {
            name: name.to_string(),
            mesh,
            transform,
            visibility: ObjectVisibility::default(),
            info: Default::default(),
        });
        Ok(self.instances.len() - 1)
    }

    /// Move instance `id` (a viewport's transform edit: the mesh stays as it is).
    pub fn set_instance_transform(&mut self, id: usize, transform: DMat4) -> Result<()> {
        let n = self.instances.len();
        let inst = self
            .instances
            .get_mut(id)
            .ok_or_else(|| invalid!("instance id {id} does not exist ({n} instances)"))?;
        if !transform.is_finite() || transform.determinant().abs() < 1e-300 {
            return Err(invalid!(
                "instance \"{}\": transform is not finite or singular",
                inst.name
            ));
        }
        inst.transform = transform;
        Ok(())
    }

    /// Replace light `id` (shape, power and options) from a light dict.
    pub fn set_light(&mut self, id: usize, dict: &Value) -> Result<()> {
        let n = self.lights.len();
        let Some((name, _)) = self.lights.get(id) else {
            return Err(invalid!("light id {id} does not exist ({n} lights)"));
        };
        let name = name.clone();
        let (options, shape) = LightOptions::split(&name, dict)?;
        self.lights[id].1 = LightDesc::from_dict(&name, &shape)?;
        self.light_options[id] = options;
        Ok(())
    }

    /// Replace material `id` from a material dict (its name kept).
    pub fn set_material(&mut self, id: usize, dict: &Value) -> Result<()> {
        let n = self.materials.len();
        let Some(m) = self.materials.get(id) else {
            return Err(invalid!("material id {id} does not exist ({n} materials)"));
        };
        let name = m.name.clone();
        self.materials[id] = Material::from_dict(&name, dict)?;
        Ok(())
    }

    /// Set instance `id`'s ray visibility and holdout from a dict (`camera`, `diffuse`,
    /// `glossy`, `transmission`, `shadow`, `holdout`; booleans, missing = visible / no holdout).
    pub fn set_instance_visibility(&mut self, id: usize, dict: &Value) -> Result<()> {
        let n = self.instances.len();
        let inst = self
            .instances
            .get_mut(id)
            .ok_or_else(|| invalid!("instance id {id} does not exist ({n} instances)"))?;
        inst.visibility =
            ObjectVisibility::from_dict(&format!("instance \"{}\"", inst.name), dict)?;
        Ok(())
    }

    /// The film: `transparent` (bool), `filter` ("box" or "blackman_harris"), `filter_width`
    /// (pixels, > 0).
    pub fn set_film(&mut self, dict: &Value) -> Result<()> {
        let d = Dict::new("film".into(), dict, FILM_KEYS)?;
        let filter = match d.str_or("filter", "box")?.as_str() {
            "box" => PixelFilter::Box,
            "blackman_harris" | "gaussian" => PixelFilter::BlackmanHarris,
            other => {
                return Err(d.err(
                    "filter",
                    &format!("'{other}' is not a filter (box, blackman_harris)"),
                ));
            }
        };
        let filter_width = d.f32_or("filter_width", 1.0)?;
        if !(filter_width > 0.0 && filter_width <= 16.0) {
            return Err(d.err(
                "filter_width",
                &format!("must be in (0, 16] pixels, got {filter_width}"),
            ));
        }
        self.film = FilmDesc {
            transparent: d.bool_or("transparent", false)?,
            filter_width,
            filter,
        };
        Ok(())
    }

    pub fn add_material(&mut self, name: &str, dict: &Value) -> Result<usize> {
        self.materials.push(Material::from_dict(name, dict)?);
        Ok(self.materials.len() - 1)
    }

    pub fn add_light(&mut self, name: &str, dict: &Value) -> Result<usize> {
        let (options, shape) = LightOptions::split(name, dict)?;
        self.lights
            .push((name.to_string(), LightDesc::from_dict(name, &shape)?));
        self.light_options.push(options);
        Ok(self.lights.len() - 1)
    }

    pub fn set_camera(&mut self, dict: &Value) -> Result<()> {
        self.camera = Some(CameraDesc::from_dict(dict)?);
        Ok(())
    }

    pub fn add_texture(&mut self, t: texture::Texture) -> usize {
        self.textures.push(std::sync::Arc::new(t));
        self.textures.len() - 1
    }

    pub fn set_environment(&mut self, dict: &Value) -> Result<()> {
        let d = Dict::new("environment".into(), dict, ENVIRONMENT_KEYS)?;
        let texture = match dict.get("texture").filter(|v| !v.is_null()) {
            None => None,
            Some(v) => {
                let id = v
                    .as_u64()
                    .ok_or_else(|| d.err("texture", "must be a texture id"))?
                    as usize;
                if id >= self.textures.len() {
                    return Err(d.err(
                        "texture",
                        &format!("id {id} does not exist ({} textures)", self.textures.len()),
                    ));
                }
                Some(id)
            }
        };
        let m = d.mat4_opt("transform")?.unwrap_or(glam::DMat4::IDENTITY);
        let r = glam::DMat3::from_mat4(m);
        let r = glam::DMat3::from_cols(
            r.x_axis.normalize(),
            r.y_axis.normalize(),
            r.z_axis.normalize(),
        );
        let default = if texture.is_some() {
            Vec3::ONE
        } else {
            Vec3::ZERO
        };
        self.environment = Some(Environment {
            color: d.color_or("color", default)?,
            texture,
            transform: r,
            camera_visible: d.bool_or("camera_visible", true)?,
        });
        Ok(())
    }

    /// Check cross references (material and texture ids) before a render.
    pub fn validate(&self) -> Result<()> {
        for m in &self.materials {
            for (key, id) in [
                ("base_color_texture", m.base_color_texture),
                ("alpha_texture", m.alpha_texture),
                (
                    "roughness_texture",
                    m.roughness_texture.as_ref().map(|t| t.0),
                ),
            ] {
                if let Some(t) = id
                    && t >= self.textures.len()
                {
                    return Err(invalid!(
                        "material \"{}\": {key} {t} does not exist ({} textures)",
                        m.name,
                        self.textures.len()
                    ));
                }
            }
        }
        for m in &self.materials {
            if let Some(t) = m
                .program
                .as_ref()
                .and_then(|p| p.program.textures().find(|&t| t >= self.textures.len()))
            {
                return Err(invalid!(
                    "material \"{}\": node program texture {t} does not exist ({} textures)",
                    m.name,
                    self.textures.len()
                ));
            }
        }
        let nm = self.materials.len().max(1);
        for m in &self.meshes {
            if let Some((t, &id)) = m
                .material_ids
                .iter()
                .enumerate()
                .find(|(_, id)| **id as usize >= nm)
            {
                return Err(invalid!(
                    "mesh \"{}\": material id {id} of triangle {t} does not exist ({} materials)",
                    m.name,
                    self.materials.len()
                ));
            }
        }
        Ok(())
    }

    /// Counts for reports and `penumbra info`.
    pub fn info(&self) -> Value {
        let tris: usize = self.meshes.iter().map(|m| m.triangle_count()).sum();
        let inst_tris: usize = self
            .instances
            .iter()
            .map(|i| self.meshes[i.mesh].triangle_count())
            .sum();
        json!({
            "meshes": self.meshes.len(),
            "triangles": tris,
            "instances": self.instances.len(),
            "instanced_triangles": inst_tris,
            "materials": self.materials.len(),
            "lights": self.lights.len(),
            "camera": self.camera.is_some(),
            "environment": self.environment.is_some(),
            "textures": self.textures.len(),
        })
    }
}
