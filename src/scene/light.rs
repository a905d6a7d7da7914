//! Light descriptions as given by the user (world space, f64 transforms).

use super::dict::Dict;
use crate::{Result, invalid};
use glam::{DMat4, DVec3, Vec3};
use serde_json::Value;

pub const LIGHT_KEYS: &[&str] = &[
    "type",
    "position",
    "intensity",
    "radiance",
    "radius",
    "transform",
    "width",
    "height",
    "two_sided",
    "cone_angle",
    "blend",
    "direction",
    "irradiance",
    "angle",
];

#[derive(Clone, Debug)]
pub enum LightDesc {
    /// Intensity in W/sr.
    Point { position: DVec3, intensity: Vec3 },
    /// Uniformly emitting sphere of the given radiance.
    Sphere {
        position: DVec3,
        radius: f64,
        radiance: Vec3,
    },
    /// Rectangle centred in local XY, emitting toward local −Z.
    Rect {
        transform: DMat4,
        width: f64,
        height: f64,
        radiance: Vec3,
        two_sided: bool,
    },
    /// Disk centred in local XY, emitting toward local −Z.
    Disk {
        transform: DMat4,
        radius: f64,
        radiance: Vec3,
        two_sided: bool,
    },
    /// Spot at the transform's origin shining along local −Z; intensity (W/sr)
    /// on the axis; `cone_angle` half-angle (radians); `blend` in [0, 1]; `radius` only
    /// softens its falloff (Soft Falloff; it is lit as a point).
    Spot {
        transform: DMat4,
        intensity: Vec3,
        cone_angle: f64,
        blend: f64,
        radius: f64,
    },
    /// Sun: light travels along `direction`; irradiance W/m²; `angle` = angular diameter (radians).
    Distant {
        direction: DVec3,
        irradiance: Vec3,
        angle: f64,
    },
}

impl LightDesc {
    pub fn from_dict(name: &str, v: &Value) -> Result<Self> {
        let d = Dict::new(format!("light \"{name}\""), v, LIGHT_KEYS)?;
        let ty = d.str_or("type", "")?;
        let pos = |d: &Dict| -> Result<DVec3> {
            d.dvec3_opt("position")?
                .ok_or_else(|| d.err("position", "is required"))
        };
        let only = |d: &Dict, keys: &[&str]| -> Result<()> {
            for k in LIGHT_KEYS {
                if d.has(k) && !keys.contains(k) && *k != "type" {
                    return Err(d.err(k, &format!("does not apply to a {ty} light")));
                }
            }
            Ok(())
        };
        match ty.as_str() {
            "point" => {
                only(&d, &["position", "intensity"])?;
                Ok(LightDesc::Point {
                    position: pos(&d)?,
                    intensity: d.color_or("intensity", Vec3::ONE)?,
                })
            }
            "sphere" => {
                only(&d, &["position", "radius", "radiance", "intensity"])?;
                let radius = d.nonneg_or("radius", 0.0)? as f64;
                let position = pos(&d)?;
                if d.has("radiance") && d.has("intensity") {
                    return Err(invalid!(
                        "{}: give 'radiance' or 'intensity', not both",
                        d.what()
                    ));
                }
                if radius == 0.0 {
                    if d.has("radiance") {
                        return Err(d.err("radius", "is 0: give 'intensity' for a point light"));
                    }
                    return Ok(LightDesc::Point {
                        position,
                        intensity: d.color_or("intensity", Vec3::ONE)?,
                    });
                }
                let radiance = if d.has("intensity") {
                    d.color_or("intensity", Vec3::ONE)?
                        / (std::f32::consts::PI * (radius * radius) as f32)
                } else {
                    d.color_or("radiance", Vec3::ONE)?
                };
                Ok(LightDesc::Sphere {
                    position,
                    radius,
                    radiance,
                })
            }
            "rect" => {
                only(
                    &d,
                    &["transform", "width", "height", "radiance", "two_sided"],
                )?;
                let width = d.nonneg_or("width", 1.0)? as f64;
                let height = d.nonneg_or("height", 1.0)? as f64;
                Ok(LightDesc::Rect {
                    transform: d.mat4_opt("transform")?.unwrap_or(DMat4::IDENTITY),
                    width,
                    height,
                    radiance: d.color_or("radiance", Vec3::ONE)?,
                    two_sided: d.bool_or("two_sided", false)?,
                })
            }
            "disk" => {
                only(&d, &["transform", "radius", "radiance", "two_sided"])?;
                Ok(LightDesc::Disk {
                    transform: d.mat4_opt("transform")?.unwrap_or(DMat4::IDENTITY),
                    radius: d.nonneg_or("radius", 0.5)? as f64,
                    radiance: d.color_or("radiance", Vec3::ONE)?,
                    two_sided: d.bool_or("two_sided", false)?,
                })
            }
            "spot" => {
                only(
                    &d,
                    &["transform", "intensity", "cone_angle", "blend", "radius"],
                )?;
                let cone = d.nonneg_or("cone_angle", 45.0)? as f64;
                if !(cone > 0.0 && cone <= 180.0) {
                    return Err(d.err(
                        "cone_angle",
                        &format!("must be a half-angle in (0, 180] degrees, got {cone}"),
                    ));
                }
                let blend = d.nonneg_or("blend", 0.15)? as f64;
                if blend > 1.0 {
                    return Err(d.err("blend", &format!("must be in [0, 1], got {blend}")));
                }
                Ok(LightDesc::Spot {
                    transform: d.mat4_opt("transform")?.unwrap_or(DMat4::IDENTITY),
                    intensity: d.color_or("intensity", Vec3::ONE)?,
                    cone_angle: cone.to_radians(),
                    blend,
                    radius: d.nonneg_or("radius", 0.0)? as f64,
                })
            }
            "distant" | "sun" => {
                only(&d, &["transform", "direction", "irradiance", "angle"])?;
                if d.has("transform") && d.has("direction") {
                    return Err(invalid!(
                        "{}: give 'transform' or 'direction', not both",
                        d.what()
                    ));
                }
                let direction = match (d.dvec3_opt("direction")?, d.mat4_opt("transform")?) {
                    (Some(v), _) => v,
                    (None, Some(m)) => m.transform_vector3(DVec3::NEG_Z),
                    (None, None) => DVec3::NEG_Z,
                };
                if direction.length() < 1e-12 {
                    return Err(d.err("direction", "must not be zero"));
                }
                let angle = d.nonneg_or("angle", 0.0)? as f64;
                if angle >= 180.0 {
                    return Err(d.err("angle", &format!("must be < 180 degrees, got {angle}")));
                }
                Ok(LightDesc::Distant {
                    direction: direction.normalize(),
                    irradiance: d.color_or("irradiance", Vec3::ONE)?,
                    angle: angle.to_radians(),
                })
            }
            "" => Err(d.err(
                "type",
                "is required (point, sphere, rect, disk, spot, distant)",
            )),
            other => Err(d.err(
                "type",
                &format!(
                    "'{other}' is not a light type (point, sphere, rect, disk, spot, distant)"
                ),
            )),
        }
    }
}
