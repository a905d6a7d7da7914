//! The fixed list of method ids, what is built, and each method's parameters.

use super::Integrator;
use crate::params::ParamSpec;
use crate::render::options::CommonParams;
use crate::{Error, Result};
use serde_json::{Map, Value, json};

pub struct MethodInfo {
    pub id: &'static str,
    pub name: &'static str,
    pub built: bool,
    pub specs: fn() -> Vec<ParamSpec>,
}

fn none() -> Vec<ParamSpec> {
    Vec::new()
}

/// Method ids are fixed for the whole project.
pub const METHODS: &[MethodInfo] = &[
    MethodInfo {
        id: "pt",
        name: "path tracing",
        built: true,
        specs: super::pt::PtParams::specs,
    },
    MethodInfo {
        id: "lt",
        name: "light tracing",
        built: true,
        specs: super::lt::LtParams::specs,
    },
    MethodInfo {
        id: "bdpt",
        name: "bidirectional path tracing",
        built: true,
        specs: super::bdpt::BdptParams::specs,
    },
    MethodInfo {
        id: "pm",
        name: "photon mapping with final gathering",
        built: true,
        specs: super::photon::pm::PmParams::specs,
    },
    MethodInfo {
        id: "ppm",
        name: "progressive photon mapping",
        built: true,
        specs: super::photon::ppm::PpmParams::specs,
    },
    MethodInfo {
        id: "sppm",
        name: "stochastic progressive photon mapping",
        built: true,
        specs: super::photon::sppm::SppmParams::specs,
    },
    MethodInfo {
        id: "ic",
        name: "irradiance caching",
        built: true,
        specs: super::ic::IcParams::specs,
    },
    MethodInfo {
        id: "ao",
        name: "ambient occlusion",
        built: true,
        specs: super::ao::AoParams::specs,
    },
    MethodInfo {
        id: "pbgi",
        name: "point-based global illumination",
        built: false,
        specs: none,
    },
    MethodInfo {
        id: "vpl",
        name: "instant radiosity (virtual point lights)",
        built: false,
        specs: none,
    },
    MethodInfo {
        id: "mlt",
        name: "Metropolis light transport",
        built: false,
        specs: none,
    },
];

pub fn info(id: &str) -> Result<&'static MethodInfo> {
    METHODS.iter().find(|m| m.id == id).ok_or_else(|| {
        let ids: Vec<&str> = METHODS.iter().map(|m| m.id).collect();
        Error::Invalid(format!(
            "unknown method '{id}' (methods: {})",
            ids.join(" ")
        ))
    })
}

/// `methods()`: id, name, built, params (the method's own, then the common ones).
pub fn methods() -> Value {
    Value::Array(
        METHODS
            .iter()
            .map(|m| {
                let mut params: Vec<Value> = (m.specs)().iter().map(|s| s.to_json()).collect();
                if m.built {
                    params.extend(CommonParams::specs().iter().map(|s| s.to_json()));
                }
                json!({"id": m.id, "name": m.name, "built": m.built, "params": params})
            })
            .collect(),
    )
}

/// Create the integrator for `id` from its settings dict.
pub fn create(id: &str, settings: &Map<String, Value>) -> Result<Box<dyn Integrator>> {
    let m = info(id)?;
    match m.id {
        "pt" => Ok(Box::new(super::pt::PathTracer::new(
            super::pt::PtParams::from_settings(id, settings)?,
        ))),
        "ao" => Ok(Box::new(super::ao::AmbientOcclusion::new(
            super::ao::AoParams::from_settings(id, settings)?,
        ))),
        "lt" => Ok(Box::new(super::lt::LightTracer::new(
            super::lt::LtParams::from_settings(id, settings)?,
        ))),
        "bdpt" => Ok(Box::new(super::bdpt::Bdpt::new(
            super::bdpt::BdptParams::from_settings(id, settings)?,
        ))),
        "pm" => Ok(Box::new(super::photon::pm::PhotonMapper::new(
            super::photon::pm::PmParams::from_settings(id, settings)?,
        )?)),
        "ppm" => Ok(Box::new(super::photon::ppm::Ppm::new(
            super::photon::ppm::PpmParams::from_settings(id, settings)?,
        )?)),
        "sppm" => Ok(Box::new(super::photon::sppm::Sppm::new(
            super::photon::sppm::SppmParams::from_settings(id, settings)?,
        )?)),
        "ic" => Ok(Box::new(super::ic::Ic::new(
            super::ic::IcParams::from_settings(id, settings)?,
        )?)),
        _ => Err(Error::NotBuilt(format!(
            "method '{}' ({}) is not built yet; built methods: {}",
            m.id,
            m.name,
            METHODS
                .iter()
                .filter(|m| m.built)
                .map(|m| m.id)
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}
