//! Brick Texture (Blender's `svm_brick`): rows of bricks of a given width and height, every
//! `offset_frequency`-th row shifted, every `squash_frequency`-th row's bricks scaled; each
//! brick's tint from a small integer hash of its (row, brick) number, mortar in the joints.

use super::{Node, Params};
use glam::Vec3;
use serde_json::Value;

/// The node's properties (not sockets).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrickShape {
    pub offset: f32,
    pub offset_frequency: i32,
    pub squash: f32,
    pub squash_frequency: i32,
}

/// The socket inputs after scaling.
pub struct BrickInputs {
    pub mortar_size: f32,
    pub mortar_smooth: f32,
    pub bias: f32,
    pub brick_width: f32,
    pub row_height: f32,
}

/// Blender's integer noise for the brick tint, in [0, 1).
fn tint_hash(n: u32) -> f32 {
    let mut n = n.wrapping_add(1013) & 0x7fff_ffff;
    n ^= n >> 13;
    let sq = n
        .wrapping_mul(n)
        .wrapping_mul(60493)
        .wrapping_add(19_990_303);
    let m = n.wrapping_mul(sq).wrapping_add(1_376_312_589) & 0x7fff_ffff;
    0.5 * (m as f32 / 1_073_741_824.0)
}

fn smoothstep01(x: f32) -> f32 {
    if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        x * x * (3.0 - 2.0 * x)
    }
}

/// (tint, mortar) at `p` (already multiplied by the Scale input).
pub fn brick(p: Vec3, s: &BrickShape, b: &BrickInputs) -> (f32, f32) {
    let row = (p.y / b.row_height).floor() as i32;
    let mut width = b.brick_width;
    let mut shift = 0.0;
    if s.offset_frequency != 0 && s.squash_frequency != 0 {
        if row % s.squash_frequency == 0 {
            width *= s.squash;
        }
        if row % s.offset_frequency == 0 {
            shift = width * s.offset;
        }
    }
    let col = ((p.x + shift) / width).floor() as i32;
    let x = (p.x + shift) - width * col as f32;
    let y = p.y - b.row_height * row as f32;
    let key = (row.wrapping_shl(16)).wrapping_add(col & 0xffff) as u32;
    let tint = (tint_hash(key) + b.bias).clamp(0.0, 1.0);
    let d = x.min(y).min((width - x).min(b.row_height - y));
    let mortar = if d >= b.mortar_size {
        0.0
    } else if b.mortar_smooth == 0.0 {
        1.0
    } else {
        smoothstep01((1.0 - d / b.mortar_size) / b.mortar_smooth)
    };
    (tint, mortar)
}

/// The node's colour: bricks tinted between `color1` and `color2`, mortar over them.
pub fn brick_color(tint: f32, mortar: f32, color1: Vec3, color2: Vec3, mortar_color: Vec3) -> Vec3 {
    let brick = if mortar != 1.0 {
        color1 * (1.0 - tint) + color2 * tint
    } else {
        color1
    };
    brick * (1.0 - mortar) + mortar_color * mortar
}

pub const KEYS: &[&str] = &["offset", "offset_frequency", "squash", "squash_frequency"];

/// Brick Texture properties: offset (0.5) every `offset_frequency` (2) rows, squash (1)
/// every `squash_frequency` (2) rows.
pub fn parse(p: &Params) -> crate::Result<Node> {
    let num = |k: &str, d: f64| -> crate::Result<f64> {
        match p.v.get(k) {
            None | Some(Value::Null) => Ok(d),
            Some(v) => v
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| crate::invalid!("{}: '{k}' must be a number", p.what)),
        }
    };
    let freq = |k: &str| -> crate::Result<i32> {
        let v = num(k, 2.0)?;
        if v.fract() != 0.0 || !(1.0..=99.0).contains(&v) {
            return Err(crate::invalid!(
                "{}: '{k}' must be an integer in 1..=99",
                p.what
            ));
        }
        Ok(v as i32)
    };
    Ok(Node::Brick(BrickShape {
        offset: num("offset", 0.5)? as f32,
        offset_frequency: freq("offset_frequency")?,
        squash: num("squash", 1.0)? as f32,
        squash_frequency: freq("squash_frequency")?,
    }))
}
