//! Math and Vector Math nodes: Blender's operations with Cycles' safe variants
//! (division by zero gives 0, roots and logarithms of negatives give 0).

use glam::Vec3;

macro_rules! ops {
    ($name:ident { $($v:ident = $s:literal),* $(,)? }) => {
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $name { $($v),* }
        impl $name {
            pub const NAMES: &'static [&'static str] = &[$($s),*];
            pub fn parse(s: &str) -> Option<Self> {
                match s.to_ascii_lowercase().as_str() { $($s => Some(Self::$v),)* _ => None }
            }
        }
    };
}

ops!(MathOp {
    Add = "add", Subtract = "subtract", Multiply = "multiply", Divide = "divide",
    MultiplyAdd = "multiply_add", Power = "power", Logarithm = "logarithm", Sqrt = "sqrt",
    InverseSqrt = "inverse_sqrt", Absolute = "absolute", Exponent = "exponent",
    Minimum = "minimum", Maximum = "maximum", LessThan = "less_than",
    GreaterThan = "greater_than", Sign = "sign", Compare = "compare", SmoothMin = "smooth_min",
    SmoothMax = "smooth_max", Round = "round", Floor = "floor", Ceil = "ceil", Trunc = "trunc",
    Fract = "fract", Modulo = "modulo", FlooredModulo = "floored_modulo", Wrap = "wrap",
    Snap = "snap", PingPong = "pingpong", Sine = "sine", Cosine = "cosine", Tangent = "tangent",
    Arcsine = "arcsine", Arccosine = "arccosine", Arctangent = "arctangent", Arctan2 = "arctan2",
    Sinh = "sinh", Cosh = "cosh", Tanh = "tanh", Radians = "radians", Degrees = "degrees",
});

ops!(VectorOp {
    Add = "add", Subtract = "subtract", Multiply = "multiply", Divide = "divide",
    MultiplyAdd = "multiply_add", CrossProduct = "cross_product", Project = "project",
    Reflect = "reflect", Refract = "refract", Faceforward = "faceforward",
    DotProduct = "dot_product", Distance = "distance", Length = "length", Scale = "scale",
    Normalize = "normalize", Absolute = "absolute", Power = "power", Sign = "sign",
    Minimum = "minimum", Maximum = "maximum", Floor = "floor", Ceil = "ceil",
    Fraction = "fraction", Modulo = "modulo", Wrap = "wrap", Snap = "snap", Sine = "sine",
    Cosine = "cosine", Tangent = "tangent",
});

#[inline]
pub fn safe_divide(a: f32, b: f32) -> f32 {
    if b != 0.0 { a / b } else { 0.0 }
}

fn safe_pow(a: f32, b: f32) -> f32 {
    if a < 0.0 && b != b.floor() {
        0.0
    } else {
        a.powf(b)
    }
}

fn safe_log(a: f32, b: f32) -> f32 {
    if a <= 0.0 || b <= 0.0 {
        0.0
    } else {
        safe_divide(a.ln(), b.ln())
    }
}

fn safe_mod(a: f32, b: f32) -> f32 {
    if b != 0.0 { a % b } else { 0.0 }
}

fn floored_mod(a: f32, b: f32) -> f32 {
    if b != 0.0 {
        a - (a / b).floor() * b
    } else {
        0.0
    }
}

fn sign(a: f32) -> f32 {
    if a > 0.0 {
        1.0
    } else if a < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Cycles' `wrapf(value, max, min)`.
pub fn wrap(value: f32, max: f32, min: f32) -> f32 {
    let range = max - min;
    if range != 0.0 {
        value - range * ((value - min) / range).floor()
    } else {
        min
    }
}

fn smoothmin(a: f32, b: f32, c: f32) -> f32 {
    if c != 0.0 {
        let h = (c - (a - b).abs()).max(0.0) / c;
        a.min(b) - h * h * h * c * (1.0 / 6.0)
    } else {
        a.min(b)
    }
}

fn pingpong(a: f32, b: f32) -> f32 {
    if b != 0.0 {
        let x = (a - b) / (b * 2.0);
        ((x - x.floor()) * b * 2.0 - b).abs()
    } else {
        0.0
    }
}

fn snap(a: f32, b: f32) -> f32 {
    safe_divide(a, b).floor() * b
}

pub fn math(op: MathOp, a: f32, b: f32, c: f32) -> f32 {
    use MathOp::*;
    match op {
        Add => a + b,
        Subtract => a - b,
        Multiply => a * b,
        Divide => safe_divide(a, b),
        MultiplyAdd => a * b + c,
        Power => safe_pow(a, b),
        Logarithm => safe_log(a, b),
        Sqrt => a.max(0.0).sqrt(),
        InverseSqrt => {
            if a > 0.0 {
                1.0 / a.sqrt()
            } else {
                0.0
            }
        }
        Absolute => a.abs(),
        Exponent => a.exp(),
        Minimum => a.min(b),
        Maximum => a.max(b),
        LessThan => (a < b) as u8 as f32,
        GreaterThan => (a > b) as u8 as f32,
        Sign => sign(a),
        Compare => ((a - b).abs() <= c.max(1e-5)) as u8 as f32,
        SmoothMin => smoothmin(a, b, c),
        SmoothMax => -smoothmin(-a, -b, c),
        Round => (a + 0.5).floor(),
        Floor => a.floor(),
        Ceil => a.ceil(),
        Trunc => a.trunc(),
        Fract => a - a.floor(),
        Modulo => safe_mod(a, b),
        FlooredModulo => floored_mod(a, b),
        Wrap => wrap(a, b, c),
        Snap => snap(a, b),
        PingPong => pingpong(a, b),
        Sine => a.sin(),
        Cosine => a.cos(),
        Tangent => a.tan(),
        Arcsine => a.clamp(-1.0, 1.0).asin(),
        Arccosine => a.clamp(-1.0, 1.0).acos(),
        Arctangent => a.atan(),
        Arctan2 => a.atan2(b),
        Sinh => a.sinh(),
        Cosh => a.cosh(),
        Tanh => a.tanh(),
        Radians => a.to_radians(),
        Degrees => a.to_degrees(),
    }
}

fn each(a: Vec3, b: Vec3, f: impl Fn(f32, f32) -> f32) -> Vec3 {
    Vec3::new(f(a.x, b.x), f(a.y, b.y), f(a.z, b.z))
}

fn safe_normalize(a: Vec3) -> Vec3 {
    let l = a.length();
    if l != 0.0 { a / l } else { Vec3::ZERO }
}

fn refract(i: Vec3, n: Vec3, eta: f32) -> Vec3 {
    let d = n.dot(i);
    let k = 1.0 - eta * eta * (1.0 - d * d);
    if k < 0.0 {
        Vec3::ZERO
    } else {
        eta * i - (eta * d + k.sqrt()) * n
    }
}

/// (vector, value) of a Vector Math node.
pub fn vector_math(op: VectorOp, a: Vec3, b: Vec3, c: Vec3, s: f32) -> (Vec3, f32) {
    use VectorOp::*;
    let v = |x: Vec3| (x, 0.0);
    match op {
        Add => v(a + b),
        Subtract => v(a - b),
        Multiply => v(a * b),
        Divide => v(each(a, b, safe_divide)),
        MultiplyAdd => v(a * b + c),
        CrossProduct => v(a.cross(b)),
        Project => {
            let l2 = b.dot(b);
            v(if l2 != 0.0 {
                b * (a.dot(b) / l2)
            } else {
                Vec3::ZERO
            })
        }
        Reflect => {
            let n = safe_normalize(b);
            v(a - 2.0 * n.dot(a) * n)
        }
        Refract => v(refract(a, safe_normalize(b), s)),
        Faceforward => v(if c.dot(b) < 0.0 { a } else { -a }),
        DotProduct => (Vec3::ZERO, a.dot(b)),
        Distance => (Vec3::ZERO, a.distance(b)),
        Length => (Vec3::ZERO, a.length()),
        Scale => v(a * s),
        Normalize => v(safe_normalize(a)),
        Absolute => v(a.abs()),
        Power => v(each(a, b, safe_pow)),
        Sign => v(Vec3::new(sign(a.x), sign(a.y), sign(a.z))),
        Minimum => v(a.min(b)),
        Maximum => v(a.max(b)),
        Floor => v(a.floor()),
        Ceil => v(a.ceil()),
        Fraction => v(a - a.floor()),
        Modulo => v(each(a, b, safe_mod)),
        Wrap => v(Vec3::new(
            wrap(a.x, b.x, c.x),
            wrap(a.y, b.y, c.y),
            wrap(a.z, b.z, c.z),
        )),
        Snap => v(each(a, b, snap)),
        Sine => v(Vec3::new(a.x.sin(), a.y.sin(), a.z.sin())),
        Cosine => v(Vec3::new(a.x.cos(), a.y.cos(), a.z.cos())),
        Tangent => v(Vec3::new(a.x.tan(), a.y.tan(), a.z.tan())),
    }
}
