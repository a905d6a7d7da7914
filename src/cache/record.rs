//! One cache record: what the lecture's `InsertIntoCache` stores.

use crate::Rgb;
use glam::Vec3;

/// A cached value (irradiance, or ambient occlusion) at a surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// Position (render space).
    pub p: Vec3,
    /// Unit shading normal on the side the hemisphere was sampled.
    pub n: Vec3,
    /// Validity radius R (world units): harmonic mean of the hemisphere
    /// rays' distances, clamped to [r_min, r_max], limited by the gradient
    /// and by neighbour clamping.
    pub r: f32,
    /// R_min and R_max of the record (pixel footprints at `p`, in world units).
    pub r_min: f32,
    pub r_max: f32,
    /// The value E (irradiance W/m², or occlusion A in [0, 1]).
    pub e: Rgb,
    /// Translation gradient ∇ₜE, one vector per colour channel.
    pub grad_t: [Vec3; 3],
    /// Rotation gradient ∇ᵣE, one vector per colour channel.
    pub grad_r: [Vec3; 3],
}

impl Record {
    /// clamp(2R, R_min, R_max): the weight's distance scale.
    #[inline]
    pub fn scale(&self) -> f32 {
        (2.0 * self.r).clamp(self.r_min, self.r_max.max(self.r_min))
    }

    /// Distance from `p` beyond which the weight is ≤ 0 (the sphere the
    /// octree stores the record in).
    #[inline]
    pub fn reach(&self, kappa: f32) -> f32 {
        self.scale() / kappa
    }

    /// E_i(p) = E_i + (n_i × n)·∇ᵣE_i + (p − p_i)·∇ₜE_i, the gradient terms
    /// limited to ±[`GRADIENT_REACH`]·E_i per channel (without gradients: E_i).
    /// Symmetric, so it never biases the way a clamp at 0 alone does (steep
    /// gradients near occluders extrapolated below 0 made sparse caches
    /// overestimate: AO on the Cornell box +1.5 % → +0.8 %).
    #[inline]
    pub fn extrapolate(&self, p: Vec3, n: Vec3, gradients: bool) -> Rgb {
        if !gradients {
            return self.e;
        }
        let axis = self.n.cross(n);
        let dp = p - self.p;
        let mut e = self.e;
        for c in 0..3 {
            let t = axis.dot(self.grad_r[c]) + dp.dot(self.grad_t[c]);
            e[c] += t.clamp(-GRADIENT_REACH * self.e[c], GRADIENT_REACH * self.e[c]);
        }
        e
    }

    pub fn is_finite(&self) -> bool {
        self.p.is_finite()
            && self.n.is_finite()
            && self.r.is_finite()
            && self.r_min.is_finite()
            && self.r_max.is_finite()
            && self.e.is_finite()
            && self.grad_t.iter().all(|g| g.is_finite())
            && self.grad_r.iter().all(|g| g.is_finite())
    }
}

/// The most the gradient terms may change a record's value, as a fraction of it.
pub const GRADIENT_REACH: f32 = 0.5;

/// Luminance weights (Rec. 709) for scalar decisions (gradient limit).
pub const LUMINANCE: Vec3 = Vec3::new(0.2126, 0.7152, 0.0722);

impl Record {
    /// The record of query `q` from its hemisphere estimate, with R_min and R_max given in
    /// pixel footprints at the query (`r_px`).
    pub fn for_query(
        q: &super::Query,
        est: &super::hemisphere::Estimate,
        (r_min_px, r_max_px): (f32, f32),
        rule: RadiusRule,
        gradient_limit: bool,
    ) -> Record {
        let (r_min, r_max) = (r_min_px * q.footprint, r_max_px * q.footprint);
        Record::from_estimate(q.si.p, q.n, est, r_min, r_max, rule, gradient_limit)
    }

    /// A record from a hemisphere estimate: R = the rays' harmonic-mean
    /// (or minimum) distance clamped to [r_min, r_max], then limited by the gradient
    /// (R ≤ E/‖∇ₜE‖ in luminance, not below r_min).
    pub fn from_estimate(
        p: Vec3,
        n: Vec3,
        est: &super::hemisphere::Estimate,
        r_min: f32,
        r_max: f32,
        rule: RadiusRule,
        gradient_limit: bool,
    ) -> Record {
        let r_max = r_max.max(r_min);
        let d = match rule {
            RadiusRule::Harmonic => est.harmonic,
            RadiusRule::Minimum => est.min_dist,
        };
        let mut r = d.clamp(r_min, r_max);
        let lum = est.e.dot(LUMINANCE);
        let g = (est.grad_t[0] * LUMINANCE.x
            + est.grad_t[1] * LUMINANCE.y
            + est.grad_t[2] * LUMINANCE.z)
            .length();
        if gradient_limit && g > 0.0 && lum > 0.0 {
            r = r.min(lum / g).max(r_min);
        }
        Record {
            p,
            n,
            r,
            r_min,
            r_max,
            e: est.e,
            grad_t: est.grad_t,
            grad_r: est.grad_r,
        }
    }
}

/// Which distance of the hemisphere rays becomes R.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RadiusRule {
    /// MN / Σ 1/r_jk (Ward's split-sphere bound).
    Harmonic,
    /// min r_jk.
    Minimum,
}
