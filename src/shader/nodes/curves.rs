//! RGB Curves: the curve mapping baked (by the front end, which can evaluate Blender's
//! curves) into a table over [min x, max x] of the combined curves — R(C(x)), G(C(x)),
//! B(C(x)) — and looked up per channel as Cycles does: linear between entries, beyond the
//! ends either clamped or extended along the end slope.

use super::{Node, Params};
use glam::Vec3;
use serde_json::Value;

#[derive(Clone, Debug)]
pub struct CurveTable {
    pub table: Box<[Vec3]>,
    pub min_x: f32,
    pub max_x: f32,
    pub extrapolate: bool,
}

impl CurveTable {
    /// Channel `c` of the table at relative position `f` (0 = min x, 1 = max x).
    fn lookup(&self, f: f32, c: usize) -> f32 {
        let t = &self.table;
        let n = t.len();
        if n == 1 {
            return t[0][c];
        }
        if self.extrapolate && !(0.0..=1.0).contains(&f) {
            let (t0, dy, f) = if f < 0.0 {
                (t[0][c], t[0][c] - t[1][c], -f)
            } else {
                (t[n - 1][c], t[n - 1][c] - t[n - 2][c], f - 1.0)
            };
            return t0 + dy * f * (n - 1) as f32;
        }
        let f = if f.is_nan() { 0.0 } else { f.clamp(0.0, 1.0) } * (n - 1) as f32;
        let i = (f as usize).min(n - 1);
        let w = f - i as f32;
        let a = t[i][c];
        if w > 0.0 {
            (1.0 - w) * a + w * t[i + 1][c]
        } else {
            a
        }
    }

    /// The node: `color` mixed by `fac` toward its curve-mapped value.
    pub fn apply(&self, fac: f32, color: Vec3) -> Vec3 {
        let rel = (color - Vec3::splat(self.min_x)) / (self.max_x - self.min_x);
        let mapped = Vec3::new(
            self.lookup(rel.x, 0),
            self.lookup(rel.y, 1),
            self.lookup(rel.z, 2),
        );
        (1.0 - fac) * color + fac * mapped
    }
}

pub const KEYS: &[&str] = &["table", "min_x", "max_x", "extrapolate"];

/// RGB Curves: `table` — [[r, g, b], …] (≥ 2 entries) sampled evenly over [min_x, max_x]
/// (default [0, 1]) of the combined curves; `extrapolate` extends beyond the ends.
pub fn parse(p: &Params) -> crate::Result<Node> {
    let err = || {
        crate::invalid!(
            "{}: 'table' must be a list of at least 2 finite [r, g, b]",
            p.what
        )
    };
    let list = p.v.get("table").and_then(Value::as_array).ok_or_else(err)?;
    if list.len() < 2 || list.len() > 4096 {
        return Err(err());
    }
    let mut table = Vec::with_capacity(list.len());
    for e in list {
        let c: Vec<f32> = e
            .as_array()
            .filter(|a| a.len() == 3)
            .ok_or_else(err)?
            .iter()
            .map(|x| x.as_f64().map(|x| x as f32))
            .collect::<Option<_>>()
            .ok_or_else(err)?;
        let c = Vec3::new(c[0], c[1], c[2]);
        if !c.is_finite() {
            return Err(err());
        }
        table.push(c);
    }
    let num = |k: &str, d: f64| -> crate::Result<f32> {
        match p.v.get(k) {
            None | Some(Value::Null) => Ok(d as f32),
            Some(v) => v
                .as_f64()
                .filter(|x| x.is_finite())
                .map(|x| x as f32)
                .ok_or_else(|| crate::invalid!("{}: '{k}' must be a number", p.what)),
        }
    };
    let (min_x, max_x) = (num("min_x", 0.0)?, num("max_x", 1.0)?);
    if max_x <= min_x {
        return Err(crate::invalid!(
            "{}: 'max_x' must be greater than 'min_x'",
            p.what
        ));
    }
    Ok(Node::RgbCurves(Box::new(CurveTable {
        table: table.into_boxed_slice(),
        min_x,
        max_x,
        extrapolate: p.bool_or("extrapolate", false)?,
    })))
}
