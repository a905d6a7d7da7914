//! The GGX (Trowbridge–Reitz) microfacet distribution with the height-correlated
//! Smith masking–shadowing term, and sampling of the distribution of visible
//! normals (Heitz, "Sampling the GGX Distribution of Visible Normals", JCGT 2018).
//!
//! All directions are in the local shading frame (+Z = macro normal). The
//! distribution is even in each of x, y and (for Λ) z, so directions below the
//! surface are handled through |z|.

use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

/// A lobe is a delta (mirror / ideal refraction) when αx·αy is at or below this
/// (Cycles' threshold; roughness ≈ 0.018 for an isotropic lobe).
pub const DELTA_ALPHA2: f32 = 1e-7;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ggx {
    pub ax: f32,
    pub ay: f32,
}

impl Ggx {
    pub fn new(ax: f32, ay: f32) -> Ggx {
        Ggx { ax, ay }
    }

    /// Disney / Cycles mapping: α = roughness², aspect = √(1 − 0.9·anisotropic),
    /// αx = α / aspect, αy = α · aspect (anisotropy stretches along the frame's x).
    pub fn from_roughness(roughness: f32, anisotropic: f32) -> Ggx {
        let a = roughness * roughness;
        let aspect = (1.0 - 0.9 * anisotropic.clamp(0.0, 1.0)).sqrt();
        Ggx {
            ax: a / aspect,
            ay: a * aspect,
        }
    }

    /// True if the lobe is treated as a delta (no eval / pdf, only sample).
    #[inline]
    pub fn is_delta(&self) -> bool {
        self.ax * self.ay <= DELTA_ALPHA2
    }

    /// The isotropic roughness used for the albedo tables: (αx αy)^¼.
    #[inline]
    pub fn table_roughness(&self) -> f32 {
        (self.ax * self.ay).sqrt().sqrt()
    }

    /// D(h): normal distribution, for h in the upper hemisphere.
    #[inline]
    pub fn d(&self, h: Vec3) -> f32 {
        if h.z <= 0.0 {
            return 0.0;
        }
        let x = h.x / self.ax;
        let y = h.y / self.ay;
        let t = x * x + y * y + h.z * h.z;
        1.0 / (PI * self.ax * self.ay * t * t)
    }

    /// Smith Λ(w); even in w.z.
    #[inline]
    pub fn lambda(&self, w: Vec3) -> f32 {
        let z2 = w.z * w.z;
        if z2 == 0.0 {
            return f32::INFINITY;
        }
        let a2t2 = (w.x * w.x * self.ax * self.ax + w.y * w.y * self.ay * self.ay) / z2;
        0.5 * ((1.0 + a2t2).sqrt() - 1.0)
    }

    /// Smith masking G1(w).
    #[inline]
    pub fn g1(&self, w: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// Height-correlated masking–shadowing G2(wo, wi).
    #[inline]
    pub fn g2(&self, wo: Vec3, wi: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(wo) + self.lambda(wi))
    }

    /// Sample a visible normal for a viewer at `w` (w.z ≥ 0); the result has h.z ≥ 0.
    pub fn sample_visible(&self, w: Vec3, u: Vec2) -> Vec3 {
        // stretch to the hemisphere configuration
        let v = Vec3::new(self.ax * w.x, self.ay * w.y, w.z).normalize();
        let len2 = v.x * v.x + v.y * v.y;
        let t1 = if len2 > 0.0 {
            Vec3::new(-v.y, v.x, 0.0) / len2.sqrt()
        } else {
            Vec3::X
        };
        let t2 = v.cross(t1);
        // uniform point on the disk, warped to the projected visible half
        let r = u.x.sqrt();
        let phi = TAU * u.y;
        let p1 = r * phi.cos();
        let mut p2 = r * phi.sin();
        let s = 0.5 * (1.0 + v.z);
        p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * p2;
        let n = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * v;
        // unstretch
        Vec3::new(self.ax * n.x, self.ay * n.y, n.z.max(1e-7)).normalize()
    }

    /// Density of [`Ggx::sample_visible`] for a viewer at ±`w` (either side):
    /// G1(w) |w·h| D(h) / |w.z|. The caller rejects back-facing normals.
    #[inline]
    pub fn pdf_visible(&self, w: Vec3, h: Vec3) -> f32 {
        let cz = w.z.abs();
        if cz == 0.0 {
            return 0.0;
        }
        self.g1(w) * w.dot(h).abs() * self.d(h) / cz
    }

    /// Reflection part shared by every microfacet lobe, for wo, wi both in the
    /// upper hemisphere: returns (D G2 / (4 μo μi), wo·h, pdf of reflecting a
    /// sampled visible normal). None if there is no valid half vector.
    #[inline]
    pub fn reflection(&self, wo: Vec3, wi: Vec3) -> Option<(f32, f32, f32)> {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return None;
        }
        let h = wo + wi;
        let l2 = h.length_squared();
        if l2 <= 0.0 {
            return None;
        }
        let h = h / l2.sqrt();
        let c = wo.dot(h);
        if c <= 0.0 {
            return None;
        }
        let d = self.d(h);
        let f = d * self.g2(wo, wi) / (4.0 * wo.z * wi.z);
        let pdf = self.g1(wo) * d / (4.0 * wo.z);
        Some((f, c, pdf))
    }

    /// [`Ggx::reflection`] at (wo, wi) and the pdf of [`Ggx::reflection`] at (wi, wo)
    /// together (the half vector, D and both Λ computed once), bit for bit the two calls'
    /// values: (forward (f, wo·h, pdf), reverse pdf; 0 where that call gives None).
    #[inline]
    pub fn reflection_pair(&self, wo: Vec3, wi: Vec3) -> (Option<(f32, f32, f32)>, f32) {
        if wo.z <= 0.0 || wi.z <= 0.0 {
            return (None, 0.0);
        }
        let h = wo + wi;
        let l2 = h.length_squared();
        if l2 <= 0.0 {
            return (None, 0.0);
        }
        let h = h / l2.sqrt();
        let (c, c_rev) = (wo.dot(h), wi.dot(h));
        if c <= 0.0 && c_rev <= 0.0 {
            return (None, 0.0);
        }
        let d = self.d(h);
        let (lo, li) = (self.lambda(wo), self.lambda(wi));
        let fwd = (c > 0.0).then(|| {
            let f = d * (1.0 / (1.0 + lo + li)) / (4.0 * wo.z * wi.z);
            (f, c, (1.0 / (1.0 + lo)) * d / (4.0 * wo.z))
        });
        let rev = if c_rev > 0.0 {
            (1.0 / (1.0 + li)) * d / (4.0 * wi.z)
        } else {
            0.0
        };
        (fwd, rev)
    }

    /// Sample a reflected direction for wo (wo.z > 0): (wi, wo·h); None below the horizon.
    #[inline]
    pub fn sample_reflection(&self, wo: Vec3, u: Vec2) -> Option<(Vec3, f32)> {
        let h = self.sample_visible(wo, u);
        let c = wo.dot(h);
        let wi = reflect(wo, h);
        if wi.z <= 0.0 || c <= 0.0 {
            return None;
        }
        Some((wi, c))
    }
}

/// Mirror `w` about the unit normal `n`.
#[inline]
pub fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    2.0 * w.dot(n) * n - w
}

/// Refract `w` through the interface with unit normal `n` on the side of `w`
/// (w·n > 0); `eta` = η(other side) / η(side of w). None on total internal reflection.
#[inline]
pub fn refract(w: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let c = w.dot(n);
    let s2 = (1.0 - c * c).max(0.0) / (eta * eta);
    if s2 >= 1.0 {
        return None;
    }
    let ct = (1.0 - s2).sqrt();
    Some((-w / eta + (c / eta - ct) * n).normalize())
}
