//! Colour nodes: Mix (blend modes), Invert, Gamma, Bright/Contrast, Hue/Saturation/Value,
//! Separate/Combine Color, with Cycles' HSV conversion.

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blend {
    Mix,
    Darken,
    Multiply,
    Burn,
    Lighten,
    Screen,
    Dodge,
    Add,
    Overlay,
    SoftLight,
    LinearLight,
    Difference,
    Exclusion,
    Subtract,
    Divide,
    Hue,
    Saturation,
    Color,
    Value,
}

impl Blend {
    pub const NAMES: &'static [&'static str] = &[
        "mix",
        "darken",
        "multiply",
        "burn",
        "lighten",
        "screen",
        "dodge",
        "add",
        "overlay",
        "soft_light",
        "linear_light",
        "difference",
        "exclusion",
        "subtract",
        "divide",
        "hue",
        "saturation",
        "color",
        "value",
    ];
    pub fn parse(s: &str) -> Option<Blend> {
        use Blend::*;
        const ALL: [Blend; 19] = [
            Mix,
            Darken,
            Multiply,
            Burn,
            Lighten,
            Screen,
            Dodge,
            Add,
            Overlay,
            SoftLight,
            LinearLight,
            Difference,
            Exclusion,
            Subtract,
            Divide,
            Hue,
            Saturation,
            Color,
            Value,
        ];
        let s = s.to_ascii_lowercase();
        Self::NAMES.iter().position(|n| *n == s).map(|i| ALL[i])
    }
}

#[inline]
fn lerp(a: Vec3, b: Vec3, t: f32) -> Vec3 {
    (1.0 - t) * a + t * b
}

pub fn rgb_to_hsv(rgb: Vec3) -> Vec3 {
    let cmax = rgb.max_element();
    let cmin = rgb.min_element();
    let cdelta = cmax - cmin;
    let v = cmax;
    let s = if cmax != 0.0 { cdelta / cmax } else { 0.0 };
    let mut h = 0.0;
    if s != 0.0 {
        let c = (Vec3::splat(cmax) - rgb) / cdelta;
        h = if rgb.x == cmax {
            c.z - c.y
        } else if rgb.y == cmax {
            2.0 + c.x - c.z
        } else {
            4.0 + c.y - c.x
        };
        h /= 6.0;
        if h < 0.0 {
            h += 1.0;
        }
    }
    Vec3::new(h, s, v)
}

pub fn hsv_to_rgb(hsv: Vec3) -> Vec3 {
    let (mut h, s, v) = (hsv.x, hsv.y, hsv.z);
    if s == 0.0 {
        return Vec3::splat(v);
    }
    if h == 1.0 {
        h = 0.0;
    }
    h *= 6.0;
    let i = h.floor();
    let f = h - i;
    let p = v * (1.0 - s);
    let q = v * (1.0 - s * f);
    let t = v * (1.0 - s * (1.0 - f));
    match i as i32 {
        0 => Vec3::new(v, t, p),
        1 => Vec3::new(q, v, p),
        2 => Vec3::new(p, v, t),
        3 => Vec3::new(p, q, v),
        4 => Vec3::new(t, p, v),
        _ => Vec3::new(v, p, q),
    }
}

pub fn rgb_to_hsl(rgb: Vec3) -> Vec3 {
    let cmax = rgb.max_element();
    let cmin = rgb.min_element();
    let l = (cmax + cmin) / 2.0;
    if cmax == cmin {
        return Vec3::new(0.0, 0.0, l);
    }
    let d = cmax - cmin;
    let s = if l > 0.5 {
        d / (2.0 - cmax - cmin)
    } else {
        d / (cmax + cmin)
    };
    let h = if cmax == rgb.x {
        (rgb.y - rgb.z) / d + if rgb.y < rgb.z { 6.0 } else { 0.0 }
    } else if cmax == rgb.y {
        (rgb.z - rgb.x) / d + 2.0
    } else {
        (rgb.x - rgb.y) / d + 4.0
    };
    Vec3::new(h / 6.0, s, l)
}

pub fn hsl_to_rgb(hsl: Vec3) -> Vec3 {
    let (h, s, l) = (hsl.x, hsl.y, hsl.z);
    let nr = ((h * 6.0 - 3.0).abs() - 1.0).clamp(0.0, 1.0);
    let ng = (2.0 - (h * 6.0 - 2.0).abs()).clamp(0.0, 1.0);
    let nb = (2.0 - (h * 6.0 - 4.0).abs()).clamp(0.0, 1.0);
    let chroma = (1.0 - (2.0 * l - 1.0).abs()) * s;
    (Vec3::new(nr, ng, nb) - 0.5) * chroma + l
}

fn per(a: Vec3, b: Vec3, f: impl Fn(f32, f32) -> f32) -> Vec3 {
    Vec3::new(f(a.x, b.x), f(a.y, b.y), f(a.z, b.z))
}

/// Blend `b` over `a` by factor `t` (not clamped here).
pub fn blend(mode: Blend, t: f32, a: Vec3, b: Vec3) -> Vec3 {
    let tm = 1.0 - t;
    match mode {
        Blend::Mix => lerp(a, b, t),
        Blend::Add => lerp(a, a + b, t),
        Blend::Multiply => lerp(a, a * b, t),
        Blend::Screen => Vec3::ONE - (Vec3::splat(tm) + t * (Vec3::ONE - b)) * (Vec3::ONE - a),
        Blend::Overlay => per(a, b, |a, b| {
            if a < 0.5 {
                a * (tm + 2.0 * t * b)
            } else {
                1.0 - (tm + 2.0 * t * (1.0 - b)) * (1.0 - a)
            }
        }),
        Blend::Subtract => lerp(a, a - b, t),
        Blend::Divide => per(a, b, |a, b| if b != 0.0 { tm * a + t * a / b } else { a }),
        Blend::Difference => lerp(a, (a - b).abs(), t),
        Blend::Exclusion => lerp(a, (a + b - 2.0 * a * b).max(Vec3::ZERO), t),
        Blend::Darken => lerp(a, a.min(b), t),
        Blend::Lighten => lerp(a, a.max(b), t),
        Blend::Dodge => per(a, b, |a, b| {
            if a == 0.0 {
                return a;
            }
            let tmp = 1.0 - t * b;
            if tmp <= 0.0 { 1.0 } else { (a / tmp).min(1.0) }
        }),
        Blend::Burn => per(a, b, |a, b| {
            let tmp = tm + t * b;
            if tmp <= 0.0 {
                0.0
            } else {
                (1.0 - (1.0 - a) / tmp).clamp(0.0, 1.0)
            }
        }),
        Blend::Hue => {
            let hsv2 = rgb_to_hsv(b);
            if hsv2.y != 0.0 {
                let mut hsv = rgb_to_hsv(a);
                hsv.x = hsv2.x;
                lerp(a, hsv_to_rgb(hsv), t)
            } else {
                a
            }
        }
        Blend::Saturation => {
            let mut hsv = rgb_to_hsv(a);
            if hsv.y != 0.0 {
                let hsv2 = rgb_to_hsv(b);
                hsv.y = tm * hsv.y + t * hsv2.y;
                hsv_to_rgb(hsv)
            } else {
                a
            }
        }
        Blend::Value => {
            let mut hsv = rgb_to_hsv(a);
            let hsv2 = rgb_to_hsv(b);
            hsv.z = tm * hsv.z + t * hsv2.z;
            hsv_to_rgb(hsv)
        }
        Blend::Color => {
            let hsv2 = rgb_to_hsv(b);
            if hsv2.y != 0.0 {
                let mut hsv = rgb_to_hsv(a);
                hsv.x = hsv2.x;
                hsv.y = hsv2.y;
                lerp(a, hsv_to_rgb(hsv), t)
            } else {
                a
            }
        }
        Blend::SoftLight => {
            let scr = Vec3::ONE - (Vec3::ONE - b) * (Vec3::ONE - a);
            tm * a + t * ((Vec3::ONE - a) * b * a + a * scr)
        }
        Blend::LinearLight => a + t * (2.0 * b - Vec3::ONE),
    }
}

pub fn invert(fac: f32, c: Vec3) -> Vec3 {
    lerp(c, Vec3::ONE - c, fac)
}

pub fn gamma(c: Vec3, g: f32) -> Vec3 {
    let f = |x: f32| if x > 0.0 { x.powf(g) } else { x };
    Vec3::new(f(c.x), f(c.y), f(c.z))
}

pub fn bright_contrast(c: Vec3, bright: f32, contrast: f32) -> Vec3 {
    let a = 1.0 + contrast;
    let b = bright - contrast * 0.5;
    (a * c + Vec3::splat(b)).max(Vec3::ZERO)
}

pub fn hue_saturation(hue: f32, sat: f32, val: f32, fac: f32, c: Vec3) -> Vec3 {
    let mut hsv = rgb_to_hsv(c);
    let h = hsv.x + hue + 0.5;
    hsv.x = h - h.floor();
    hsv.y = (hsv.y * sat).clamp(0.0, 1.0);
    hsv.z *= val;
    let out = hsv_to_rgb(hsv);
    (fac * out + (1.0 - fac) * c).max(Vec3::ZERO)
}

/// Colour model of Separate / Combine Color.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorMode {
    Rgb,
    Hsv,
    Hsl,
}

impl ColorMode {
    pub fn parse(s: &str) -> Option<ColorMode> {
        match s.to_ascii_lowercase().as_str() {
            "rgb" => Some(ColorMode::Rgb),
            "hsv" => Some(ColorMode::Hsv),
            "hsl" => Some(ColorMode::Hsl),
            _ => None,
        }
    }
    pub fn separate(self, c: Vec3) -> Vec3 {
        match self {
            ColorMode::Rgb => c,
            ColorMode::Hsv => rgb_to_hsv(c),
            ColorMode::Hsl => rgb_to_hsl(c),
        }
    }
    pub fn combine(self, c: Vec3) -> Vec3 {
        match self {
            ColorMode::Rgb => c,
            ColorMode::Hsv => hsv_to_rgb(c),
            ColorMode::Hsl => hsl_to_rgb(c),
        }
    }
}
