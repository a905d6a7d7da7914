//! Materials: a BSDF plus emission and cut-out coverage.
//!
//! A material dict has a `type` (default `"diffuse"`) and the keys of that
//! type; a key of another type, or an unknown key, is an error naming the
//! material. Colours are linear RGB, each component ≥ 0.
//!
//! | key | types | meaning | default |
//! |---|---|---|---|
//! | `type` | all | `"diffuse"`, `"conductor"`, `"dielectric"`, `"principled"` | `"diffuse"` |
//! | `emission` | all | emitted radiance `[r,g,b]`, W/(m²·sr) | `[0,0,0]` |
//! | `emission_two_sided` | all | emit from both faces (else the counter-clockwise front) | `false` |
//! | `alpha` | all | cut-out coverage in [0, 1]: a ray passes through with probability 1 − alpha (ignored on emissive materials) | `1` |
//! | `alpha_texture` | all | texture id whose alpha (4th channel; the first of a 1–2-channel texture) multiplies `alpha` at the hit's UV | — |
//! | `base_color` | diffuse, conductor, principled | albedo / F0 `[r,g,b]` ≤ 1 | `[0.8,0.8,0.8]` |
//! | `base_color_texture` | diffuse, conductor, principled | texture id (`add_texture`) replacing `base_color` at the hit's UV | — |
//! | `roughness` | conductor, dielectric, principled | in [0, 1]; GGX α = roughness²; below ≈0.018 a delta lobe | 0.5 (dielectric: 0) |
//! | `roughness_texture` | conductor, dielectric, principled | texture id replacing `roughness` at the hit's UV (first channel; Rec. 709 luminance of RGB), quantised to 1/64, at least 0.02 (the lobe stays glossy) | — |
//! | `anisotropic` | conductor, dielectric, principled | in [0, 1]; αx = α/√(1−0.9a), αy = α·√(1−0.9a) along the shading frame | `0` |
//! | `eta`, `k` | conductor | complex IOR `[r,g,b]` (both or neither); replaces the Schlick F0 = `base_color` | — |
//! | `multiple_scattering` | conductor | Kulla–Conty energy compensation | `true` |
//! | `ior` | dielectric, principled | index of refraction inside / outside, > 0 | `1.5` |
//! | `thin_walled` | dielectric | a sheet: reflection + straight transmission, no bending | `false` |
//! | `transmission_color` | dielectric | transmission tint per crossing `[r,g,b]` ≤ 1 | `[1,1,1]` |
//! | `metallic` | principled | in [0, 1] | `0` |
//! | `specular_ior_level` | principled | in [0, 1]; scales F0 by 2·level (0.5 neutral) | `0.5` |
//! | `transmission` | principled | in [0, 1]; glass lobe, tinted by √base_color per crossing | `0` |
//! | `coat`, `coat_roughness`, `coat_ior` | principled | clear-coat weight in [0, 1], roughness in [0, 1], IOR > 0 | `0`, `0.03`, `1.5` |
//! | `nodes` | all | a node program (see [`crate::shader`]): a list of node dicts | — |
//! | `inputs` | all | which program outputs drive `base_color` (diffuse, conductor, principled), `roughness` (conductor, dielectric, principled; quantised to 1/64 and at least 0.02, as `roughness_texture`), `metallic` (principled), `alpha` (all), `normal` (all; world space, corrected for the view as [`crate::shader::valid_normal`]), `emission` (all; emitted radiance per point, see [`super::emission`]): `{"base_color": [node, "output"], …}`; replaces the key | — |

use super::dict::Dict;
use crate::bsdf::{
    Bsdf, Conductor, ConductorFresnel, Dielectric, Ggx, Principled, PrincipledParams,
};
use crate::shader::{Program, ShadePoint, Slot};
use crate::{Result, invalid};
use glam::Vec3;
use serde_json::Value;
use std::sync::Arc;

/// Keys of a material dict, any type (README, "Scene dictionaries").
pub const MATERIAL_KEYS: &[&str] = &[
    "type",
    "emission",
    "emission_two_sided",
    "alpha",
    "alpha_texture",
    "base_color",
    "base_color_texture",
    "roughness",
    "roughness_texture",
    "anisotropic",
    "eta",
    "k",
    "multiple_scattering",
    "ior",
    "thin_walled",
    "transmission_color",
    "metallic",
    "specular_ior_level",
    "transmission",
    "coat",
    "coat_roughness",
    "coat_ior",
    "nodes",
    "inputs",
];

const DIFFUSE_KEYS: &[&str] = &[
    "type",
    "emission",
    "emission_two_sided",
    "alpha",
    "alpha_texture",
    "base_color",
    "base_color_texture",
    "nodes",
    "inputs",
];

const CONDUCTOR_KEYS: &[&str] = &[
    "type",
    "emission",
    "emission_two_sided",
    "alpha",
    "alpha_texture",
    "base_color",
    "base_color_texture",
    "roughness",
    "roughness_texture",
    "anisotropic",
    "eta",
    "k",
    "multiple_scattering",
    "nodes",
    "inputs",
];

const DIELECTRIC_KEYS: &[&str] = &[
    "type",
    "emission",
    "emission_two_sided",
    "alpha",
    "alpha_texture",
    "ior",
    "roughness",
    "roughness_texture",
    "anisotropic",
    "thin_walled",
    "transmission_color",
    "nodes",
    "inputs",
];

const PRINCIPLED_KEYS: &[&str] = &[
    "type",
    "emission",
    "emission_two_sided",
    "alpha",
    "alpha_texture",
    "base_color",
    "base_color_texture",
    "metallic",
    "roughness",
    "roughness_texture",
    "ior",
    "specular_ior_level",
    "transmission",
    "coat",
    "coat_roughness",
    "coat_ior",
    "anisotropic",
    "nodes",
    "inputs",
];

/// The material types and their keys.
pub const MATERIAL_TYPES: &[(&str, &[&str])] = &[
    ("diffuse", DIFFUSE_KEYS),
    ("conductor", CONDUCTOR_KEYS),
    ("dielectric", DIELECTRIC_KEYS),
    ("principled", PRINCIPLED_KEYS),
];

#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    pub bsdf: Bsdf,
    /// Emitted radiance, W/(m²·sr).
    pub emission: Vec3,
    /// Emit from both faces (else only from the counter-clockwise front).
    pub emission_two_sided: bool,
    /// Cut-out coverage in [0, 1] (1 = opaque).
    pub alpha: f32,
    /// Image texture (id) replacing the base colour, looked up at the hit's UV.
    pub base_color_texture: Option<usize>,
    /// Image texture (id) whose alpha multiplies `alpha`.
    pub alpha_texture: Option<usize>,
    /// Image texture (id) replacing the roughness, and the BSDF at roughness
    /// `max(k / ROUGHNESS_LEVELS, MIN_TEXTURED_ROUGHNESS)` for k = 0..=ROUGHNESS_LEVELS.
    pub roughness_texture: Option<(usize, std::sync::Arc<Vec<Bsdf>>)>,
    /// A node program driving some BSDF inputs per hit, and how to rebuild the BSDF.
    pub program: Option<Arc<MaterialProgram>>,
    /// A Mix / Add Shader or Transparent BSDF ([`super::closure`]); `bsdf` then holds the
    /// mix at its constant factor.
    pub closure: Option<Arc<super::closure::Closure>>,
}

/// A material's node program and the constant parameters its BSDF is rebuilt from.
#[derive(Clone, Debug)]
pub struct MaterialProgram {
    pub program: Program,
    pub template: Template,
    /// With a roughness input: the BSDF at roughness `max(k / ROUGHNESS_LEVELS,
    /// MIN_TEXTURED_ROUGHNESS)` for k = 0..=ROUGHNESS_LEVELS.
    pub levels: Option<Arc<Vec<Bsdf>>>,
}

impl Template {
    /// The BSDF at roughness `r` (the template's own roughness replaced).
    fn at_roughness(&self, r: f32) -> Bsdf {
        match *self {
            Template::Diffuse => Bsdf::Lambert {
                albedo: Vec3::splat(0.8),
            },
            Template::Conductor {
                anisotropic,
                fresnel,
                multiple_scattering,
                ..
            } => Bsdf::Conductor(Conductor::new(
                Ggx::from_roughness(r, anisotropic),
                fresnel,
                multiple_scattering,
            )),
            Template::Dielectric {
                ior,
                anisotropic,
                thin_walled,
                tint,
                ..
            } => Bsdf::Dielectric(Dielectric::new(
                ior,
                Ggx::from_roughness(r, anisotropic),
                thin_walled,
                tint,
            )),
            Template::Principled(mut q) => {
                q.roughness = r;
                Bsdf::Principled(Principled::new(&q))
            }
        }
    }
}

/// The constant part of a material's BSDF, rebuilt per hit with the program's values.
#[derive(Clone, Copy, Debug)]
pub enum Template {
    Diffuse,
    Conductor {
        roughness: f32,
        anisotropic: f32,
        fresnel: ConductorFresnel,
        multiple_scattering: bool,
    },
    Dielectric {
        ior: f32,
        roughness: f32,
        anisotropic: f32,
        thin_walled: bool,
        tint: Vec3,
    },
    Principled(PrincipledParams),
}

/// Program inputs of each material type.
fn slots_of(ty: &str) -> &'static [Slot] {
    match ty {
        "diffuse" => &[Slot::BaseColor, Slot::Alpha, Slot::Normal, Slot::Emission],
        "conductor" => &[
            Slot::BaseColor,
            Slot::Roughness,
            Slot::Alpha,
            Slot::Normal,
            Slot::Emission,
        ],
        "dielectric" => &[Slot::Roughness, Slot::Alpha, Slot::Normal, Slot::Emission],
        _ => &[
            Slot::BaseColor,
            Slot::Roughness,
            Slot::Metallic,
            Slot::Alpha,
            Slot::Normal,
            Slot::Emission,
        ],
    }
}

impl MaterialProgram {
    /// The BSDF at a hit: `base` (the static BSDF) with the program's inputs applied.
    pub fn bsdf(
        &self,
        base: &Bsdf,
        sp: &ShadePoint,
        textures: &[std::sync::Arc<crate::texture::Texture>],
    ) -> Bsdf {
        let v = self.program.eval(sp, textures);
        let p = &self.program;
        // roughness picks a prebuilt level (as roughness textures do): the lobe tables
        // of every level exist once, whatever the program computes
        let mut bsdf = match &self.levels {
            Some(levels) => {
                let r = v[Slot::Roughness as usize].x;
                let r = if r.is_finite() {
                    r.clamp(0.0, 1.0)
                } else {
                    0.5
                };
                levels[(r * ROUGHNESS_LEVELS as f32).round() as usize].clone()
            }
            None => base.clone(),
        };
        // (set in place: the lobe set is copied once, above)
        if p.has(Slot::Metallic)
            && let Bsdf::Principled(q) = &mut bsdf
        {
            let m = v[Slot::Metallic as usize].x;
            q.set_metallic(if m.is_finite() {
                m.clamp(0.0, 1.0)
            } else {
                0.0
            });
        }
        if p.has(Slot::BaseColor) {
            let c = v[Slot::BaseColor as usize];
            let c = if c.is_finite() { c } else { Vec3::ZERO };
            match &mut bsdf {
                Bsdf::Principled(q) => q.set_base_color(c.clamp(Vec3::ZERO, Vec3::ONE)),
                _ => bsdf = bsdf.with_base_color(c),
            }
        }
        bsdf
    }

    /// How a perturbed normal is kept valid: as for a specular lobe (conductors, glass) or a
    /// diffuse one (Lambert, the Principled set).
    pub fn validity(&self) -> crate::shader::Validity {
        match self.template {
            Template::Conductor { .. } | Template::Dielectric { .. } => {
                crate::shader::Validity::Specular
            }
            Template::Diffuse | Template::Principled(_) => crate::shader::Validity::Diffuse,
        }
    }

    /// The program's shading normal at `sp` (world space), if it drives one.
    pub fn normal(
        &self,
        sp: &ShadePoint,
        textures: &[std::sync::Arc<crate::texture::Texture>],
    ) -> Option<Vec3> {
        if !self.program.has(Slot::Normal) {
            return None;
        }
        let n = self.program.eval(sp, textures)[Slot::Normal as usize];
        n.try_normalize().filter(|n| n.is_finite())
    }

    /// Coverage from the program (1 when it does not drive alpha).
    pub fn alpha(
        &self,
        sp: &ShadePoint,
        textures: &[std::sync::Arc<crate::texture::Texture>],
    ) -> f32 {
        if !self.program.has(Slot::Alpha) {
            return 1.0;
        }
        let a = self.program.eval(sp, textures)[Slot::Alpha as usize].x;
        if a.is_finite() {
            a.clamp(0.0, 1.0)
        } else {
            1.0
        }
    }
}

/// Roughness textures pick one of this many + 1 prebuilt BSDFs.
pub const ROUGHNESS_LEVELS: usize = 64;
/// A roughness texture never makes a delta lobe (whether a material is specular must not
/// depend on where it is hit).
pub const MIN_TEXTURED_ROUGHNESS: f32 = 0.02;

/// An optional texture id.
fn texture_id(d: &Dict, v: &Value, key: &str) -> Result<Option<usize>> {
    match v.get(key).filter(|x| !x.is_null()) {
        None => Ok(None),
        Some(x) => Ok(Some(
            x.as_u64()
                .ok_or_else(|| d.err(key, "must be a texture id"))? as usize,
        )),
    }
}

/// A number in [0, 1].
fn unit_or(d: &Dict, key: &str, default: f32) -> Result<f32> {
    let x = d.f32_or(key, default)?;
    if !(0.0..=1.0).contains(&x) {
        return Err(d.err(key, &format!("must be in [0, 1], got {x}")));
    }
    Ok(x)
}

/// A number > 0.
fn positive_or(d: &Dict, key: &str, default: f32) -> Result<f32> {
    let x = d.f32_or(key, default)?;
    if x <= 0.0 {
        return Err(d.err(key, &format!("must be > 0, got {x}")));
    }
    Ok(x)
}

/// A colour with every component ≤ 1.
fn reflectance_or(d: &Dict, key: &str, default: Vec3) -> Result<Vec3> {
    let c = d.color_or(key, default)?;
    if c.max_element() > 1.0 {
        return Err(d.err(key, &format!("must be <= 1, got {c}")));
    }
    Ok(c)
}

impl Material {
    pub fn default_diffuse() -> Self {
        Material {
            name: "default".into(),
            bsdf: Bsdf::Lambert {
                albedo: Vec3::splat(0.8),
            },
            emission: Vec3::ZERO,
            emission_two_sided: false,
            alpha: 1.0,
            base_color_texture: None,
            alpha_texture: None,
            roughness_texture: None,
            program: None,
            closure: None,
        }
    }

    pub fn from_dict(name: &str, v: &Value) -> Result<Self> {
        let what = format!("material \"{name}\"");
        if let Some(kind) = v
            .get("type")
            .and_then(Value::as_str)
            .and_then(super::closure::Kind::of)
        {
            return super::closure::from_dict(name, v, kind);
        }
        // the union of keys first (not a dict, unknown key), then the type's own keys
        let d = Dict::new(what.clone(), v, MATERIAL_KEYS)?;
        let ty = d.str_or("type", "diffuse")?;
        let ty = if ty == "lambert" {
            "diffuse".to_string()
        } else {
            ty
        };
        let Some(&(_, keys)) = MATERIAL_TYPES.iter().find(|(t, _)| *t == ty) else {
            let names: Vec<&str> = MATERIAL_TYPES
                .iter()
                .map(|(t, _)| *t)
                .chain(["mix", "add", "transparent"])
                .collect();
            return Err(d.err(
                "type",
                &format!(
                    "'{ty}' is not a material type (one of: {})",
                    names.join(", ")
                ),
            ));
        };
        if let Some(map) = v.as_object() {
            for k in map.keys() {
                if !keys.contains(&k.as_str()) {
                    return Err(invalid!(
                        "{what}: key '{k}' does not apply to a {ty} material (valid keys: {})",
                        keys.join(", ")
                    ));
                }
            }
        }
        let d = Dict::new(what.clone(), v, keys)?;
        let mut template = Template::Diffuse;
        let bsdf = match ty.as_str() {
            "diffuse" => Bsdf::Lambert {
                albedo: reflectance_or(&d, "base_color", Vec3::splat(0.8))?,
            },
            "conductor" => {
                let roughness = unit_or(&d, "roughness", 0.5)?;
                let anisotropic = unit_or(&d, "anisotropic", 0.0)?;
                let fresnel = match (d.has("eta"), d.has("k")) {
                    (false, false) => ConductorFresnel::Schlick {
                        f0: reflectance_or(&d, "base_color", Vec3::splat(0.8))?,
                    },
                    (true, true) => {
                        if d.has("base_color") {
                            return Err(d.err("base_color", "cannot be given with 'eta' and 'k'"));
                        }
                        let eta = d.color_or("eta", Vec3::ONE)?;
                        if eta.min_element() <= 0.0 {
                            return Err(d.err("eta", &format!("must be > 0, got {eta}")));
                        }
                        ConductorFresnel::Complex {
                            eta,
                            k: d.color_or("k", Vec3::ZERO)?,
                        }
                    }
                    (true, false) => return Err(d.err("k", "is required with 'eta'")),
                    (false, true) => return Err(d.err("eta", "is required with 'k'")),
                };
                let multiple_scattering = d.bool_or("multiple_scattering", true)?;
                template = Template::Conductor {
                    roughness,
                    anisotropic,
                    fresnel,
                    multiple_scattering,
                };
                Bsdf::Conductor(Conductor::new(
                    Ggx::from_roughness(roughness, anisotropic),
                    fresnel,
                    multiple_scattering,
                ))
            }
            "dielectric" => {
                let ior = positive_or(&d, "ior", 1.5)?;
                let roughness = unit_or(&d, "roughness", 0.0)?;
                let anisotropic = unit_or(&d, "anisotropic", 0.0)?;
                let thin_walled = d.bool_or("thin_walled", false)?;
                let tint = reflectance_or(&d, "transmission_color", Vec3::ONE)?;
                template = Template::Dielectric {
                    ior,
                    roughness,
                    anisotropic,
                    thin_walled,
                    tint,
                };
                Bsdf::Dielectric(Dielectric::new(
                    ior,
                    Ggx::from_roughness(roughness, anisotropic),
                    thin_walled,
                    tint,
                ))
            }
            _ => {
                let def = PrincipledParams::default();
                let p = PrincipledParams {
                    base_color: reflectance_or(&d, "base_color", def.base_color)?,
                    metallic: unit_or(&d, "metallic", def.metallic)?,
                    roughness: unit_or(&d, "roughness", def.roughness)?,
                    ior: positive_or(&d, "ior", def.ior)?,
                    specular_ior_level: unit_or(&d, "specular_ior_level", def.specular_ior_level)?,
                    transmission: unit_or(&d, "transmission", def.transmission)?,
                    coat: unit_or(&d, "coat", def.coat)?,
                    coat_roughness: unit_or(&d, "coat_roughness", def.coat_roughness)?,
                    coat_ior: positive_or(&d, "coat_ior", def.coat_ior)?,
                    anisotropic: unit_or(&d, "anisotropic", def.anisotropic)?,
                };
                template = Template::Principled(p);
                Bsdf::Principled(Principled::new(&p))
            }
        };
        let program = match (v.get("nodes"), v.get("inputs")) {
            (None, None) => None,
            (nodes, inputs) => {
                let empty = Value::Array(vec![]);
                let program = Program::compile(
                    &what,
                    nodes.unwrap_or(&empty),
                    inputs.unwrap_or(&Value::Null),
                    slots_of(&ty),
                    usize::MAX,
                )?;
                for key in ["base_color_texture", "roughness_texture", "alpha_texture"] {
                    if v.get(key).is_some_and(|x| !x.is_null()) {
                        return Err(invalid!(
                            "{what}: '{key}' cannot be given with a node program (use a tex_image node)"
                        ));
                    }
                }
                let levels = program.has(Slot::Roughness).then(|| {
                    Arc::new(
                        (0..=ROUGHNESS_LEVELS)
                            .map(|k| {
                                template.at_roughness(
                                    (k as f32 / ROUGHNESS_LEVELS as f32)
                                        .max(MIN_TEXTURED_ROUGHNESS),
                                )
                            })
                            .collect(),
                    )
                });
                Some(Arc::new(MaterialProgram {
                    program,
                    template,
                    levels,
                }))
            }
        };
        let mut emission = d.color_or("emission", Vec3::ZERO)?;
        let mut program = program;
        if let Some(p) = &program
            && let Some(c) = p.program.slot_constant(Slot::Emission)
        {
            // a constant emission input is the constant emission (no per-point radiance)
            emission = super::emission::sanitize(c);
            let mut q = (**p).clone();
            q.program.clear(Slot::Emission);
            program = Some(Arc::new(q));
        }
        Material {
            name: name.to_string(),
            bsdf,
            emission,
            emission_two_sided: d.bool_or("emission_two_sided", false)?,
            alpha: unit_or(&d, "alpha", 1.0)?,
            base_color_texture: texture_id(&d, v, "base_color_texture")?,
            alpha_texture: texture_id(&d, v, "alpha_texture")?,
            roughness_texture: None,
            program,
            closure: None,
        }
        .with_roughness_texture(name, v, texture_id(&d, v, "roughness_texture")?)
    }

    /// Prebuild the BSDFs a roughness texture selects from (the same dict at each level).
    fn with_roughness_texture(mut self, name: &str, v: &Value, tex: Option<usize>) -> Result<Self> {
        let Some(tex) = tex else { return Ok(self) };
        let level = |r: f32| -> Result<Bsdf> {
            let mut d = v.clone();
            let m = d.as_object_mut().expect("a material dict is an object");
            m.remove("roughness_texture");
            m.insert(
                "roughness".into(),
                Value::from(r.max(MIN_TEXTURED_ROUGHNESS) as f64),
            );
            Ok(Material::from_dict(name, &d)?.bsdf)
        };
        let levels = (0..=ROUGHNESS_LEVELS)
            .map(|k| level(k as f32 / ROUGHNESS_LEVELS as f32))
            .collect::<Result<Vec<_>>>()?;
        let r0 = v.get("roughness").and_then(Value::as_f64).unwrap_or(0.5) as f32;
        self.bsdf = level(r0)?;
        self.roughness_texture = Some((tex, std::sync::Arc::new(levels)));
        Ok(self)
    }

    /// True if the BSDF is the same at every hit (no texture, program or driven mix; a
    /// program that drives the emission only leaves the BSDF static).
    pub fn is_static(&self) -> bool {
        self.roughness_texture.is_none()
            && self.base_color_texture.is_none()
            && self.program.as_ref().is_none_or(|p| {
                Slot::ALL
                    .iter()
                    .all(|&s| s == Slot::Emission || !p.program.has(s))
            })
            && self.closure.as_ref().is_none_or(|c| !c.is_dynamic())
    }

    /// Emits light: a constant emission > 0, or one a node program drives
    /// ([`Self::has_shaded_emission`]).
    pub fn is_emissive(&self) -> bool {
        self.emission.max_element() > 0.0 || self.has_shaded_emission()
    }

    /// Whether rays may pass through this material (a cut-out). Emissive materials stay
    /// opaque: their light sampling knows nothing of coverage.
    pub fn is_cutout(&self) -> bool {
        !self.is_emissive()
            && (self.alpha < 1.0
                || self.alpha_texture.is_some()
                || self
                    .program
                    .as_ref()
                    .is_some_and(|p| p.program.has(Slot::Alpha))
                || self.closure.as_ref().is_some_and(|c| c.has_transparent()))
    }
}
