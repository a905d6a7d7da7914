//! Secondary estimators: where the radiance L_jk of a hemisphere ray comes
//! from (emission at the ray's first hit is never counted: it is direct
//! light, which the surrounding integrator adds by next-event estimation).

use super::walk::AtDiffuse;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Secondary {
    /// Direct illumination at the ray's hit only (one diffuse bounce).
    Direct,
    /// Path tracing from the hit (all bounces, unbiased per ray).
    Path,
    /// Direct light at the hit plus a query into a second irradiance cache
    /// (itself filled with this rule, `levels` caches deep; the last one
    /// uses `Direct`): multi-bounce.
    Cache { levels: u32 },
    /// Direct light at the ray's first diffuse hit plus the irradiance there
    /// from a photon map of indirect light (photons stored after ≥ 1 bounce,
    /// `photons` emitted, `photon_nearest` nearest): multi-bounce, blotchy
    /// per ray but smooth once M×N rays average it.
    Photon,
}

/// The `secondary` setting: a [`Secondary`] without its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SecondaryKind {
    Direct,
    Path,
    Cache,
    Photon,
}

impl Secondary {
    /// The estimator of the setting; `cache_levels` for `Cache` (at least 1).
    pub fn new(kind: SecondaryKind, cache_levels: u32) -> Secondary {
        match kind {
            SecondaryKind::Direct => Secondary::Direct,
            SecondaryKind::Path => Secondary::Path,
            SecondaryKind::Cache => Secondary::Cache {
                levels: cache_levels.max(1),
            },
            SecondaryKind::Photon => Secondary::Photon,
        }
    }

    /// Number of caches: the primary one plus the secondary chain.
    pub fn cache_count(&self) -> usize {
        match self {
            Secondary::Cache { levels } => 1 + *levels as usize,
            _ => 1,
        }
    }

    /// What a hemisphere ray of a record at cache level `level` (0 = the
    /// primary cache) of `count` does at the surface it hits.
    pub fn policy(&self, level: usize, count: usize) -> AtDiffuse {
        match self {
            Secondary::Direct => AtDiffuse::DirectOnly,
            // stop at the first diffuse surface with its direct light; the endpoint's
            // indirect irradiance comes from the photon map (Gatherer::shoot)
            Secondary::Photon => AtDiffuse::Gather,
            Secondary::Path => AtDiffuse::Continue,
            Secondary::Cache { .. } => {
                if level + 1 < count {
                    AtDiffuse::Gather
                } else {
                    AtDiffuse::DirectOnly
                }
            }
        }
    }
}
