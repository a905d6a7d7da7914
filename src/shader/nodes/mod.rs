//! The node set: each node's sockets (names, types, defaults), its parameters parsed from
//! the JSON node dict, and its evaluation. One file per family holds the formulas.

pub mod checker;
pub mod color;
pub mod convert;
pub mod gradient;
pub mod hash;
pub mod magic;
pub mod mapping;
pub mod math;
pub mod noise;
pub mod normal;
pub mod perlin;
pub mod ramp;
pub mod view;
pub mod voronoi;
pub mod wave;
pub mod white_noise;
// textures8: Brick, Blackbody, Wavelength, RGB Curves, Geometry, Object Info
pub mod blackbody;
pub mod brick;
pub mod curves;
pub mod geometry;
pub mod mx_noise;
pub mod object_info;
pub mod wavelength;

use super::{ShadePoint, Ty};
use crate::texture::Texture;
use color::{Blend, ColorMode};
use convert::RangeInterp;
use glam::{Vec3, Vec4};
use gradient::Gradient;
use mapping::MappingType;
use math::{MathOp, VectorOp};
use ramp::RampInterp;
use serde_json::Value;
use voronoi::{Feature, Metric, VoronoiParams};

/// What an unlinked input holds.
#[derive(Clone, Copy, Debug)]
pub enum Default {
    Const(Vec3),
    /// The hit's generated coordinates (procedural textures' default vector).
    Generated,
    /// The hit's UV (image textures' default vector).
    Uv,
    /// The hit's shading normal.
    Normal,
}

const fn f(x: f32) -> Default {
    Default::Const(Vec3::splat(x))
}
const fn c(x: f32, y: f32, z: f32) -> Default {
    Default::Const(Vec3::new(x, y, z))
}

/// An input socket.
#[derive(Clone, Copy, Debug)]
pub struct In {
    pub name: &'static str,
    pub ty: Ty,
    pub default: Default,
}

const fn i(name: &'static str, ty: Ty, default: Default) -> In {
    In { name, ty, default }
}

/// An output socket: names (aliases separated by '|') and type.
pub type Out = (&'static str, Ty);

use Ty::{Color as C, Float as F, Vector as V};

#[derive(Clone, Debug)]
pub enum Node {
    TexCoord,
    Mapping(MappingType),
    Image {
        texture: usize,
    },
    Math {
        op: MathOp,
        clamp: bool,
    },
    VectorMath(VectorOp),
    MixFloat {
        clamp: bool,
    },
    MixVector {
        clamp: bool,
        non_uniform: bool,
    },
    MixColor {
        blend: Blend,
        clamp_factor: bool,
        clamp_result: bool,
    },
    MapRange {
        interp: RangeInterp,
        clamp: bool,
    },
    Clamp {
        range: bool,
    },
    ColorRamp {
        table: Box<[Vec4]>,
        interpolate: bool,
    },
    Invert,
    Gamma,
    BrightContrast,
    HueSaturation,
    SeparateXyz,
    CombineXyz,
    SeparateColor(ColorMode),
    CombineColor(ColorMode),
    Checker,
    Gradient(Gradient),
    Noise {
        dims: u8,
        normalize: bool,
    },
    Voronoi {
        feature: Feature,
        metric: Metric,
        dims: u8,
        normalize: bool,
    },
    WhiteNoise {
        dims: u8,
    },
    NormalMap {
        world: bool,
    },
    /// The mesh's colour attribute (Blender's Color Attribute and Attribute nodes).
    ColorAttribute,
    /// View-dependent ([`view`]): Fresnel and Layer Weight.
    Fresnel,
    LayerWeight,
    /// Light Path: the kind of the ray that found the point.
    LightPath,
    Wave {
        kind: wave::WaveKind,
        profile: wave::Profile,
    },
    Magic {
        depth: i32,
    },
    /// Evaluated by the program (it re-runs the height's ops at shifted points).
    Bump {
        invert: bool,
    },
    Brick(brick::BrickShape),
    Blackbody,
    Wavelength,
    RgbCurves(Box<curves::CurveTable>),
    /// Geometry ([`geometry::GEOMETRY_OUTPUTS`]).
    Geometry,
    /// The material's pass index is the material's (fixed when the program is made).
    ObjectInfo {
        material_index: f32,
    },
    /// MaterialX colour / vector noise (`noise2d`, `noise3d`, `fractal3d`).
    MxNoise {
        dims: u8,
        octaves: u32,
    },
}

/// Node types by their JSON name (Blender's node, snake case).
pub const NODE_TYPES: &[&str] = &[
    "fresnel",
    "layer_weight",
    "light_path",
    "value",
    "rgb",
    "tex_coord",
    "mapping",
    "tex_image",
    "math",
    "vector_math",
    "mix",
    "map_range",
    "clamp",
    "color_ramp",
    "invert",
    "gamma",
    "bright_contrast",
    "hue_saturation",
    "separate_xyz",
    "combine_xyz",
    "separate_color",
    "combine_color",
    "tex_checker",
    "tex_gradient",
    "tex_noise",
    "tex_voronoi",
    "tex_white_noise",
    "normal_map",
    "bump",
    "color_attribute",
    "tex_wave",
    "tex_magic",
    "tex_brick",
    "blackbody",
    "wavelength",
    "rgb_curves",
    "geometry",
    "object_info",
    "mx_noise",
];

/// A parameter of a node dict, by key.
pub struct Params<'a> {
    pub what: &'a str,
    pub v: &'a Value,
}

impl Params<'_> {
    fn str_or(&self, key: &str, default: &str) -> crate::Result<String> {
        match self.v.get(key) {
            None | Some(Value::Null) => Ok(default.to_string()),
            Some(Value::String(s)) => Ok(s.clone()),
            Some(_) => Err(crate::invalid!("{}: '{key}' must be a string", self.what)),
        }
    }
    fn bool_or(&self, key: &str, default: bool) -> crate::Result<bool> {
        match self.v.get(key) {
            None | Some(Value::Null) => Ok(default),
            Some(Value::Bool(b)) => Ok(*b),
            Some(_) => Err(crate::invalid!(
                "{}: '{key}' must be true or false",
                self.what
            )),
        }
    }
    fn choice<T>(
        &self,
        key: &str,
        default: &str,
        parse: impl Fn(&str) -> Option<T>,
        names: &str,
    ) -> crate::Result<T> {
        let s = self.str_or(key, default)?;
        parse(&s)
            .ok_or_else(|| crate::invalid!("{}: '{key}' is '{s}', not one of: {names}", self.what))
    }
    fn dims(&self, default: &str) -> crate::Result<u8> {
        let s = self.str_or("dimensions", default)?;
        match s.to_ascii_uppercase().as_str() {
            "1D" => Ok(1),
            "2D" => Ok(2),
            "3D" => Ok(3),
            "4D" => Ok(4),
            _ => Err(crate::invalid!(
                "{}: 'dimensions' is '{s}', not one of: 1D, 2D, 3D, 4D",
                self.what
            )),
        }
    }
}

/// Keys of a node dict besides its parameters.
pub const NODE_COMMON_KEYS: &[&str] = &["type", "inputs", "name"];

impl Node {
    /// Parse a node of type `ty` (not `value` / `rgb`, which are constants); returns the
    /// node and its parameter keys (for the unknown-key check).
    pub fn parse(
        ty: &str,
        p: &Params,
        n_textures: usize,
    ) -> crate::Result<(Node, &'static [&'static str])> {
        let what = p.what;
        Ok(match ty {
            "tex_coord" => (Node::TexCoord, &[]),
            "mapping" => (
                Node::Mapping(p.choice(
                    "vector_type",
                    "point",
                    MappingType::parse,
                    "point, texture, vector, normal",
                )?),
                &["vector_type"],
            ),
            "tex_image" => {
                let t = p.v.get("texture").and_then(Value::as_u64).ok_or_else(|| {
                    crate::invalid!("{what}: 'texture' must be a texture id (add_texture)")
                })? as usize;
                if t >= n_textures {
                    return Err(crate::invalid!(
                        "{what}: texture id {t} does not exist ({n_textures} textures)"
                    ));
                }
                (Node::Image { texture: t }, &["texture"])
            }
            "math" => (
                Node::Math {
                    op: p.choice("operation", "add", MathOp::parse, &MathOp::NAMES.join(", "))?,
                    clamp: p.bool_or("use_clamp", false)?,
                },
                &["operation", "use_clamp"],
            ),
            "vector_math" => (
                Node::VectorMath(p.choice(
                    "operation",
                    "add",
                    VectorOp::parse,
                    &VectorOp::NAMES.join(", "),
                )?),
                &["operation"],
            ),
            "mix" => {
                let dt = p.str_or("data_type", "float")?.to_ascii_lowercase();
                let node = match dt.as_str() {
                    "float" => Node::MixFloat {
                        clamp: p.bool_or("clamp_factor", true)?,
                    },
                    "vector" => Node::MixVector {
                        clamp: p.bool_or("clamp_factor", true)?,
                        non_uniform: p
                            .str_or("factor_mode", "uniform")?
                            .eq_ignore_ascii_case("non_uniform"),
                    },
                    "rgba" | "color" => Node::MixColor {
                        blend: p.choice(
                            "blend_type",
                            "mix",
                            Blend::parse,
                            &Blend::NAMES.join(", "),
                        )?,
                        clamp_factor: p.bool_or("clamp_factor", true)?,
                        clamp_result: p.bool_or("clamp_result", false)?,
                    },
                    o => {
                        return Err(crate::invalid!(
                            "{what}: 'data_type' is '{o}', not one of: float, vector, rgba"
                        ));
                    }
                };
                (
                    node,
                    &[
                        "data_type",
                        "clamp_factor",
                        "clamp_result",
                        "blend_type",
                        "factor_mode",
                    ],
                )
            }
            "map_range" => (
                Node::MapRange {
                    interp: p.choice(
                        "interpolation_type",
                        "linear",
                        RangeInterp::parse,
                        "linear, stepped, smoothstep, smootherstep",
                    )?,
                    clamp: p.bool_or("clamp", true)?,
                },
                &["interpolation_type", "clamp", "data_type"],
            ),
            "clamp" => (
                Node::Clamp {
                    range: p
                        .str_or("clamp_type", "minmax")?
                        .eq_ignore_ascii_case("range"),
                },
                &["clamp_type"],
            ),
            "color_ramp" => {
                let interp = p.choice(
                    "interpolation",
                    "linear",
                    RampInterp::parse,
                    "linear, constant, ease",
                )?;
                let stops = parse_stops(what, p.v.get("elements"))?;
                (
                    Node::ColorRamp {
                        table: ramp::bake(&stops, interp).into_boxed_slice(),
                        interpolate: interp != RampInterp::Constant,
                    },
                    &["interpolation", "elements"],
                )
            }
            "invert" => (Node::Invert, &[]),
            "gamma" => (Node::Gamma, &[]),
            "bright_contrast" => (Node::BrightContrast, &[]),
            "hue_saturation" => (Node::HueSaturation, &[]),
            "separate_xyz" => (Node::SeparateXyz, &[]),
            "combine_xyz" => (Node::CombineXyz, &[]),
            "separate_color" => (
                Node::SeparateColor(p.choice("mode", "rgb", ColorMode::parse, "rgb, hsv, hsl")?),
                &["mode"],
            ),
            "combine_color" => (
                Node::CombineColor(p.choice("mode", "rgb", ColorMode::parse, "rgb, hsv, hsl")?),
                &["mode"],
            ),
            "tex_checker" => (Node::Checker, &[]),
            "tex_gradient" => (
                Node::Gradient(p.choice(
                    "gradient_type",
                    "linear",
                    Gradient::parse,
                    "linear, quadratic, easing, diagonal, radial, quadratic_sphere, spherical",
                )?),
                &["gradient_type"],
            ),
            "tex_noise" => {
                let nt = p.str_or("noise_type", "fbm")?;
                if !nt.eq_ignore_ascii_case("fbm") {
                    return Err(crate::invalid!(
                        "{what}: 'noise_type' '{nt}' is not supported (only fbm)"
                    ));
                }
                (
                    Node::Noise {
                        dims: p.dims("3D")?,
                        normalize: p.bool_or("normalize", true)?,
                    },
                    &["dimensions", "normalize", "noise_type"],
                )
            }
            "tex_voronoi" => {
                let dims = p.dims("3D")?;
                if !(2..=3).contains(&dims) {
                    return Err(crate::invalid!(
                        "{what}: Voronoi in {dims}D is not supported (2D, 3D)"
                    ));
                }
                (
                    Node::Voronoi {
                        feature: p.choice("feature", "f1", Feature::parse, "f1, f2")?,
                        metric: p.choice(
                            "distance",
                            "euclidean",
                            Metric::parse,
                            "euclidean, manhattan, chebychev",
                        )?,
                        dims,
                        normalize: p.bool_or("normalize", false)?,
                    },
                    &["dimensions", "feature", "distance", "normalize"],
                )
            }
            "tex_white_noise" => (
                Node::WhiteNoise {
                    dims: p.dims("3D")?,
                },
                &["dimensions"],
            ),
            "color_attribute" => (Node::ColorAttribute, &["attribute_name"]),
            "fresnel" => (Node::Fresnel, &[]),
            "layer_weight" => (Node::LayerWeight, &[]),
            "light_path" => (Node::LightPath, &[]),
            "tex_magic" => {
                let depth = match p.v.get("turbulence_depth") {
                    None | Some(Value::Null) => 2,
                    Some(v) => v.as_i64().filter(|d| (0..=10).contains(d)).ok_or_else(|| {
                        crate::invalid!("{what}: 'turbulence_depth' must be an integer in 0..=10")
                    })? as i32,
                };
                (Node::Magic { depth }, &["turbulence_depth"])
            }
            "tex_wave" => {
                let bad =
                    |k: &str, v: &str| crate::invalid!("{what}: '{k}' '{v}' is not supported");
                let dir = |k: &str, d: &str, last: &str| -> crate::Result<u8> {
                    let v = p.str_or(k, d)?;
                    wave::axis(&v, last).ok_or_else(|| bad(k, &v))
                };
                let ty = p.str_or("wave_type", "bands")?.to_ascii_lowercase();
                let kind = match ty.as_str() {
                    "bands" => wave::WaveKind::Bands(dir("bands_direction", "x", "diagonal")?),
                    "rings" => wave::WaveKind::Rings(dir("rings_direction", "x", "spherical")?),
                    o => return Err(bad("wave_type", o)),
                };
                (
                    Node::Wave {
                        kind,
                        profile: p.choice(
                            "wave_profile",
                            "sin",
                            wave::Profile::parse,
                            "sin, saw, tri",
                        )?,
                    },
                    &[
                        "wave_type",
                        "bands_direction",
                        "rings_direction",
                        "wave_profile",
                    ],
                )
            }
            "normal_map" => {
                let space = p.str_or("space", "tangent")?.to_ascii_lowercase();
                let world = match space.as_str() {
                    "tangent" => false,
                    "world" => true,
                    o => {
                        return Err(crate::invalid!(
                            "{what}: 'space' '{o}' is not supported (tangent, world)"
                        ));
                    }
                };
                (Node::NormalMap { world }, &["space", "uv_map"])
            }
            "bump" => (
                Node::Bump {
                    invert: p.bool_or("invert", false)?,
                },
                &["invert"],
            ),
            "tex_brick" => (brick::parse(p)?, brick::KEYS),
            "blackbody" => (Node::Blackbody, &[]),
            "wavelength" => (Node::Wavelength, &[]),
            "rgb_curves" => (curves::parse(p)?, curves::KEYS),
            "geometry" => (Node::Geometry, &[]),
            "mx_noise" => {
                let dims = p.dims("3D")?;
                let octaves = match p.v.get("octaves") {
                    None | Some(Value::Null) => 1,
                    Some(v) => v.as_u64().filter(|o| (1..=32).contains(o)).ok_or_else(|| {
                        crate::invalid!("{what}: 'octaves' must be an integer in 1..=32")
                    })? as u32,
                };
                if !(2..=3).contains(&dims) || (dims == 2 && octaves > 1) {
                    return Err(crate::invalid!(
                        "{what}: MaterialX noise is 2D (one octave) or 3D"
                    ));
                }
                (Node::MxNoise { dims, octaves }, &["dimensions", "octaves"])
            }
            "object_info" => {
                let m = match p.v.get("material_index") {
                    None | Some(Value::Null) => 0.0,
                    Some(v) => v.as_f64().filter(|x| x.is_finite()).ok_or_else(|| {
                        crate::invalid!("{what}: 'material_index' must be a number")
                    })? as f32,
                };
                (Node::ObjectInfo { material_index: m }, &["material_index"])
            }
            o => {
                return Err(crate::invalid!(
                    "{what}: '{o}' is not a node type (one of: {})",
                    NODE_TYPES.join(", ")
                ));
            }
        })
    }

    /// Input sockets, in evaluation order.
    pub fn inputs(&self) -> Vec<In> {
        match self {
            Node::TexCoord => vec![],
            Node::Mapping(_) => vec![
                i("vector", V, f(0.0)),
                i("location", V, f(0.0)),
                i("rotation", V, f(0.0)),
                i("scale", V, f(1.0)),
            ],
            Node::Image { .. } => vec![i("vector", V, Default::Uv)],
            Node::Math { .. } => vec![
                i("value", F, f(0.5)),
                i("value_001", F, f(0.5)),
                i("value_002", F, f(0.5)),
            ],
            Node::VectorMath(_) => vec![
                i("vector", V, f(0.0)),
                i("vector_001", V, f(0.0)),
                i("vector_002", V, f(0.0)),
                i("scale", F, f(1.0)),
            ],
            Node::MixFloat { .. } => {
                vec![i("factor", F, f(0.5)), i("a", F, f(0.0)), i("b", F, f(0.0))]
            }
            Node::MixVector { non_uniform, .. } => vec![
                i("factor", if *non_uniform { V } else { F }, f(0.5)),
                i("a", V, f(0.0)),
                i("b", V, f(0.0)),
            ],
            Node::MixColor { .. } => vec![
                i("factor", F, f(0.5)),
                i("a", C, c(0.5, 0.5, 0.5)),
                i("b", C, c(0.5, 0.5, 0.5)),
            ],
            Node::MapRange { .. } => vec![
                i("value", F, f(1.0)),
                i("from_min", F, f(0.0)),
                i("from_max", F, f(1.0)),
                i("to_min", F, f(0.0)),
                i("to_max", F, f(1.0)),
                i("steps", F, f(4.0)),
            ],
            Node::Clamp { .. } => vec![
                i("value", F, f(1.0)),
                i("min", F, f(0.0)),
                i("max", F, f(1.0)),
            ],
            Node::ColorRamp { .. } => vec![i("fac", F, f(0.5))],
            Node::Invert => vec![i("fac", F, f(1.0)), i("color", C, c(0.0, 0.0, 0.0))],
            Node::Gamma => vec![i("color", C, f(1.0)), i("gamma", F, f(1.0))],
            Node::BrightContrast => vec![
                i("color", C, f(1.0)),
                i("bright", F, f(0.0)),
                i("contrast", F, f(0.0)),
            ],
            Node::HueSaturation => vec![
                i("hue", F, f(0.5)),
                i("saturation", F, f(1.0)),
                i("value", F, f(1.0)),
                i("fac", F, f(1.0)),
                i("color", C, c(0.8, 0.8, 0.8)),
            ],
            Node::SeparateXyz => vec![i("vector", V, f(0.0))],
            Node::CombineXyz => vec![i("x", F, f(0.0)), i("y", F, f(0.0)), i("z", F, f(0.0))],
            Node::SeparateColor(_) => vec![i("color", C, c(0.8, 0.8, 0.8))],
            Node::CombineColor(_) => vec![
                i("red", F, f(0.0)),
                i("green", F, f(0.0)),
                i("blue", F, f(0.0)),
            ],
            Node::Checker => vec![
                i("vector", V, Default::Generated),
                i("color1", C, c(0.8, 0.8, 0.8)),
                i("color2", C, c(0.2, 0.2, 0.2)),
                i("scale", F, f(5.0)),
            ],
            Node::Gradient(_) => vec![i("vector", V, Default::Generated)],
            Node::Noise { .. } => vec![
                i("vector", V, Default::Generated),
                i("w", F, f(0.0)),
                i("scale", F, f(5.0)),
                i("detail", F, f(2.0)),
                i("roughness", F, f(0.5)),
                i("lacunarity", F, f(2.0)),
                i("distortion", F, f(0.0)),
            ],
            Node::Voronoi { .. } => vec![
                i("vector", V, Default::Generated),
                i("scale", F, f(5.0)),
                i("detail", F, f(0.0)),
                i("roughness", F, f(0.5)),
                i("lacunarity", F, f(2.0)),
                i("randomness", F, f(1.0)),
            ],
            Node::WhiteNoise { .. } => vec![i("vector", V, Default::Generated), i("w", F, f(0.0))],
            Node::NormalMap { .. } => {
                vec![i("strength", F, f(1.0)), i("color", C, c(0.5, 0.5, 1.0))]
            }
            Node::ColorAttribute => vec![],
            Node::Fresnel => vec![i("ior", F, f(1.5)), i("normal", V, Default::Normal)],
            Node::LayerWeight => vec![i("blend", F, f(0.5)), i("normal", V, Default::Normal)],
            Node::LightPath => vec![],
            Node::Magic { .. } => vec![
                i("vector", V, Default::Generated),
                i("scale", F, f(5.0)),
                i("distortion", F, f(1.0)),
            ],
            Node::Wave { .. } => vec![
                i("vector", V, Default::Generated),
                i("scale", F, f(5.0)),
                i("distortion", F, f(0.0)),
                i("detail", F, f(2.0)),
                i("detail_scale", F, f(1.0)),
                i("detail_roughness", F, f(0.5)),
                i("phase_offset", F, f(0.0)),
            ],
            Node::Bump { .. } => vec![
                i("strength", F, f(1.0)),
                i("distance", F, f(1.0)),
                i("height", F, f(1.0)),
                i("normal", V, Default::Normal),
                i("filter_width", F, f(0.1)),
            ],
            Node::Brick(_) => vec![
                i("vector", V, Default::Generated),
                i("color1", C, c(0.8, 0.8, 0.8)),
                i("color2", C, c(0.2, 0.2, 0.2)),
                i("mortar", C, c(0.0, 0.0, 0.0)),
                i("scale", F, f(5.0)),
                i("mortar_size", F, f(0.02)),
                i("mortar_smooth", F, f(0.1)),
                i("bias", F, f(0.0)),
                i("brick_width", F, f(0.5)),
                i("row_height", F, f(0.25)),
            ],
            Node::Blackbody => vec![i("temperature", F, f(1500.0))],
            Node::Wavelength => vec![i("wavelength", F, f(500.0))],
            Node::RgbCurves(_) => vec![i("fac", F, f(1.0)), i("color", C, f(1.0))],
            Node::Geometry | Node::ObjectInfo { .. } => vec![],
            Node::MxNoise { .. } => vec![
                i("vector", V, Default::Uv),
                i("amplitude", V, f(1.0)),
                i("pivot", F, f(0.0)),
                i("lacunarity", F, f(2.0)),
                i("diminish", F, f(0.5)),
            ],
        }
    }

    /// Output sockets.
    pub fn outputs(&self) -> &'static [Out] {
        match self {
            Node::TexCoord => &geometry::TEX_COORD_OUTPUTS,
            Node::Mapping(_) => &[("vector", V)],
            Node::Image { .. } => &[("color", C), ("alpha", F)],
            Node::Math { .. } => &[("value", F)],
            Node::VectorMath(_) => &[("vector", V), ("value", F)],
            Node::MixFloat { .. } => &[("result", F)],
            Node::MixVector { .. } => &[("result", V)],
            Node::MixColor { .. } => &[("result", C)],
            Node::MapRange { .. } => &[("result", F)],
            Node::Clamp { .. } => &[("result", F)],
            Node::ColorRamp { .. } => &[("color", C), ("alpha", F)],
            Node::Invert | Node::Gamma | Node::BrightContrast | Node::HueSaturation => {
                &[("color", C)]
            }
            Node::SeparateXyz => &[("x", F), ("y", F), ("z", F)],
            Node::CombineXyz => &[("vector", V)],
            Node::SeparateColor(_) => &[
                ("red|hue", F),
                ("green|saturation", F),
                ("blue|value|lightness", F),
            ],
            Node::CombineColor(_) => &[("color", C)],
            Node::Checker | Node::Gradient(_) => &[("color", C), ("fac", F)],
            Node::Noise { .. } => &[("fac", F), ("color", C)],
            Node::Voronoi { .. } => &[("distance", F), ("color", C), ("position", V)],
            Node::WhiteNoise { .. } => &[("value", F), ("color", C)],
            Node::NormalMap { .. } | Node::Bump { .. } => &[("normal", V)],
            Node::ColorAttribute => &[("color", C), ("vector", V), ("fac", F), ("alpha", F)],
            Node::Fresnel => &[("fac", F)],
            Node::LayerWeight => &[("fresnel", F), ("facing", F)],
            Node::LightPath => &view::LIGHT_PATH_OUTPUTS,
            Node::Wave { .. } | Node::Magic { .. } => &[("color", C), ("fac", F)],
            Node::Brick(_) => &[("color", C), ("fac", F)],
            Node::Blackbody | Node::Wavelength | Node::RgbCurves(_) => &[("color", C)],
            Node::MxNoise { .. } => &[("color", C), ("vector", V)],
            Node::Geometry => &geometry::GEOMETRY_OUTPUTS,
            Node::ObjectInfo { .. } => &[
                ("location", V),
                ("color", C),
                ("alpha", F),
                ("object_index", F),
                ("material_index", F),
                ("random", F),
            ],
        }
    }

    /// Evaluate: `x` holds the inputs (floats in `.x`), `o` receives the outputs (floats
    /// splatted); `used` is a bit mask of the outputs read later.
    #[inline]
    pub fn eval(
        &self,
        x: &[Vec3],
        sp: &ShadePoint,
        textures: &[std::sync::Arc<Texture>],
        used: u32,
        o: &mut [Vec3],
    ) {
        let s = Vec3::splat;
        match self {
            Node::TexCoord => geometry::tex_coord(sp, used, o),
            Node::Mapping(t) => o[0] = mapping::mapping(*t, x[0], x[1], x[2], x[3]),
            Node::Image { texture } => {
                let t = &textures[*texture];
                let uv = x[0].truncate();
                o[0] = t.eval(uv);
                if used & 2 != 0 {
                    o[1] = s(t.eval_alpha(uv));
                }
            }
            Node::Math { op, clamp } => {
                let r = math::math(*op, x[0].x, x[1].x, x[2].x);
                o[0] = s(if *clamp { r.clamp(0.0, 1.0) } else { r });
            }
            Node::VectorMath(op) => {
                let (v, val) = math::vector_math(*op, x[0], x[1], x[2], x[3].x);
                o[0] = v;
                o[1] = s(val);
            }
            Node::MixFloat { clamp } => {
                let t = if *clamp {
                    x[0].x.clamp(0.0, 1.0)
                } else {
                    x[0].x
                };
                o[0] = s(x[1].x + (x[2].x - x[1].x) * t);
            }
            Node::MixVector { clamp, .. } => {
                let t = if *clamp {
                    x[0].clamp(Vec3::ZERO, Vec3::ONE)
                } else {
                    x[0]
                };
                o[0] = x[1] + (x[2] - x[1]) * t;
            }
            Node::MixColor {
                blend,
                clamp_factor,
                clamp_result,
            } => {
                let t = if *clamp_factor {
                    x[0].x.clamp(0.0, 1.0)
                } else {
                    x[0].x
                };
                let r = color::blend(*blend, t, x[1], x[2]);
                o[0] = if *clamp_result {
                    r.clamp(Vec3::ZERO, Vec3::ONE)
                } else {
                    r
                };
            }
            Node::MapRange { interp, clamp } => {
                o[0] = s(convert::map_range(
                    *interp, *clamp, x[0].x, x[1].x, x[2].x, x[3].x, x[4].x, x[5].x,
                ))
            }
            Node::Clamp { range } => o[0] = s(convert::clamp(x[0].x, x[1].x, x[2].x, *range)),
            Node::ColorRamp { table, interpolate } => {
                let r = ramp::lookup(table, x[0].x, *interpolate);
                o[0] = r.truncate();
                o[1] = s(r.w);
            }
            Node::Invert => o[0] = color::invert(x[0].x, x[1]),
            Node::Gamma => o[0] = color::gamma(x[0], x[1].x),
            Node::BrightContrast => o[0] = color::bright_contrast(x[0], x[1].x, x[2].x),
            Node::HueSaturation => {
                o[0] = color::hue_saturation(x[0].x, x[1].x, x[2].x, x[3].x, x[4])
            }
            Node::SeparateXyz => {
                let v = convert::identity(x[0]);
                (o[0], o[1], o[2]) = (s(v.x), s(v.y), s(v.z));
            }
            Node::CombineXyz => o[0] = Vec3::new(x[0].x, x[1].x, x[2].x),
            Node::SeparateColor(m) => {
                let v = m.separate(x[0]);
                (o[0], o[1], o[2]) = (s(v.x), s(v.y), s(v.z));
            }
            Node::CombineColor(m) => o[0] = m.combine(Vec3::new(x[0].x, x[1].x, x[2].x)),
            Node::Checker => {
                let k = checker::checker(x[0] * x[3].x);
                o[0] = if k == 1.0 { x[1] } else { x[2] };
                o[1] = s(k);
            }
            Node::Gradient(g) => {
                let k = gradient::gradient(*g, x[0]);
                (o[0], o[1]) = (s(k), s(k));
            }
            Node::Noise { dims, normalize } => {
                let scale = x[2].x;
                let n = noise::NoiseParams {
                    detail: x[3].x.clamp(0.0, 15.0),
                    roughness: x[4].x.max(0.0),
                    lacunarity: x[5].x,
                    distortion: x[6].x,
                    normalize: *normalize,
                };
                let (v, col) =
                    noise::noise_texture(*dims, x[0] * scale, x[1].x * scale, &n, used & 2 != 0);
                (o[0], o[1]) = (s(v), col);
            }
            Node::Voronoi {
                feature,
                metric,
                dims,
                normalize,
            } => {
                let p = VoronoiParams {
                    feature: *feature,
                    metric: *metric,
                    dims: *dims,
                    scale: x[1].x,
                    detail: x[2].x.clamp(0.0, 15.0),
                    roughness: x[3].x.clamp(0.0, 1.0),
                    lacunarity: x[4].x,
                    randomness: x[5].x.clamp(0.0, 1.0),
                    normalize: *normalize,
                };
                let cell = voronoi::voronoi(&p, x[0] * p.scale);
                (o[0], o[1], o[2]) = (s(cell.distance), cell.color, cell.position);
            }
            Node::WhiteNoise { dims } => {
                let (v, col) = white_noise::white_noise(*dims, x[0], x[1].x);
                (o[0], o[1]) = (s(v), col);
            }
            Node::NormalMap { world } => o[0] = normal::normal_map(*world, x[0].x, x[1], sp),
            Node::Magic { depth } => {
                let c = magic::magic(x[0], x[1].x, *depth, x[2].x);
                (o[0], o[1]) = (c, s(c.element_sum() / 3.0));
            }
            Node::Wave { kind, profile } => {
                let w = wave::WaveParams {
                    kind: *kind,
                    profile: *profile,
                    distortion: x[2].x,
                    detail: x[3].x,
                    detail_scale: x[4].x,
                    detail_roughness: x[5].x,
                    phase: x[6].x,
                };
                let v = wave::wave(&w, x[0] * x[1].x);
                (o[0], o[1]) = (s(v), s(v));
            }
            Node::ColorAttribute => {
                let c = sp.color;
                o[0] = c;
                o[1] = c;
                o[2] = s(0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z);
                o[3] = s(1.0);
            }
            Node::Fresnel => o[0] = s(view::fresnel(x[0].x, x[1], sp)),
            Node::LayerWeight => {
                let (f, facing) = view::layer_weight(x[0].x, x[1], sp);
                (o[0], o[1]) = (s(f), s(facing));
            }
            Node::LightPath => {
                for (k, v) in view::light_path(sp).into_iter().enumerate() {
                    o[k] = s(v);
                }
            }
            // the program evaluates Bump itself (it needs the height at shifted points)
            Node::Bump { .. } => o[0] = x[3],
            Node::Brick(shape) => {
                let b = brick::BrickInputs {
                    mortar_size: x[5].x,
                    mortar_smooth: x[6].x,
                    bias: x[7].x,
                    brick_width: x[8].x,
                    row_height: x[9].x,
                };
                let (tint, mortar) = brick::brick(x[0] * x[4].x, shape, &b);
                o[0] = brick::brick_color(tint, mortar, x[1], x[2], x[3]);
                o[1] = s(mortar);
            }
            Node::Blackbody => o[0] = blackbody::blackbody(x[0].x),
            Node::Wavelength => o[0] = wavelength::wavelength(x[0].x),
            Node::RgbCurves(t) => o[0] = t.apply(x[0].x, x[1]),
            Node::MxNoise { dims, octaves } => {
                let n = match (dims, octaves) {
                    (2, _) => mx_noise::perlin_vec3_2d(x[0].x, x[0].y),
                    (_, 1) => mx_noise::perlin_vec3_3d(x[0]),
                    _ => mx_noise::fractal_vec3(x[0], *octaves, x[3].x, x[4].x),
                };
                o[0] = n * x[1] + s(x[2].x);
                o[1] = o[0];
            }
            Node::Geometry => geometry::geometry(sp, o),
            Node::ObjectInfo { material_index } => {
                let oi = &sp.object_info;
                o[0] = oi.location;
                o[1] = oi.color;
                o[2] = s(oi.alpha);
                o[3] = s(oi.object_index);
                o[4] = s(*material_index);
                o[5] = s(oi.random);
            }
        }
    }
}

/// Color Ramp stops: `[[position, [r, g, b, a]], …]` (alpha optional), sorted by position.
fn parse_stops(what: &str, v: Option<&Value>) -> crate::Result<Vec<(f32, Vec4)>> {
    let err = || {
        crate::invalid!("{what}: 'elements' must be a non-empty list of [position, [r, g, b(, a)]]")
    };
    let list = v
        .and_then(Value::as_array)
        .filter(|l| !l.is_empty())
        .ok_or_else(err)?;
    let mut stops = Vec::with_capacity(list.len());
    for e in list {
        let e = e.as_array().filter(|e| e.len() == 2).ok_or_else(err)?;
        let pos = e[0].as_f64().ok_or_else(err)? as f32;
        let col: Vec<f32> = e[1]
            .as_array()
            .ok_or_else(err)?
            .iter()
            .map(|x| x.as_f64().map(|x| x as f32))
            .collect::<Option<_>>()
            .ok_or_else(err)?;
        let c = match col.len() {
            3 => Vec4::new(col[0], col[1], col[2], 1.0),
            4 => Vec4::new(col[0], col[1], col[2], col[3]),
            _ => return Err(err()),
        };
        if !pos.is_finite() || !c.is_finite() {
            return Err(err());
        }
        stops.push((pos, c));
    }
    stops.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(stops)
}
