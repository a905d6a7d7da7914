//! Color Ramp: stops evaluated as Blender's colour band, baked into Cycles' 256-entry table
//! and looked up the way Cycles does (so constant steps fall where Cycles puts them).

use glam::Vec4;

pub const TABLE: usize = 256;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RampInterp {
    Linear,
    Constant,
    Ease,
}

impl RampInterp {
    pub fn parse(s: &str) -> Option<RampInterp> {
        match s.to_ascii_lowercase().as_str() {
            "linear" => Some(RampInterp::Linear),
            "constant" => Some(RampInterp::Constant),
            "ease" => Some(RampInterp::Ease),
            _ => None,
        }
    }
}

/// The colour band at `f` from stops sorted by position.
pub fn band(stops: &[(f32, Vec4)], interp: RampInterp, f: f32) -> Vec4 {
    let first = stops[0];
    let last = stops[stops.len() - 1];
    if stops.len() == 1 || f <= first.0 {
        return first.1;
    }
    if f >= last.0 {
        return last.1;
    }
    let i = stops
        .iter()
        .position(|s| s.0 > f)
        .unwrap_or(stops.len() - 1);
    let (l, r) = (stops[i - 1], stops[i]);
    match interp {
        RampInterp::Constant => l.1,
        RampInterp::Linear | RampInterp::Ease => {
            let mut t = if r.0 > l.0 {
                (f - l.0) / (r.0 - l.0)
            } else {
                0.0
            };
            if interp == RampInterp::Ease {
                t = t * t * (3.0 - 2.0 * t);
            }
            l.1 * (1.0 - t) + r.1 * t
        }
    }
}

/// The baked table.
pub fn bake(stops: &[(f32, Vec4)], interp: RampInterp) -> Vec<Vec4> {
    (0..TABLE)
        .map(|i| band(stops, interp, i as f32 / (TABLE - 1) as f32))
        .collect()
}

/// Cycles' `rgb_ramp_lookup`.
pub fn lookup(table: &[Vec4], f: f32, interpolate: bool) -> Vec4 {
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    } * (TABLE - 1) as f32;
    let i = (f as i32).clamp(0, TABLE as i32 - 1) as usize;
    let t = f - i as f32;
    let a = table[i];
    if interpolate && t > 0.0 {
        a * (1.0 - t) + table[(i + 1).min(TABLE - 1)] * t
    } else {
        a
    }
}
