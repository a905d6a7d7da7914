//! The mutations as moves between two paths: what a proposal changed (so its reverse is
//! known) and the density T(from → to) of each, from the paths' vertex densities. The
//! chain accepts with min(1, f(y) T(y → x) / (f(x) T(x → y))).

use super::path::PathState;
use super::regenerate::gap_density;
use super::trace::{dir, direction_density, exp_density};
use crate::subpath::path_space::{conversion, delta_jacobian};
use crate::world::RenderScene;

/// The mutation types, in the order of their selection weights and acceptance counts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Large,
    Bidirectional,
    Lens,
    Caustic,
    MultiChain,
}

impl Kind {
    pub const ALL: [Kind; 5] = [
        Kind::Large,
        Kind::Bidirectional,
        Kind::Lens,
        Kind::Caustic,
        Kind::MultiChain,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Kind::Large => "large_step",
            Kind::Bidirectional => "bidirectional",
            Kind::Lens => "lens",
            Kind::Caustic => "caustic",
            Kind::MultiChain => "multi_chain",
        }
    }
}

/// The sizes the mutations use.
#[derive(Clone, Copy, Debug)]
pub struct Sizes {
    pub max_depth: usize,
    /// Lens perturbation radius range on the film (pixels).
    pub lens_radius: (f32, f32),
    /// Caustic and multi-chain perturbation angle range (radians).
    pub angle: (f32, f32),
    /// Full-frame pixels W·H (film density to solid angle).
    pub frame_pixels: f64,
}

/// What a proposal changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Move {
    /// A fresh path (independent of the current one).
    Large,
    /// z_{l+1} … z_{m−1} deleted (m − l edges; l = −1 / m = k + 1: the light / lens
    /// end too), `added` edges put in their place.
    Bidirectional { l: isize, m: usize, added: usize },
    /// New film position, the camera's specular chain(s) retraced down to vertex `c`,
    /// joined to z_{c−1} (lens and multi-chain perturbations).
    Lens { c: usize },
    /// The direction leaving z_a perturbed, the specular chain retraced to z_{k−1},
    /// joined to the lens.
    Caustic { a: usize },
}

/// Veach's deletion probabilities by deleted edges: 1/4, 1/2, then 2^−e (normalised over
/// 1 … k + 1).
fn deletion_weight(e: usize) -> f64 {
    match e {
        1 => 0.25,
        2 => 0.5,
        _ => 0.5f64.powi(e as i32),
    }
}

pub fn deletion_pmf(e: usize, k: usize) -> f64 {
    if e == 0 || e > k + 1 {
        return 0.0;
    }
    let sum: f64 = (1..=k + 1).map(deletion_weight).sum();
    deletion_weight(e) / sum
}

/// The added edge counts allowed after deleting `e` of `k` (new length 1 … max_depth;
/// deleting one edge and adding one back is no move).
pub fn addition_range(e: usize, k: usize, max_depth: usize) -> std::ops::RangeInclusive<usize> {
    let lo = if e == 1 {
        2
    } else {
        (e + 1).saturating_sub(k).max(1)
    };
    lo..=(e + max_depth).saturating_sub(k)
}

/// Probability of adding `a` edges after deleting `e`: ∝ 2^−|a − e| (the same length most
/// often).
pub fn addition_pmf(a: usize, e: usize, k: usize, max_depth: usize) -> f64 {
    let r = addition_range(e, k, max_depth);
    if !r.contains(&a) {
        return 0.0;
    }
    let w = |x: usize| 0.5f64.powi((x as i64 - e as i64).unsigned_abs() as i32);
    w(a) / r.map(w).sum::<f64>()
}

impl Move {
    /// The move that undoes this one (from the result back to the source), given the
    /// source's segments.
    pub fn reverse(self) -> Move {
        match self {
            Move::Bidirectional { l, m, added } => Move::Bidirectional {
                l,
                m: (l + added as isize) as usize,
                added: (m as isize - l) as usize,
            },
            other => other,
        }
    }

    /// T(from → to): the density of proposing `to` from `from` by this move.
    pub fn density(self, scene: &RenderScene, sz: &Sizes, from: &PathState, to: &PathState) -> f64 {
        let (zf, zt) = (&from.z, &to.z);
        match self {
            Move::Large => {
                let k = to.segments();
                let n = k + 1;
                let sum: f64 = (0..n)
                    .map(|s| gap_density(scene, zt, &to.dens, (-1, k + 1), s))
                    .sum();
                sum / (n as f64 * sz.max_depth as f64)
            }
            Move::Bidirectional { l, m, added } => {
                let k = from.segments();
                let e = (m as isize - l) as usize;
                let positions = (k + 3 - e) as f64;
                let pd = deletion_pmf(e, k) / positions;
                let pa = addition_pmf(added, e, k, sz.max_depth);
                let n = added - 1;
                let m_to = (l + added as isize) as usize;
                let sum: f64 = (0..=n)
                    .map(|s| gap_density(scene, zt, &to.dens, (l, m_to), s))
                    .sum();
                pd * pa * sum / (n + 1) as f64
            }
            Move::Lens { c } => {
                let k = to.segments();
                let r = (to.film - from.film).length() as f64;
                // log-uniform radius, uniform azimuth: 1 / (2π r² ln(r2/r1)) per pixel²
                let p_film = exp_density(sz.lens_radius, r)
                    / (std::f64::consts::TAU
                        * r.clamp(sz.lens_radius.0 as f64, sz.lens_radius.1 as f64));
                let lens = &zt[k];
                let pdf_dir = scene.camera.pdf_we(lens.p, dir(lens, &zt[k - 1])).1 as f64;
                let mut p = p_film * sz.frame_pixels * pdf_dir * conversion(lens, &zt[k - 1]);
                for i in c..k - 1 {
                    p *= conversion(&zt[i + 1], &zt[i]);
                    // a non-delta vertex inside the chain: its direction was perturbed
                    if i > c && !zt[i].delta {
                        p *= direction_density(
                            sz.angle,
                            dir(&zf[i], &zf[i - 1]),
                            dir(&zt[i], &zt[i - 1]),
                        );
                    }
                }
                if k - 1 > c && !zt[k - 1].delta {
                    p *= direction_density(
                        sz.angle,
                        dir(&zf[k - 1], &zf[k - 2]),
                        dir(&zt[k - 1], &zt[k - 2]),
                    );
                }
                p
            }
            Move::Caustic { a } => {
                let k = to.segments();
                let mut p =
                    direction_density(sz.angle, dir(&zf[a], &zf[a + 1]), dir(&zt[a], &zt[a + 1]));
                for i in a..k - 1 {
                    p *= conversion(&zt[i], &zt[i + 1]);
                    // traced from the light side: each refraction's Jacobian into the
                    // contribution's measure (delta against the light-side direction)
                    if i > a {
                        p *= delta_jacobian(scene, &zt[i], &zt[i - 1], &zt[i + 1]);
                    }
                }
                p
            }
        }
    }
}

/// The outcome of proposing a mutation.
pub enum Proposal {
    /// The mutation does not apply to this path (a null move: the chain stays).
    NotApplicable,
    /// The proposal was no path (a walk ended, a connection was occluded, f = 0).
    Failed,
    Moved {
        y: PathState,
        mv: Move,
    },
}
