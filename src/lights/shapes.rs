//! Ray hits with the analytic light shapes (sphere, rect, disk).

use glam::Vec3;

pub fn intersect_sphere(c: Vec3, r: f32, o: Vec3, d: Vec3, tmax: f32) -> Option<(f32, Vec3)> {
    // Solve |o + t d − c|² = r² in a numerically careful form (pbrt-v4 style
    // discriminant via the closest-approach vector).
    let f = o - c;
    let a = d.length_squared();
    let b = -f.dot(d);
    let l = f + d * (b / a);
    let disc = r * r - l.length_squared();
    if disc < 0.0 {
        return None;
    }
    let sq = (a * disc).sqrt();
    let q = if b > 0.0 { b + sq } else { b - sq };
    let (mut t0, mut t1) = (
        q / a,
        if q != 0.0 {
            (f.length_squared() - r * r) / q
        } else {
            q / a
        },
    );
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    let t = if t0 > 0.0 { t0 } else { t1 };
    if !(t > 0.0 && t < tmax) {
        return None;
    }
    let n = ((o + d * t) - c).normalize();
    Some((t, n))
}

pub fn intersect_parallelogram(
    (c, ex, ey, n): (Vec3, Vec3, Vec3, Vec3),
    (o, d, tmax): (Vec3, Vec3, f32),
    ellipse: bool,
) -> Option<(f32, Vec3)> {
    let dn = d.dot(n);
    if dn == 0.0 {
        return None;
    }
    let t = (c - o).dot(n) / dn;
    if !(t > 0.0 && t < tmax) {
        return None;
    }
    let q = o + d * t - c;
    let u = q.dot(ex) / ex.length_squared();
    let v = q.dot(ey) / ey.length_squared();
    let inside = if ellipse {
        u * u + v * v <= 1.0
    } else {
        u.abs() <= 1.0 && v.abs() <= 1.0
    };
    inside.then_some((t, n))
}
