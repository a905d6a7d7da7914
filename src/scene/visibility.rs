//! Ray visibility as Blender's Object ▸ Visibility panel: which kinds of rays see a mesh
//! instance or a light, holdout, and the per-light options (Cast Shadow, Multiple
//! Importance, Max Bounces, Soft Falloff). The world's intersect and occlusion services test
//! these masks with the kind of the ray they trace.

use super::dict::Dict;
use crate::Result;
use serde_json::Value;

pub use crate::ray_kind::RayKind;

/// A set of ray kinds that see something (a bit mask).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Visibility(u8);

impl Default for Visibility {
    fn default() -> Self {
        Visibility::ALL
    }
}

impl Visibility {
    pub const ALL: Visibility = Visibility(31);
    pub const NONE: Visibility = Visibility(0);

    #[inline]
    pub fn sees(self, kind: RayKind) -> bool {
        self.0 & kind.bit() != 0
    }

    pub fn with(self, kind: RayKind, on: bool) -> Visibility {
        if on {
            Visibility(self.0 | kind.bit())
        } else {
            Visibility(self.0 & !kind.bit())
        }
    }

    pub fn is_all(self) -> bool {
        self == Visibility::ALL
    }

    /// From the keys `camera`, `diffuse`, `glossy`, `transmission`, `shadow` of `d` (missing
    /// keys: visible).
    fn read(d: &Dict) -> Result<Visibility> {
        let mut v = Visibility::ALL;
        for k in RayKind::ALL {
            v = v.with(k, d.bool_or(k.key(), true)?);
        }
        Ok(v)
    }
}

/// How a mesh instance takes part: the rays that see it, and holdout (a camera ray that
/// finds it leaves the pixel transparent and black; other rays see it as it is).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ObjectVisibility {
    pub rays: Visibility,
    pub holdout: bool,
    /// Blender's Shadow Catcher: invisible to the camera but for the shadows (and light) it
    /// receives from the other objects (`pt`; see `integrators::pt::catcher`).
    pub shadow_catcher: bool,
}

pub const OBJECT_KEYS: &[&str] = &[
    "camera",
    "diffuse",
    "glossy",
    "transmission",
    "shadow",
    "holdout",
    "shadow_catcher",
];

impl ObjectVisibility {
    pub fn from_dict(what: &str, v: &Value) -> Result<Self> {
        let d = Dict::new(format!("{what} visibility"), v, OBJECT_KEYS)?;
        Ok(ObjectVisibility {
            rays: Visibility::read(&d)?,
            holdout: d.bool_or("holdout", false)?,
            shadow_catcher: d.bool_or("shadow_catcher", false)?,
        })
    }
}

/// A light's options beside its shape and power.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightOptions {
    /// Rays that see the light: `camera` its shape seen directly; `diffuse`, `glossy`,
    /// `transmission` the surfaces it lights through that kind of scattering (next-event
    /// estimation and BSDF rays alike); `shadow` its shape blocking other lights' shadow rays
    /// (its own shadows are `cast_shadow`).
    pub rays: Visibility,
    /// Shadow rays toward it test occlusion (off: it lights through everything).
    pub cast_shadow: bool,
    /// BSDF rays that hit it count its emission, combined with next-event estimation by MIS
    /// (off: it is reached by next-event estimation only, at full weight).
    pub mis: bool,
    /// The most bounces a path may have made before it is lit by this light (None: any).
    pub max_bounces: Option<u32>,
    /// A point or spot light of non-zero radius lights like a disk facing the shading point
    /// (intensity I/(d² + r²)), so it fades smoothly where surfaces come close (Blender's
    /// Soft Falloff, on by default there); off (the default here): a sphere is a sphere.
    pub soft_falloff: bool,
}

impl Default for LightOptions {
    fn default() -> Self {
        LightOptions {
            rays: Visibility::ALL,
            cast_shadow: true,
            mis: true,
            max_bounces: None,
            soft_falloff: false,
        }
    }
}

/// The light-dictionary keys read here (the rest describe the light's shape and power).
pub const LIGHT_OPTION_KEYS: &[&str] = &[
    "visibility",
    "cast_shadow",
    "mis",
    "max_bounces",
    "soft_falloff",
];

const LIGHT_VISIBILITY_KEYS: &[&str] = &["camera", "diffuse", "glossy", "transmission", "shadow"];

impl LightOptions {
    /// Split a light dictionary: (its options, the dictionary without them).
    pub fn split(name: &str, v: &Value) -> Result<(LightOptions, Value)> {
        let Some(map) = v.as_object() else {
            return Ok((LightOptions::default(), v.clone()));
        };
        let (opts, rest): (serde_json::Map<_, _>, serde_json::Map<_, _>) = map
            .iter()
            .map(|(k, v)| (k.clone(), v.clone()))
            .partition(|(k, _)| LIGHT_OPTION_KEYS.contains(&k.as_str()));
        let opts = Value::Object(opts);
        let d = Dict::new(format!("light \"{name}\""), &opts, LIGHT_OPTION_KEYS)?;
        let rays = match opts.get("visibility").filter(|v| !v.is_null()) {
            None => Visibility::ALL,
            Some(vis) => Visibility::read(&Dict::new(
                format!("light \"{name}\" visibility"),
                vis,
                LIGHT_VISIBILITY_KEYS,
            )?)?,
        };
        let max_bounces = match d.f32_opt("max_bounces")? {
            None => None,
            Some(b) if b < 0.0 => None,
            Some(b) => Some(b.round() as u32),
        };
        let o = LightOptions {
            rays,
            cast_shadow: d.bool_or("cast_shadow", true)?,
            mis: d.bool_or("mis", true)?,
            max_bounces,
            soft_falloff: d.bool_or("soft_falloff", false)?,
        };
        Ok((o, Value::Object(rest)))
    }

    /// Does a path that has made `bounces` bounces and scatters toward the light by `kind`
    /// get light from it?
    #[inline]
    pub fn lights(&self, kind: RayKind, bounces: u32) -> bool {
        self.rays.sees(kind) && self.max_bounces.is_none_or(|m| bounces <= m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn masks_follow_the_dictionary() {
        let o = ObjectVisibility::from_dict("cube", &json!({"camera": false, "shadow": false}))
            .unwrap();
        assert!(!o.rays.sees(RayKind::Camera));
        assert!(!o.rays.sees(RayKind::Shadow));
        assert!(o.rays.sees(RayKind::Diffuse));
        assert!(o.rays.sees(RayKind::Glossy));
        assert!(o.rays.sees(RayKind::Transmission));
        assert!(!o.holdout);
        let h = ObjectVisibility::from_dict("cube", &json!({"holdout": true})).unwrap();
        assert!(h.holdout && h.rays.is_all());
        assert!(ObjectVisibility::from_dict("cube", &json!({"camra": false})).is_err());
        for k in RayKind::ALL {
            assert!(!Visibility::ALL.with(k, false).sees(k));
            assert!(Visibility::NONE.with(k, true).sees(k));
        }
    }

    #[test]
    fn light_options_split_from_the_light() {
        let v = json!({"type": "point", "position": [0, 0, 1], "cast_shadow": false,
                       "visibility": {"camera": false, "glossy": false}, "max_bounces": 2});
        let (o, rest) = LightOptions::split("key", &v).unwrap();
        assert!(!o.cast_shadow && o.mis && !o.soft_falloff);
        assert!(!o.rays.sees(RayKind::Camera) && !o.rays.sees(RayKind::Glossy));
        assert!(o.lights(RayKind::Diffuse, 2) && !o.lights(RayKind::Diffuse, 3));
        assert!(!o.lights(RayKind::Glossy, 0));
        assert_eq!(rest, json!({"type": "point", "position": [0, 0, 1]}));
        assert!(LightOptions::split("key", &json!({"visibility": {"holdout": true}})).is_err());
    }
}
