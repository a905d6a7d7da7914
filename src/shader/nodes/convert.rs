//! Map Range and Clamp.

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RangeInterp {
    Linear,
    Stepped,
    SmoothStep,
    SmootherStep,
}

impl RangeInterp {
    pub fn parse(s: &str) -> Option<RangeInterp> {
        match s.to_ascii_lowercase().as_str() {
            "linear" => Some(RangeInterp::Linear),
            "stepped" => Some(RangeInterp::Stepped),
            "smoothstep" => Some(RangeInterp::SmoothStep),
            "smootherstep" => Some(RangeInterp::SmootherStep),
            _ => None,
        }
    }
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    if x < e0 {
        0.0
    } else if x >= e1 {
        1.0
    } else {
        let t = (x - e0) / (e1 - e0);
        t * t * (3.0 - 2.0 * t)
    }
}

fn smootherstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// Map Range (float).
#[allow(clippy::too_many_arguments)]
pub fn map_range(
    interp: RangeInterp,
    clamp: bool,
    value: f32,
    from_min: f32,
    from_max: f32,
    to_min: f32,
    to_max: f32,
    steps: f32,
) -> f32 {
    let factor = match interp {
        RangeInterp::Linear => super::math::safe_divide(value - from_min, from_max - from_min),
        RangeInterp::Stepped => {
            let f = super::math::safe_divide(value - from_min, from_max - from_min);
            if steps > 0.0 {
                (f * (steps + 1.0)).floor() / steps
            } else {
                0.0
            }
        }
        RangeInterp::SmoothStep => {
            if from_min > from_max {
                1.0 - smoothstep(from_max, from_min, value)
            } else {
                smoothstep(from_min, from_max, value)
            }
        }
        RangeInterp::SmootherStep => {
            if from_min > from_max {
                1.0 - smootherstep(from_max, from_min, value)
            } else {
                smootherstep(from_min, from_max, value)
            }
        }
    };
    let r = to_min + factor * (to_max - to_min);
    if clamp && matches!(interp, RangeInterp::Linear | RangeInterp::Stepped) {
        if to_max > to_min {
            r.clamp(to_min, to_max)
        } else {
            r.clamp(to_max, to_min)
        }
    } else {
        r
    }
}

/// Clamp node: `minmax` clamps to [min, max] as given; `range` swaps them when min > max.
pub fn clamp(value: f32, min: f32, max: f32, range: bool) -> f32 {
    if range && min > max {
        value.max(max).min(min)
    } else {
        value.max(min).min(max)
    }
}

/// Separate XYZ / Combine XYZ are register copies; this names the identity.
#[inline]
pub fn identity(v: Vec3) -> Vec3 {
    v
}
