//! Per-object data the Object Info node reads: colour, alpha, pass index, random.

use super::Scene;
use super::dict::Dict;
use crate::shader::nodes::object_info::ObjectInfo;
use crate::{Result, invalid};
use serde_json::Value;

pub const INFO_KEYS: &[&str] = &["color", "alpha", "pass_index", "random"];

/// An Object Info dict of `color` ([r, g, b]), `alpha`, `pass_index`, `random` (in [0, 1]);
/// missing keys keep their defaults (white, 1, 0, 0). The location is the instance's.
pub fn info_from_dict(what: &str, v: &Value) -> Result<ObjectInfo> {
    let d = Dict::new(what.to_string(), v, INFO_KEYS)?;
    let def = ObjectInfo::default();
    let random = d.f32_or("random", 0.0)?;
    if !(0.0..=1.0).contains(&random) {
        return Err(d.err("random", "must be in [0, 1]"));
    }
    Ok(ObjectInfo {
        color: d.color_or("color", def.color)?,
        alpha: d.f32_or("alpha", def.alpha)?,
        object_index: d.f32_or("pass_index", 0.0)?,
        random,
        ..def
    })
}

impl Scene {
    /// Set instance `id`'s Object Info data (see [`info_from_dict`]).
    pub fn set_instance_info(&mut self, id: usize, v: &Value) -> Result<()> {
        let n = self.instances.len();
        let inst = self
            .instances
            .get_mut(id)
            .ok_or_else(|| invalid!("instance id {id} does not exist ({n} instances)"))?;
        inst.info = info_from_dict(&format!("instance \"{}\" info", inst.name), v)?;
        Ok(())
    }
}
