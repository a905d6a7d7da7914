//! Checker Texture (Cycles `svm_checker`): 1 on the cells where the parities of
//! ⌊x⌋, ⌊y⌋, ⌊z⌋ say so, after Blender's tiny offset against unit-coordinate ties.

use glam::Vec3;

pub fn checker(p: Vec3) -> f32 {
    let q = (p + Vec3::splat(0.000_001)) * 0.999_999;
    let xi = (q.x.floor() as i32).abs();
    let yi = (q.y.floor() as i32).abs();
    let zi = (q.z.floor() as i32).abs();
    if ((xi % 2 == yi % 2) as i32) == zi % 2 {
        1.0
    } else {
        0.0
    }
}
