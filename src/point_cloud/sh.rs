//! Real spherical harmonics of order 2 (9 coefficients), as Christensen's
//! point-based colour bleeding stores a cluster's projected area and power:
//! a one-sided disk of area A and normal n seen from direction ω has
//! projected area A·max(0, n·ω), a clamped cosine, whose projection is
//! zonal: c_lm = A · Â_l · Y_lm(n) with Â = (π, 2π/3, π/4) (Ramamoorthi and
//! Hanrahan). A cluster's coefficients are the sums over its disks.

use glam::Vec3;
use std::f32::consts::PI;

/// Number of coefficients (l ≤ 2).
pub const N: usize = 9;

/// Y_lm(ω) for a unit direction, in the order (0,0), (1,−1), (1,0), (1,1), (2,−2) … (2,2).
#[inline]
pub fn basis(w: Vec3) -> [f32; N] {
    let (x, y, z) = (w.x, w.y, w.z);
    [
        0.282_094_8,
        0.488_602_5 * y,
        0.488_602_5 * z,
        0.488_602_5 * x,
        1.092_548_4 * x * y,
        1.092_548_4 * y * z,
        0.315_391_57 * (3.0 * z * z - 1.0),
        1.092_548_4 * x * z,
        0.546_274_2 * (x * x - y * y),
    ]
}

/// The clamped cosine's zonal factors Â_l per coefficient.
const CLAMPED_COS: [f32; N] = [
    PI,
    2.0 * PI / 3.0,
    2.0 * PI / 3.0,
    2.0 * PI / 3.0,
    PI / 4.0,
    PI / 4.0,
    PI / 4.0,
    PI / 4.0,
    PI / 4.0,
];

/// Coefficients of A·max(0, n·ω) (a one-sided disk's projected area toward ω).
#[inline]
pub fn disk_area(n: Vec3, area: f32) -> [f32; N] {
    let y = basis(n);
    std::array::from_fn(|k| area * CLAMPED_COS[k] * y[k])
}

/// Σ c_k Y_k(ω) for scalar coefficients.
#[inline]
pub fn eval(c: &[f32; N], w: Vec3) -> f32 {
    let y = basis(w);
    c.iter().zip(y).map(|(a, b)| a * b).sum()
}

/// Σ c_k Y_k(ω) for RGB coefficients.
#[inline]
pub fn eval_rgb(c: &[Vec3; N], w: Vec3) -> Vec3 {
    let y = basis(w);
    c.iter().zip(y).fold(Vec3::ZERO, |s, (a, b)| s + *a * b)
}
