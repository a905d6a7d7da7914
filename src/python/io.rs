//! Image files and image metrics: EXR / PNG writing, EXR / Radiance HDR
//! reading, and `error_metrics`.

use super::convert::{image_array, image_hwc, to_py};
use super::{guarded, to_pyerr};
use crate::film::{hdr, output};
use crate::metrics;
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::{Path, PathBuf};

/// Error of `img` against `ref` (RGB of [H,W,C] arrays): rel_mse, smape, mse, mean_ratio.
#[pyfunction]
#[pyo3(name = "error_metrics")]
pub fn py_error_metrics<'py>(
    py: Python<'py>,
    img: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let (a, h, w, c) = image_hwc(py, img, "image")?;
    let (b, h2, w2, c2) = image_hwc(py, reference, "reference")?;
    if (h, w) != (h2, w2) || c < 3 || c2 < 3 {
        return Err(PyValueError::new_err(format!(
            "error_metrics: image {h}x{w}x{c} and reference {h2}x{w2}x{c2} must be the same size with >= 3 channels"
        )));
    }
    let take3 = |v: &[f32], c: usize| -> Vec<f32> {
        v.chunks_exact(c).flat_map(|p| p[..3].to_vec()).collect()
    };
    let m = metrics::error_metrics(&take3(&a, c), &take3(&b, c2), 3).map_err(to_pyerr)?;
    to_py(py, &m)
}

/// 1, 3 or 4 channels → RGBA (alpha 1 where absent).
fn to_rgba(v: &[f32], c: usize, path: &Path) -> PyResult<Vec<f32>> {
    match c {
        4 => Ok(v.to_vec()),
        3 => Ok(v
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 1.0])
            .collect()),
        1 => Ok(v.iter().flat_map(|&x| [x, x, x, 1.0]).collect()),
        _ => Err(PyValueError::new_err(format!(
            "{}: image must have 1, 3 or 4 channels, got {c}",
            path.display()
        ))),
    }
}

/// Write an EXR: `image` f32[H,W,4] (or 3) plus AOVs {name: [H,W,C]}.
#[pyfunction]
#[pyo3(signature = (path, image, aovs=None))]
pub fn write_exr(
    py: Python<'_>,
    path: PathBuf,
    image: &Bound<'_, PyAny>,
    aovs: Option<&Bound<'_, PyDict>>,
) -> PyResult<()> {
    let (v, h, w, c) = image_hwc(py, image, "image")?;
    let rgba = to_rgba(&v, c, &path)?;
    let mut list = Vec::new();
    if let Some(d) = aovs {
        for (k, val) in d.iter() {
            let name: String = k.extract()?;
            let (a, ah, aw, ac) = image_hwc(py, &val, &format!("aov '{name}'"))?;
            if (ah, aw) != (h, w) {
                return Err(PyValueError::new_err(format!(
                    "aov '{name}' is {ah}x{aw}, image is {h}x{w}"
                )));
            }
            list.push((name, ac, a));
        }
    }
    py.detach(|| {
        guarded("write_exr", || {
            output::write_exr(&path, w, h, &rgba, &list).map_err(to_pyerr)
        })
    })
}

/// Write an 8-bit sRGB PNG from a linear image [H,W,3|4].
#[pyfunction]
pub fn write_png(py: Python<'_>, path: PathBuf, image: &Bound<'_, PyAny>) -> PyResult<()> {
    let (v, h, w, c) = image_hwc(py, image, "image")?;
    let rgba = to_rgba(&v, c, &path)?;
    guarded("write_png", || {
        output::write_png(&path, w, h, &rgba).map_err(to_pyerr)
    })
}

fn existing(path: &Path) -> PyResult<()> {
    if path.exists() {
        return Ok(());
    }
    Err(PyFileNotFoundError::new_err(format!(
        "no such file: {}",
        path.display()
    )))
}

/// Read an EXR's RGBA channels as f32[H,W,4] (alpha 1 where absent).
#[pyfunction]
pub fn read_exr(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    existing(&path)?;
    let (w, h, data) =
        py.detach(|| guarded("read_exr", || output::read_exr(&path).map_err(to_pyerr)))?;
    image_array(py, data, h, w, 4)
}

/// Decode a Radiance RGBE image — a file path, or the file's bytes — as
/// f32[H,W,3], top row first, `EXPOSURE` undone. Malformed data: ValueError.
#[pyfunction]
pub fn read_hdr<'py>(py: Python<'py>, source: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (w, h, data) = if let Ok(b) = source.cast::<PyBytes>() {
        let bytes = b.as_bytes();
        py.detach(|| guarded("read_hdr", || hdr::decode(bytes, "data").map_err(to_pyerr)))?
    } else {
        let path: PathBuf = source.extract()?;
        existing(&path)?;
        py.detach(|| guarded("read_hdr", || hdr::read(&path).map_err(to_pyerr)))?
    };
    image_array(py, data, h, w, 3)
}
