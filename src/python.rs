//! The pyo3 surface (`penumbra._core`) and nothing else. Arrays cross as
//! numpy, small dicts as JSON-like values. No panic crosses into Python: it
//! becomes a `RuntimeError` with the message.

use crate::film::Rect;
use crate::film::output;
use crate::geometry::accel::{Accel, RenderInstance};
use crate::integrators::Event;
use crate::render::{RenderOptions, render as engine_render};
use crate::scene::{Mesh, Scene};
use crate::{Error, metrics};
use glam::{DMat4, DVec3, DVec4, Vec3};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyNotImplementedError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use rayon::prelude::*;
use serde_json::{Map, Value};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::time::Instant;

fn to_pyerr(e: Error) -> PyErr {
    match e {
        Error::Invalid(m) => PyValueError::new_err(m),
        Error::NotBuilt(m) => PyNotImplementedError::new_err(m),
        Error::Runtime(m) => PyRuntimeError::new_err(m),
    }
}

/// Run `f`, turning a Rust panic into a `RuntimeError`.
fn guarded<T>(what: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in {what}: {msg}"
            )))
        }
    }
}

/// Python value → JSON value (dicts, lists, tuples, numbers, bools, strings,
/// None, numpy arrays and scalars through `tolist()`).
fn to_json(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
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
    if let Ok(l) = obj.cast::<PyList>() {
        return l
            .iter()
            .map(|v| to_json(&v, what))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    if let Ok(t) = obj.cast::<PyTuple>() {
        return t
            .iter()
            .map(|v| to_json(&v, what))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    if obj.hasattr("tolist")? {
        return to_json(&obj.call_method0("tolist")?, what);
    }
    Err(PyValueError::new_err(format!(
        "{what}: cannot use a value of type {}",
        obj.get_type().name()?
    )))
}

/// JSON value → Python object (through the json module: exact and simple).
fn to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    let s = serde_json::to_string(v).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (s,))
}

/// A numeric array as contiguous f32 with its shape; names `what` in errors.
fn f32_array(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<(Vec<f32>, Vec<usize>)> {
    let np = py.import("numpy")?;
    let a = np.call_method1("asarray", (obj,))?;
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(PyValueError::new_err(format!(
            "{what}: expected a numeric array, got dtype kind '{kind}'"
        )));
    }
    let kw = PyDict::new(py);
    kw.set_item("dtype", "float32")?;
    let a = np.call_method("ascontiguousarray", (a,), Some(&kw))?;
    let arr = a
        .cast::<PyArrayDyn<f32>>()
        .map_err(|_| PyValueError::new_err(format!("{what}: cannot convert to float32")))?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    Ok((
        ro.as_slice()
            .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?
            .to_vec(),
        shape,
    ))
}

/// An integer index array, checked to be ≥ 0 and < 2³², as u32.
fn u32_array(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    what: &str,
) -> PyResult<(Vec<u32>, Vec<usize>)> {
    let np = py.import("numpy")?;
    let a = np.call_method1("asarray", (obj,))?;
    let kind: String = a.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "i" | "u") {
        return Err(PyValueError::new_err(format!(
            "{what}: expected an integer array, got dtype kind '{kind}'"
        )));
    }
    let kw = PyDict::new(py);
    kw.set_item("dtype", "int64")?;
    let a = np.call_method("ascontiguousarray", (a,), Some(&kw))?;
    let arr = a
        .cast::<PyArrayDyn<i64>>()
        .map_err(|_| PyValueError::new_err(format!("{what}: cannot convert")))?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    let s = ro
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
    let mut out = Vec::with_capacity(s.len());
    for (i, &x) in s.iter().enumerate() {
        if !(0..=u32::MAX as i64).contains(&x) {
            return Err(PyValueError::new_err(format!(
                "{what}: value {x} at flat position {i} is out of range"
            )));
        }
        out.push(x as u32);
    }
    Ok((out, shape))
}

fn check_last_dim(shape: &[usize], dims: &[&[usize]], what: &str) -> PyResult<()> {
    let ok = dims
        .iter()
        .any(|d| shape.len() == d.len() + 1 && shape[1..] == **d);
    if !ok {
        let want: Vec<String> = dims
            .iter()
            .map(|d| {
                format!(
                    "[N,{}]",
                    d.iter()
                        .map(|x| x.to_string())
                        .collect::<Vec<_>>()
                        .join(",")
                )
            })
            .collect();
        return Err(PyValueError::new_err(format!(
            "{what}: shape {shape:?} is not {}",
            want.join(" or ")
        )));
    }
    Ok(())
}

fn mat4(py: Python<'_>, obj: &Bound<'_, PyAny>, what: &str) -> PyResult<DMat4> {
    let np = py.import("numpy")?;
    let kw = PyDict::new(py);
    kw.set_item("dtype", "float64")?;
    let a = np.call_method("ascontiguousarray", (obj,), Some(&kw))?;
    let arr = a
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| PyValueError::new_err(format!("{what}: not a 4x4 matrix")))?;
    let ro = arr.readonly();
    if ro.shape() != [4, 4] {
        return Err(PyValueError::new_err(format!(
            "{what}: transform must be 4x4, got {:?}",
            ro.shape()
        )));
    }
    let v = ro
        .as_slice()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    if v.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what}: transform is not finite (NaN/Inf)"
        )));
    }
    let row = |r: usize| DVec4::new(v[4 * r], v[4 * r + 1], v[4 * r + 2], v[4 * r + 3]);
    Ok(DMat4::from_cols(row(0), row(1), row(2), row(3)).transpose())
}

/// A scene being described: meshes (stored once), instances, materials,
/// lights, camera and environment. Dict keys: see README.
#[pyclass(name = "Scene", module = "penumbra._core")]
pub struct PyScene {
    inner: Scene,
}

#[pymethods]
impl PyScene {
    #[new]
    fn new() -> Self {
        PyScene {
            inner: Scene::new(),
        }
    }

    /// Add a mesh in its local space; returns its id (use it in `add_instance`).
    #[pyo3(signature = (name, positions, indices, *, normals=None, uvs=None, material_ids=None))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh(
        &mut self,
        py: Python<'_>,
        name: &str,
        positions: &Bound<'_, PyAny>,
        indices: &Bound<'_, PyAny>,
        normals: Option<&Bound<'_, PyAny>>,
        uvs: Option<&Bound<'_, PyAny>>,
        material_ids: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        let what = format!("mesh \"{name}\"");
        let (p, ps) = f32_array(py, positions, &format!("{what}: positions"))?;
        check_last_dim(&ps, &[&[3]], &format!("{what}: positions"))?;
        let (i, is) = u32_array(py, indices, &format!("{what}: indices"))?;
        check_last_dim(&is, &[&[3]], &format!("{what}: indices"))?;
        let n = match normals.filter(|n| !n.is_none()) {
            Some(n) => {
                let (v, s) = f32_array(py, n, &format!("{what}: normals"))?;
                check_last_dim(&s, &[&[3], &[3, 3]], &format!("{what}: normals"))?;
                Some(v)
            }
            None => None,
        };
        let u = match uvs.filter(|n| !n.is_none()) {
            Some(n) => {
                let (v, s) = f32_array(py, n, &format!("{what}: uvs"))?;
                check_last_dim(&s, &[&[2], &[3, 2]], &format!("{what}: uvs"))?;
                Some(v)
            }
            None => None,
        };
        let m = match material_ids.filter(|n| !n.is_none()) {
            Some(n) => Some(u32_array(py, n, &format!("{what}: material_ids"))?.0),
            None => None,
        };
        guarded("add_mesh", || {
            let mesh = Mesh::new(name, &p, &i, n.as_deref(), u.as_deref(), m.as_deref())
                .map_err(to_pyerr)?;
            Ok(self.inner.add_mesh(mesh))
        })
    }

    /// Place mesh `mesh_id` with a 4x4 local→world transform (p' = M @ p, f64).
    #[pyo3(signature = (mesh_id, transform, name=None))]
    fn add_instance(
        &mut self,
        py: Python<'_>,
        mesh_id: usize,
        transform: &Bound<'_, PyAny>,
        name: Option<&str>,
    ) -> PyResult<usize> {
        let name = name
            .map(str::to_string)
            .unwrap_or_else(|| format!("instance{}", self.inner.instances.len()));
        let m = mat4(py, transform, &format!("instance \"{name}\""))?;
        self.inner.add_instance(mesh_id, m, &name).map_err(to_pyerr)
    }

    /// Add an image texture: linear float pixels [H, W] or [H, W, C] (C ≤ 4),
    /// row 0 at the top; `wrap` repeat / clamp / mirror. Returns its id.
    #[pyo3(signature = (name, pixels, *, wrap="repeat"))]
    fn add_texture(
        &mut self,
        py: Python<'_>,
        name: &str,
        pixels: &Bound<'_, PyAny>,
        wrap: &str,
    ) -> PyResult<usize> {
        let what = format!("texture \"{name}\"");
        let (v, shape) = f32_array(py, pixels, &what)?;
        let (h, w, c) = match shape.as_slice() {
            [h, w] => (*h, *w, 1),
            [h, w, c] => (*h, *w, *c),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "{what}: pixels must be [H, W] or [H, W, C], got {shape:?}"
                )));
            }
        };
        let t = crate::scene::texture::Texture::new(name, w, h, c, v, wrap).map_err(to_pyerr)?;
        Ok(self.inner.add_texture(t))
    }

    fn add_material(&mut self, name: &str, params: &Bound<'_, PyAny>) -> PyResult<usize> {
        let v = to_json(params, &format!("material \"{name}\""))?;
        self.inner.add_material(name, &v).map_err(to_pyerr)
    }

    fn add_light(&mut self, name: &str, params: &Bound<'_, PyAny>) -> PyResult<usize> {
        let v = to_json(params, &format!("light \"{name}\""))?;
        self.inner.add_light(name, &v).map_err(to_pyerr)
    }

    fn set_camera(&mut self, params: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = to_json(params, "camera")?;
        self.inner.set_camera(&v).map_err(to_pyerr)
    }

    fn set_environment(&mut self, params: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = to_json(params, "environment")?;
        self.inner.set_environment(&v).map_err(to_pyerr)
    }

    /// Counts: meshes, triangles, instances, materials, lights, camera, environment.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.info())
    }

    /// What the engine finds in the scene (built as for a `width` x `height` render): the
    /// report's `analysis` and `skipped`, and the method `-m auto` would choose (`auto`).
    #[pyo3(signature = (width=64, height=64))]
    fn analysis<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        let scene = &self.inner;
        let v = py
            .detach(|| {
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    scene.validate()?;
                    let rs = crate::world::RenderScene::build(scene, width.max(1), height.max(1));
                    let (id, why) = crate::render::auto::choose(&rs);
                    Ok::<_, crate::Error>(serde_json::json!({
                        "analysis": rs.analysis(),
                        "skipped": rs.skipped(),
                        "auto": {"chosen": id, "why": why},
                    }))
                }))
                .unwrap_or_else(|_| Err(crate::Error::Runtime("internal error in analysis".into())))
            })
            .map_err(to_pyerr)?;
        to_py(py, &v)
    }

    fn __repr__(&self) -> String {
        format!("<penumbra.Scene {}>", self.inner.info())
    }
}

fn image_array<'py>(
    py: Python<'py>,
    data: Vec<f32>,
    h: usize,
    w: usize,
    c: usize,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape([h, w, c])?.into_any())
}

/// Render; returns (image f32[H,W,4], aovs {name: f32[H,W,C]}, report dict).
/// Callbacks run on the calling thread; `on_progress` returning False cancels.
#[pyfunction]
#[pyo3(name = "render", signature = (scene, method="pt", *, spp=None, time=None, size=(256, 256), crop=None, seed=0, threads=0, settings=None, on_tile=None, on_progress=None))]
#[allow(clippy::too_many_arguments)]
fn py_render<'py>(
    py: Python<'py>,
    scene: &PyScene,
    method: &str,
    spp: Option<i64>,
    time: Option<f64>,
    size: (i64, i64),
    crop: Option<(i64, i64, i64, i64)>,
    seed: i64,
    threads: i64,
    settings: Option<&Bound<'py, PyAny>>,
    on_tile: Option<Py<PyAny>>,
    on_progress: Option<Py<PyAny>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let u32_of = |x: i64, what: &str| -> PyResult<u32> {
        u32::try_from(x)
            .map_err(|_| PyValueError::new_err(format!("{what} must be >= 0 and < 2^32, got {x}")))
    };
    let settings = match settings {
        Some(s) if !s.is_none() => match to_json(s, "settings")? {
            Value::Object(m) => m,
            _ => return Err(PyValueError::new_err("settings must be a dict")),
        },
        _ => Map::new(),
    };
    let crop = match crop {
        Some((x, y, w, h)) => Some(Rect {
            x: u32_of(x, "crop x")?,
            y: u32_of(y, "crop y")?,
            w: u32_of(w, "crop w")?,
            h: u32_of(h, "crop h")?,
        }),
        None => None,
    };
    let opts = RenderOptions {
        method: method.to_string(),
        spp: spp.map(|s| u32_of(s, "spp")).transpose()?,
        time,
        width: u32_of(size.0, "width")?,
        height: u32_of(size.1, "height")?,
        crop,
        seed: u64::try_from(seed)
            .map_err(|_| PyValueError::new_err(format!("seed must be >= 0, got {seed}")))?,
        threads: usize::try_from(threads)
            .map_err(|_| PyValueError::new_err(format!("threads must be >= 0, got {threads}")))?,
        settings,
    };
    let mut callback_error: Option<PyErr> = None;
    let scene_ref = &scene.inner;
    let out = py.detach(|| {
        let mut sink = |ev: Event| -> bool {
            Python::attach(|py| {
                if let Err(e) = py.check_signals() {
                    callback_error.get_or_insert(e);
                    return false;
                }
                let r = match ev {
                    Event::Tile { x, y, w, h, rgba } => match &on_tile {
                        Some(cb) => image_array(py, rgba, h as usize, w as usize, 4)
                            .and_then(|a| cb.call1(py, (x, y, w, h, a)))
                            .map(|_| true),
                        None => Ok(true),
                    },
                    Event::Progress { fraction, info } => match &on_progress {
                        Some(cb) => to_py(py, &info)
                            .and_then(|i| cb.call1(py, (fraction, i)))
                            .map(|r| r.extract::<bool>(py).unwrap_or(true)),
                        None => Ok(true),
                    },
                };
                match r {
                    Ok(keep_going) => keep_going,
                    Err(e) => {
                        callback_error.get_or_insert(e);
                        false
                    }
                }
            })
        };
        catch_unwind(AssertUnwindSafe(|| {
            engine_render(scene_ref, &opts, &mut sink)
        }))
    });
    if let Some(e) = callback_error {
        return Err(e);
    }
    let out = match out {
        Ok(r) => r.map_err(to_pyerr)?,
        Err(_) => {
            return Err(PyRuntimeError::new_err(format!(
                "internal error while rendering with '{method}'"
            )));
        }
    };
    let (w, h) = (out.width as usize, out.height as usize);
    let image = image_array(py, out.rgba, h, w, 4)?;
    let aovs = PyDict::new(py);
    for (name, c, data) in out.aovs {
        aovs.set_item(name, image_array(py, data, h, w, c)?)?;
    }
    Ok((image, aovs, to_py(py, &out.report)?))
}

/// The methods, each `{id, name, built, params: [{name, type, default, min, max, doc}]}`.
#[pyfunction]
fn methods(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_py(py, &crate::render::methods())
}

fn image_hwc(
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

/// Error of `img` against `ref` (RGB of [H,W,C] arrays): rel_mse, smape, mse, mean_ratio.
#[pyfunction]
#[pyo3(name = "error_metrics")]
fn py_error_metrics<'py>(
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

/// Write an EXR: `image` f32[H,W,4] (or 3) plus AOVs {name: [H,W,C]}.
#[pyfunction]
#[pyo3(signature = (path, image, aovs=None))]
fn write_exr(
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
    py.detach(|| output::write_exr(&path, w, h, &rgba, &list))
        .map_err(to_pyerr)
}

fn to_rgba(v: &[f32], c: usize, path: &std::path::Path) -> PyResult<Vec<f32>> {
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

/// Write an 8-bit sRGB PNG from a linear image [H,W,3|4].
#[pyfunction]
fn write_png(py: Python<'_>, path: PathBuf, image: &Bound<'_, PyAny>) -> PyResult<()> {
    let (v, h, w, c) = image_hwc(py, image, "image")?;
    let rgba = to_rgba(&v, c, &path)?;
    output::write_png(&path, w, h, &rgba).map_err(to_pyerr)
}

/// Read an EXR's RGBA channels as f32[H,W,4] (alpha 1 where absent).
#[pyfunction]
fn read_exr(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyAny>> {
    if !path.exists() {
        return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
            "no such file: {}",
            path.display()
        )));
    }
    let (w, h, data) = py.detach(|| output::read_exr(&path)).map_err(to_pyerr)?;
    image_array(py, data, h, w, 4)
}

/// Ray-casting benchmark harness over the renderer's own two-level structure
/// (one identity instance).
#[pyclass(module = "penumbra._core")]
pub struct RayBench {
    accel: Accel,
    #[pyo3(get)]
    build_seconds: f64,
    #[pyo3(get)]
    bvh_bytes: usize,
    #[pyo3(get)]
    triangle_count: usize,
}

#[pymethods]
impl RayBench {
    #[new]
    fn new(
        py: Python<'_>,
        positions: &Bound<'_, PyAny>,
        indices: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let (p, ps) = f32_array(py, positions, "positions")?;
        check_last_dim(&ps, &[&[3]], "positions")?;
        let (i, is) = u32_array(py, indices, "indices")?;
        check_last_dim(&is, &[&[3]], "indices")?;
        let mesh = Mesh::new("bench", &p, &i, None, None, None).map_err(to_pyerr)?;
        let triangle_count = mesh.triangle_count();
        let (accel, build_seconds) = py.detach(|| {
            let t = Instant::now();
            let accel = Accel::new(
                std::slice::from_ref(&mesh),
                vec![RenderInstance::new(0, DMat4::IDENTITY, DVec3::ZERO)],
            );
            (accel, t.elapsed().as_secs_f64())
        });
        let bvh_bytes = accel.bytes();
        Ok(RayBench {
            accel,
            build_seconds,
            bvh_bytes,
            triangle_count,
        })
    }

    /// Trace rays; returns (t f32[N] (inf = miss), prim u32[N] (2^32-1 = miss), seconds).
    /// With `occlusion`, t is 0 for blocked and inf for free rays.
    #[pyo3(signature = (origins, directions, occlusion=false, threads=0))]
    fn trace<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        directions: &Bound<'py, PyAny>,
        occlusion: bool,
        threads: usize,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, f64)> {
        let (o, os) = f32_array(py, origins, "origins")?;
        let (d, ds) = f32_array(py, directions, "directions")?;
        check_last_dim(&os, &[&[3]], "origins")?;
        if os != ds {
            return Err(PyValueError::new_err(
                "origins and directions must have the same shape",
            ));
        }
        let n = os[0];
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let (t, prim, secs) = py.detach(|| {
            let mut t = vec![f32::INFINITY; n];
            let mut prim = vec![u32::MAX; n];
            let start = Instant::now();
            pool.install(|| {
                t.par_chunks_mut(4096)
                    .zip(prim.par_chunks_mut(4096))
                    .enumerate()
                    .for_each(|(c, (tc, pc))| {
                        for k in 0..tc.len() {
                            let i = c * 4096 + k;
                            let org = Vec3::new(o[3 * i], o[3 * i + 1], o[3 * i + 2]);
                            let dir = Vec3::new(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
                            if occlusion {
                                if self.accel.occluded(org, dir, f32::INFINITY) {
                                    tc[k] = 0.0;
                                    pc[k] = 0;
                                }
                            } else if let Some(h) = self.accel.intersect(org, dir, f32::INFINITY) {
                                tc[k] = h.t;
                                pc[k] = h.prim;
                            }
                        }
                    });
            });
            (t, prim, start.elapsed().as_secs_f64())
        });
        Ok((
            PyArray1::from_vec(py, t).into_any(),
            PyArray1::from_vec(py, prim).into_any(),
            secs,
        ))
    }
}

/// Test hook: panics inside the guard, to prove no panic crosses into Python.
#[pyfunction]
fn _test_panic() -> PyResult<()> {
    guarded("_test_panic", || -> PyResult<()> {
        panic!("deliberate test panic")
    })
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScene>()?;
    m.add_class::<RayBench>()?;
    m.add_function(wrap_pyfunction!(py_render, m)?)?;
    m.add_function(wrap_pyfunction!(methods, m)?)?;
    m.add_function(wrap_pyfunction!(py_error_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(write_exr, m)?)?;
    m.add_function(wrap_pyfunction!(write_png, m)?)?;
    m.add_function(wrap_pyfunction!(read_exr, m)?)?;
    m.add_function(wrap_pyfunction!(_test_panic, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
