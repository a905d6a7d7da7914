//! The memory budget: before a structure whose size the user controls (a photon map, a
//! VPL set, a point cloud, an irradiance cache, the film, the BVH) is allocated, its
//! estimated bytes plus what the engine holds already must fit `max_memory`; else a clear
//! error names the structure, the estimate and the setting. Default: 75 % of physical
//! memory.

use crate::{Error, Result, alloc};

/// Where the limit came from (for the error message).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitSource {
    /// The `max_memory` setting.
    Setting,
    /// 75 % of the machine's physical memory (`max_memory` = 0).
    Physical,
    /// No limit known (physical memory unreadable and `max_memory` = 0).
    Unknown,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryBudget {
    /// Bytes the engine may hold at once (live Rust allocations, [`alloc::current_bytes`]).
    pub limit: u64,
    pub source: LimitSource,
}

/// The share of physical memory a render may use when `max_memory` is 0.
pub const DEFAULT_SHARE: f64 = 0.75;

impl Default for MemoryBudget {
    fn default() -> Self {
        MemoryBudget::from_setting(0)
    }
}

impl MemoryBudget {
    /// `max_memory` in bytes; 0 = [`DEFAULT_SHARE`] of physical memory.
    pub fn from_setting(max_memory: u64) -> MemoryBudget {
        if max_memory > 0 {
            return MemoryBudget {
                limit: max_memory,
                source: LimitSource::Setting,
            };
        }
        match physical_memory() {
            Some(b) => MemoryBudget {
                limit: (b as f64 * DEFAULT_SHARE) as u64,
                source: LimitSource::Physical,
            },
            None => MemoryBudget {
                limit: u64::MAX,
                source: LimitSource::Unknown,
            },
        }
    }

    /// No limit (tests and tools that build structures outside a render).
    pub fn unlimited() -> MemoryBudget {
        MemoryBudget {
            limit: u64::MAX,
            source: LimitSource::Unknown,
        }
    }

    fn describe_limit(&self) -> String {
        match self.source {
            LimitSource::Setting => format!("max_memory = {}", fmt_bytes(self.limit)),
            LimitSource::Physical => format!(
                "max_memory = {} (the default: {:.0} % of physical memory)",
                fmt_bytes(self.limit),
                DEFAULT_SHARE * 100.0
            ),
            LimitSource::Unknown => "max_memory (unlimited)".into(),
        }
    }

    /// Whether `bytes` more fit beside what the engine holds now.
    pub fn fits(&self, bytes: u64) -> bool {
        (alloc::current_bytes() as u64).saturating_add(bytes) <= self.limit
    }

    /// Err naming `what` (e.g. "pm: the global photon map"), the estimate and how it was
    /// made (`how`, e.g. "1000000000 paths × 1.3 photons × 72 B") when `bytes` do not fit.
    pub fn check(&self, what: &str, bytes: u64, how: &str, fix: &str) -> Result<()> {
        if self.fits(bytes) {
            return Ok(());
        }
        Err(self.over(what, bytes, how, fix))
    }

    /// The over-budget error (see [`Self::check`]).
    pub fn over(&self, what: &str, bytes: u64, how: &str, fix: &str) -> Error {
        let held = alloc::current_bytes() as u64;
        let how = if how.is_empty() {
            String::new()
        } else {
            format!(" ({how})")
        };
        Error::Invalid(format!(
            "{what} would need about {}{how}, beside the {} the engine holds, over {}; {fix} or raise max_memory",
            fmt_bytes(bytes),
            fmt_bytes(held),
            self.describe_limit()
        ))
    }
}

/// Bytes as "1.5 GB" (powers of 1000, as the setting is read).
pub fn fmt_bytes(b: u64) -> String {
    let b = b as f64;
    if b >= 1e12 {
        format!("{:.1} TB", b / 1e12)
    } else if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else if b >= 1e3 {
        format!("{:.1} kB", b / 1e3)
    } else {
        format!("{b:.0} B")
    }
}

/// The machine's physical memory in bytes (Linux: /proc/meminfo; None elsewhere).
pub fn physical_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// A vector of capacity `n`, or an error naming `what` when the allocator refuses
/// (instead of aborting the process).
pub fn try_vec<T>(n: usize, what: &str) -> Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        Error::Runtime(format!(
            "{what}: out of memory allocating {}",
            fmt_bytes((n as u64).saturating_mul(std::mem::size_of::<T>() as u64))
        ))
    })?;
    Ok(v)
}

/// `v.try_reserve(extra)` as an error naming `what`.
pub fn try_reserve<T>(v: &mut Vec<T>, extra: usize, what: &str) -> Result<()> {
    v.try_reserve(extra).map_err(|_| {
        Error::Runtime(format!(
            "{what}: out of memory allocating {}",
            fmt_bytes((extra as u64).saturating_mul(std::mem::size_of::<T>() as u64))
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn over_the_setting_names_it_and_the_estimate() {
        let b = MemoryBudget::from_setting(1_000_000);
        assert!(b.check("x", 10, "", "").is_ok() || alloc::current_bytes() > 999_990);
        let e = b.check(
            "pm: the global photon map",
            5_000_000_000,
            "",
            "lower `photons`",
        );
        let m = e.unwrap_err().to_string();
        assert!(m.contains("max_memory = 1.0 MB"), "{m}");
        assert!(m.contains("5.0 GB"), "{m}");
        assert!(m.contains("global photon map"), "{m}");
    }

    #[test]
    fn default_is_a_share_of_physical_memory() {
        let b = MemoryBudget::from_setting(0);
        if let Some(p) = physical_memory() {
            assert_eq!(b.source, LimitSource::Physical);
            assert!((b.limit as f64 - 0.75 * p as f64).abs() < 1e6);
        }
    }

    #[test]
    fn refused_allocation_is_an_error() {
        let v = try_vec::<u64>(usize::MAX / 4, "test");
        assert!(v.unwrap_err().to_string().contains("out of memory"));
    }
}
