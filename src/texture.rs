//! Image textures: linear floats (the loaders convert colour spaces), row 0
//! at the top, sampled bilinearly with a wrap mode. UV (0, 0) is the image's
//! bottom-left corner (USD `st`, Blender UVs).

use crate::{Result, invalid};
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    Clamp,
    Mirror,
}

#[derive(Clone, Debug)]
pub struct Texture {
    pub name: String,
    pub width: usize,
    pub height: usize,
    pub channels: usize,
    /// Row-major, top row first, `channels` floats per texel.
    pub data: Vec<f32>,
    pub wrap: Wrap,
    /// Texel values that were NaN/Inf or negative and were set to 0.
    pub repaired_texels: usize,
}

impl Texture {
    pub fn new(
        name: &str,
        width: usize,
        height: usize,
        channels: usize,
        data: Vec<f32>,
        wrap: &str,
    ) -> Result<Texture> {
        let what = format!("texture \"{name}\"");
        if width == 0 || height == 0 || !(1..=4).contains(&channels) {
            return Err(invalid!(
                "{what}: must be [H, W, 1..4] with H, W > 0, got [{height}, {width}, {channels}]"
            ));
        }
        if data.len() != width * height * channels {
            return Err(invalid!(
                "{what}: {} values for [{height}, {width}, {channels}]",
                data.len()
            ));
        }
        // NaN/Inf or negative texels become 0 (the scene's warnings count them)
        let mut data = data;
        let mut repaired_texels = 0;
        for x in data.iter_mut() {
            if !(x.is_finite() && *x >= 0.0) {
                *x = 0.0;
                repaired_texels += 1;
            }
        }
        let wrap = match wrap {
            "repeat" | "periodic" => Wrap::Repeat,
            "clamp" | "clip" | "extend" => Wrap::Clamp,
            "mirror" => Wrap::Mirror,
            o => {
                return Err(invalid!(
                    "{what}: wrap '{o}' is not repeat, clamp or mirror"
                ));
            }
        };
        Ok(Texture {
            name: name.to_string(),
            width,
            height,
            channels,
            data,
            wrap,
            repaired_texels,
        })
    }

    fn wrap_index(&self, i: i64, n: usize) -> usize {
        let n = n as i64;
        (match self.wrap {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m < n { m } else { 2 * n - 1 - m }
            }
        }) as usize
    }

    /// RGB of texel (x, y) (y from the top); one channel is grey.
    #[inline]
    pub fn texel(&self, x: usize, y: usize) -> Vec3 {
        let i = (y * self.width + x) * self.channels;
        match self.channels {
            1 | 2 => Vec3::splat(self.data[i]),
            _ => Vec3::new(self.data[i], self.data[i + 1], self.data[i + 2]),
        }
    }

    /// Coverage of texel (x, y): its alpha (4th channel), or its first channel when it has
    /// one or two (a mask).
    #[inline]
    pub fn texel_alpha(&self, x: usize, y: usize) -> f32 {
        let i = (y * self.width + x) * self.channels;
        match self.channels {
            4 => self.data[i + 3],
            3 => 1.0,
            _ => self.data[i],
        }
    }

    /// A scalar (roughness, …): the first channel, or the Rec. 709 luminance of RGB(A).
    #[inline]
    pub fn texel_scalar(&self, x: usize, y: usize) -> f32 {
        let i = (y * self.width + x) * self.channels;
        match self.channels {
            1 | 2 => self.data[i],
            _ => 0.2126 * self.data[i] + 0.7152 * self.data[i + 1] + 0.0722 * self.data[i + 2],
        }
    }

    /// Bilinear scalar at UV (see [`Texture::texel_scalar`]).
    pub fn eval_scalar(&self, uv: Vec2) -> f32 {
        self.bilinear(uv, |x, y| Vec3::splat(self.texel_scalar(x, y)))
            .x
    }

    /// Bilinear coverage at UV (see [`Texture::texel_alpha`]).
    pub fn eval_alpha(&self, uv: Vec2) -> f32 {
        self.bilinear(uv, |x, y| Vec3::splat(self.texel_alpha(x, y)))
            .x
    }

    /// Bilinear lookup at UV (v up).
    pub fn eval(&self, uv: Vec2) -> Vec3 {
        self.bilinear(uv, |x, y| self.texel(x, y))
    }

    fn bilinear(&self, uv: Vec2, texel: impl Fn(usize, usize) -> Vec3) -> Vec3 {
        let x = uv.x * self.width as f32 - 0.5;
        let y = (1.0 - uv.y) * self.height as f32 - 0.5;
        if !(x.is_finite() && y.is_finite()) {
            return Vec3::ZERO;
        }
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let (xa, xb) = (
            self.wrap_index(x0, self.width),
            self.wrap_index(x0 + 1, self.width),
        );
        let (ya, yb) = (
            self.wrap_index(y0, self.height),
            self.wrap_index(y0 + 1, self.height),
        );
        let top = texel(xa, ya) * (1.0 - fx) + texel(xb, ya) * fx;
        let bottom = texel(xa, yb) * (1.0 - fx) + texel(xb, yb) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}
