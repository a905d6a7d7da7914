//! Magic Texture: nested sines and cosines of the coordinates (Cycles `svm_magic`), the
//! coordinates first wrapped to [0, 2π) against float blow-up, the scale applied inside.

use glam::Vec3;
use std::f32::consts::TAU;

/// The colour at `p` for turbulence `depth` (0–10) and `distortion`.
pub fn magic(p: Vec3, scale: f32, depth: i32, distortion: f32) -> Vec3 {
    let (px, py, pz) = (p.x % TAU, p.y % TAU, p.z % TAU);
    let k = 5.0 * scale;
    let mut x = ((px + py + pz) * k).sin();
    let mut y = ((-px + py - pz) * k).cos();
    let mut z = -((-px - py + pz) * k).cos();
    let d = distortion;
    if depth > 0 {
        x *= d;
        y *= d;
        z *= d;
        // each level replaces one component by a trigonometric function of all three
        for level in 0..depth.min(10) {
            match level {
                0 => y = -(x - y + z).cos() * d,
                1 => x = (x - y - z).cos() * d,
                2 => z = (-x - y - z).sin() * d,
                3 => x = -(-x + y - z).cos() * d,
                4 => y = -(-x + y + z).sin() * d,
                5 => y = -(-x + y + z).cos() * d,
                6 => x = (x + y + z).cos() * d,
                7 => z = (x + y - z).sin() * d,
                8 => x = -(-x - y + z).cos() * d,
                _ => y = -(x - y + z).sin() * d,
            }
        }
    }
    if d != 0.0 {
        let d2 = 2.0 * d;
        x /= d2;
        y /= d2;
        z /= d2;
    }
    Vec3::new(0.5 - x, 0.5 - y, 0.5 - z)
}
