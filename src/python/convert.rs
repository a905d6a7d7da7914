//! Values crossing the boundary: Python ↔ JSON for dicts, numpy ↔ `Vec` for
//! arrays (each checked and named in its errors).

use glam::{DMat4, DVec4};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Value};

/// Python value → JSON value (dicts, lists, tuples, numbers, bools, strings,
/// None, numpy arrays and scalars through `tolist()`).
pub fn to_json(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.cast::<PyInt>().is_ok() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        return Ok(Value::from(obj.extract::<f64>()?));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        let x = f.value();
        return Ok(serde_json::Number::from_f64(x)
            .map(Value::Number)
            .unwrap_or(Value::String(format!("{x}"))));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut m = Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| PyValueError::new_err(format!("{what}: dict keys must be strings")))?;
            m.insert(key, to_json(&v, what)?);
        }
        return Ok(Value::Object(m));
    }
    let items = |it: &mut dyn Iterator<Item = Bound<'_, PyAny>>| {
        it.map(|v| to_json(&v, what))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array)
    };
    if let Ok(l) = obj.cast::<PyList>() {
        return items(&mut l.iter());
    }
    if let Ok(t) = obj.cast::<PyTuple>() {
        return items(&mut t.iter());
    }
    if obj.hasattr("tolist")? {
        return to_json(&obj.call_method0("tolist")?, what);
    }
    Err(PyValueError::new_err(format!(
        "{what}: cannot use a value of type {}",
        obj.get_type().name()?
    )))
}

/// A settings-like argument: a dict (as a JSON map) or None (empty).
pub fn json_map(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Map<String, Value>> {
    match obj {
        Some(s) if !s.is_none() => match to_json(s, what)? {
            Value::Object(m) => Ok(m),
            _ => Err(PyValueError::new_err(format!("{what} must be a dict"))),
        },
        _ => Ok(Map::new()),
    }
}

/// JSON value → Python object (through the json module: exact and simple).
pub fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    let s = serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (s,))
}

/// `obj` as a C-contiguous numpy array of `dtype`; with `kinds`, its dtype
/// kind must be one of them (`expected` names them in the error).
fn contiguous<'py>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    dtype: &str,
    kinds: Option<(&str, &str)>,
    what: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let mut a = obj.clone();
    if let Some((kinds, expected)) = kinds {
        a = np.call_method1("asarray", (obj,))?;
        let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
        if !kinds.contains(kind.as_str()) {
            return Err(PyValueError::new_err(format!(
                "{what}: expected {expected}, got dtype kind '{kind}'"
            )));
        }
    }
    let kw = PyDict::new(py);
    kw.set_item("dtype", dtype)?;
    np.call_method("ascontiguousarray", (a,), Some(&kw))
}

/// The elements and shape of a contiguous numpy array of `T`.
fn elements<T: numpy::Element + Copy>(
    a: &Bound<'_, PyAny>,
    what: &str,
    cannot: &str,
) -> PyResult<(Vec<T>, Vec<usize>)> {
    let arr = a
        .cast::<PyArrayDyn<T>>()
        .map_err(|_| PyValueError::new_err(format!("{what}: {cannot}")))?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    let v = ro
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?
        .to_vec();
    Ok((v, shape))
}

/// A numeric array as contiguous f32 with its shape; names `what` in errors.
pub fn f32_array(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<(Vec<f32>, Vec<usize>)> {
    let a = contiguous(py, obj, "float32", Some(("fiu", "a numeric array")), what)?;
    elements(&a, what, "cannot convert to float32")
}

/// An integer index array, checked to be ≥ 0 and < 2³², as u32.
pub fn u32_array(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<(Vec<u32>, Vec<usize>)> {
    let a = contiguous(py, obj, "int64", Some(("iu", "an integer array")), what)?;
    let (s, shape) = elements::<i64>(&a, what, "cannot convert")?;
    let out = s
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            u32::try_from(x).map_err(|_| {
                PyValueError::new_err(format!(
                    "{what}: value {x} at flat position {i} is out of range"
                ))
            })
        })
        .collect::<PyResult<Vec<u32>>>()?;
    Ok((out, shape))
}

/// Check that `shape` is `[N, *d]` for one of `dims`.
pub fn check_last_dim(shape: &[usize], dims: &[&[usize]], what: &str) -> PyResult<()> {
    if dims
        .iter()
        .any(|d| shape.len() == d.len() + 1 && shape[1..] == **d)
    {
        return Ok(());
    }
    let want: Vec<String> = dims
        .iter()
        .map(|d| {
            let inner: Vec<String> = d.iter().map(|x| x.to_string()).collect();
            format!("[N,{}]", inner.join(","))
        })
        .collect();
    Err(PyValueError::new_err(format!(
        "{what}: shape {shape:?} is not {}",
        want.join(" or ")
    )))
}

/// A finite 4x4 matrix (row-major, p' = M @ p) as a `DMat4`.
pub fn mat4(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<DMat4> {
    let a = contiguous(py, obj, "float64", None, what)?;
    let (v, shape) = elements::<f64>(&a, what, "not a 4x4 matrix")?;
    if shape != [4, 4] {
        return Err(PyValueError::new_err(format!(
            "{what}: transform must be 4x4, got {shape:?}"
        )));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what}: transform is not finite (NaN/Inf)"
        )));
    }
    let row = |r: usize| DVec4::new(v[4 * r], v[4 * r + 1], v[4 * r + 2], v[4 * r + 3]);
    Ok(DMat4::from_cols(row(0), row(1), row(2), row(3)).transpose())
}

/// An image [H,W,C] or [H,W] (C = 1) as (f32 pixels, h, w, c).
pub fn image_hwc(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<(Vec<f32>, usize, usize, usize)> {
    let (v, s) = f32_array(py, obj, what)?;
    match s.as_slice() {
        [h, w, c] if *c >= 1 => Ok((v, *h, *w, *c)),
        [h, w] => Ok((v, *h, *w, 1)),
        _ => Err(PyValueError::new_err(format!(
            "{what}: expected an image [H,W,C], got shape {s:?}"
        ))),
    }
}

/// f32 pixels → a numpy array [h, w, c].
pub fn image_array<'py>(
    py: Python<'py>,
    data: Vec<f32>,
    h: usize,
    w: usize,
    c: usize,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape([h, w, c])?.into_any())
}
