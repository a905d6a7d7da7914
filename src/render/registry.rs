//! The fixed list of method ids, what is built, and each method's parameters.

use super::options::CommonParams;
use crate::integrators::{self as m, Integrator};
use crate::params::ParamSpec;
use crate::{Error, Result};
use serde_json::{Map, Value, json};

pub struct MethodInfo {
    pub id: &'static str,
    pub name: &'static str,
    pub built: bool,
    pub specs: fn() -> Vec<ParamSpec>,
}

/// Method ids are fixed for the whole project.
pub const METHODS: &[MethodInfo] = &[
    MethodInfo {
        id: "pt",
        name: "path tracing",
        built: true,
        specs: m::pt::PtParams::specs,
    },
    MethodInfo {
        id: "lt",
        name: "light tracing",
        built: true,
        specs: m::lt::LtParams::specs,
    },
    MethodInfo {
        id: "bdpt",
        name: "bidirectional path tracing",
        built: true,
        specs: m::bdpt::BdptParams::specs,
    },
    MethodInfo {
        id: "pm",
        name: "photon mapping with final gathering",
        built: true,
        specs: m::photon::pm::PmParams::specs,
    },
    MethodInfo {
        id: "ppm",
        name: "progressive photon mapping",
        built: true,
        specs: m::photon::ppm::PpmParams::specs,
    },
    MethodInfo {
        id: "sppm",
        name: "stochastic progressive photon mapping",
        built: true,
        specs: m::photon::sppm::SppmParams::specs,
    },
    MethodInfo {
        id: "ic",
        name: "irradiance caching",
        built: true,
        specs: m::ic::IcParams::specs,
    },
    MethodInfo {
        id: "ao",
        name: "ambient occlusion",
        built: true,
        specs: m::ao::AoParams::specs,
    },
    MethodInfo {
        id: "pbgi",
        name: "point-based global illumination",
        built: true,
        specs: m::pbgi::PbgiParams::specs,
    },
    MethodInfo {
        id: "vpl",
        name: "instant radiosity (virtual point lights)",
        built: true,
        specs: m::vpl::VplParams::specs,
    },
    MethodInfo {
        id: "mlt",
        name: "Metropolis light transport",
        built: true,
        specs: m::mlt::MltParams::specs,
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
        "pt" => Ok(Box::new(m::pt::PathTracer::new(
            m::pt::PtParams::from_settings(id, settings)?,
        ))),
        "ao" => Ok(Box::new(m::ao::AmbientOcclusion::new(
            m::ao::AoParams::from_settings(id, settings)?,
        ))),
        "lt" => Ok(Box::new(m::lt::LightTracer::new(
            m::lt::LtParams::from_settings(id, settings)?,
        ))),
        "bdpt" => Ok(Box::new(m::bdpt::Bdpt::new(
            m::bdpt::BdptParams::from_settings(id, settings)?,
        ))),
        "pm" => Ok(Box::new(m::photon::pm::PhotonMapper::new(
            m::photon::pm::PmParams::from_settings(id, settings)?,
        )?)),
        "ppm" => Ok(Box::new(m::photon::ppm::Ppm::new(
            m::photon::ppm::PpmParams::from_settings(id, settings)?,
        )?)),
        "sppm" => Ok(Box::new(m::photon::sppm::Sppm::new(
            m::photon::sppm::SppmParams::from_settings(id, settings)?,
        )?)),
        "pbgi" => Ok(Box::new(m::pbgi::Pbgi::new(
            m::pbgi::PbgiParams::from_settings(id, settings)?,
        ))),
        "ic" => Ok(Box::new(m::ic::Ic::new(m::ic::IcParams::from_settings(
            id, settings,
        )?)?)),
        "vpl" => Ok(Box::new(m::vpl::Vpl::new(
            m::vpl::VplParams::from_settings(id, settings)?,
        ))),
        "mlt" => Ok(Box::new(m::mlt::Mlt::new(
            m::mlt::MltParams::from_settings(id, settings)?,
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
