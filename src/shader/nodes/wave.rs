//! Wave Texture: bands or rings along an axis, a sine / saw / triangle profile, optionally
//! distorted by normalised fBM noise (Cycles `svm_wave`).

use super::perlin::fbm;
use glam::Vec3;
use std::f32::consts::{FRAC_PI_2, TAU};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WaveKind {
    /// Bands along x, y, z, or the diagonal (3).
    Bands(u8),
    /// Rings around x, y, z, or spherical (3).
    Rings(u8),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Profile {
    Sin,
    Saw,
    Tri,
}

impl Profile {
    pub fn parse(s: &str) -> Option<Profile> {
        match s.to_ascii_lowercase().as_str() {
            "sin" => Some(Profile::Sin),
            "saw" => Some(Profile::Saw),
            "tri" => Some(Profile::Tri),
            _ => None,
        }
    }
}

/// Axis index of a direction name (x, y, z, and `last` = diagonal / spherical).
pub fn axis(s: &str, last: &str) -> Option<u8> {
    match s.to_ascii_lowercase().as_str() {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        o if o == last => Some(3),
        _ => None,
    }
}

pub struct WaveParams {
    pub kind: WaveKind,
    pub profile: Profile,
    pub distortion: f32,
    pub detail: f32,
    pub detail_scale: f32,
    pub detail_roughness: f32,
    pub phase: f32,
}

/// The wave at `p` (already multiplied by the scale).
pub fn wave(w: &WaveParams, p: Vec3) -> f32 {
    let p = (p + Vec3::splat(0.000_001)) * 0.999_999;
    let mut n = match w.kind {
        WaveKind::Bands(a) => match a {
            0 => p.x * 20.0,
            1 => p.y * 20.0,
            2 => p.z * 20.0,
            _ => (p.x + p.y + p.z) * 10.0,
        },
        WaveKind::Rings(a) => {
            let rp = match a {
                0 => p * Vec3::new(0.0, 1.0, 1.0),
                1 => p * Vec3::new(1.0, 0.0, 1.0),
                2 => p * Vec3::new(1.0, 1.0, 0.0),
                _ => p,
            };
            rp.length() * 20.0
        }
    };
    n += w.phase;
    if w.distortion != 0.0 {
        n += w.distortion
            * (fbm(p * w.detail_scale, w.detail, w.detail_roughness, 2.0, true) * 2.0 - 1.0);
    }
    match w.profile {
        Profile::Sin => 0.5 + 0.5 * (n - FRAC_PI_2).sin(),
        Profile::Saw => {
            let n = n / TAU;
            n - n.floor()
        }
        Profile::Tri => {
            let n = n / TAU;
            (n - (n + 0.5).floor()).abs() * 2.0
        }
    }
}
