//! Saving and loading caches (`cache_file`): reuse across frames of a
//! static scene. Records are stored in world space (f64 positions; render
//! space moves with the camera) in a little-endian binary file:
//! magic, version, level count, then per level κ, gradient flag, record
//! count and the records.

use super::record::Record;
use super::store::Cache;
use crate::{Error, Result};
use glam::{DVec3, Vec3};
use std::io::{Read, Write};
use std::path::Path;

const MAGIC: &[u8; 8] = b"PNBRIC01";

fn put_f32(out: &mut Vec<u8>, x: f32) {
    out.extend_from_slice(&x.to_le_bytes());
}

fn put_v3(out: &mut Vec<u8>, v: Vec3) {
    for c in v.to_array() {
        put_f32(out, c);
    }
}

/// Write the caches (render space, camera at `origin` in world space).
pub fn save(path: &Path, caches: &[Cache], origin: DVec3) -> Result<()> {
    let out = to_bytes(caches, origin);
    let err = |e: std::io::Error| {
        Error::Runtime(format!(
            "ic: cannot write cache_file {}: {e}",
            path.display()
        ))
    };
    let mut f = std::fs::File::create(path).map_err(err)?;
    f.write_all(&out).map_err(err)
}

/// The caches in the file format, records in world space (what a render session keeps
/// in memory between renders of an unchanged scene).
pub fn to_bytes(caches: &[Cache], origin: DVec3) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(caches.len() as u32).to_le_bytes());
    for c in caches {
        put_f32(&mut out, c.kappa);
        out.push(c.gradients as u8);
        out.extend_from_slice(&(c.records.len() as u64).to_le_bytes());
        for r in &c.records {
            let w = r.p.as_dvec3() + origin;
            for x in w.to_array() {
                out.extend_from_slice(&x.to_le_bytes());
            }
            put_v3(&mut out, r.n);
            for x in [r.r, r.r_min, r.r_max] {
                put_f32(&mut out, x);
            }
            put_v3(&mut out, r.e);
            for g in r.grad_t.iter().chain(&r.grad_r) {
                put_v3(&mut out, *g);
            }
        }
    }
    out
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        let s = self.b.get(self.at..self.at + n)?;
        self.at += n;
        Some(s)
    }
    fn f32(&mut self) -> Option<f32> {
        Some(f32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn f64(&mut self) -> Option<f64> {
        Some(f64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn v3(&mut self) -> Option<Vec3> {
        Some(Vec3::new(self.f32()?, self.f32()?, self.f32()?))
    }
}

/// Read caches written by [`save`] into `empty` (fresh caches of the
/// render: bounds and flags); the file must have as many levels with the
/// same κ and gradient flag.
pub fn load(path: &Path, empty: &mut [Cache], origin: DVec3) -> Result<()> {
    let name = format!("setting 'cache_file' = {}", path.display());
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(|e| Error::Invalid(format!("ic: {name}: cannot read it ({e})")))?;
    from_bytes(&bytes, empty, origin, &name)
}

/// [`load`] from bytes written by [`to_bytes`]; `name` says where they came from in errors.
pub fn from_bytes(bytes: &[u8], empty: &mut [Cache], origin: DVec3, name: &str) -> Result<()> {
    let bad = |why: &str| Error::Invalid(format!("ic: {name}: {why}"));
    let mut r = Reader { b: bytes, at: 0 };
    if r.take(8) != Some(MAGIC.as_slice()) {
        return Err(bad("not a penumbra irradiance-cache file"));
    }
    let trunc = || bad("truncated file");
    let levels = r.u32().ok_or_else(trunc)? as usize;
    if levels != empty.len() {
        return Err(bad(&format!(
            "it holds {levels} cache levels, this render uses {} (secondary / cache_levels differ)",
            empty.len()
        )));
    }
    for c in empty.iter_mut() {
        let kappa = r.f32().ok_or_else(trunc)?;
        let grad = r.take(1).ok_or_else(trunc)?[0] != 0;
        if kappa != c.kappa || grad != c.gradients {
            return Err(bad(&format!(
                "it was built with kappa = {kappa}, gradients = {grad}; this render has kappa = {}, gradients = {}",
                c.kappa, c.gradients
            )));
        }
        let n = r.u64().ok_or_else(trunc)?;
        if n > (bytes.len() as u64) / 100 {
            return Err(trunc());
        }
        for _ in 0..n {
            let w = DVec3::new(
                r.f64().ok_or_else(trunc)?,
                r.f64().ok_or_else(trunc)?,
                r.f64().ok_or_else(trunc)?,
            );
            let p = (w - origin).as_vec3();
            let nrm = r.v3().ok_or_else(trunc)?;
            let (rr, rmin, rmax) = (
                r.f32().ok_or_else(trunc)?,
                r.f32().ok_or_else(trunc)?,
                r.f32().ok_or_else(trunc)?,
            );
            let e = r.v3().ok_or_else(trunc)?;
            let mut g = [Vec3::ZERO; 6];
            for x in &mut g {
                *x = r.v3().ok_or_else(trunc)?;
            }
            let rec = Record {
                p,
                n: nrm,
                r: rr,
                r_min: rmin,
                r_max: rmax,
                e,
                grad_t: [g[0], g[1], g[2]],
                grad_r: [g[3], g[4], g[5]],
            };
            if !rec.is_finite() || !(rec.r > 0.0) {
                return Err(bad("a record has non-finite or non-positive values"));
            }
            c.insert_exact(rec);
        }
    }
    if r.at != bytes.len() {
        return Err(bad("trailing bytes"));
    }
    Ok(())
}
