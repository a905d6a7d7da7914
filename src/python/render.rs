//! `render` and `methods`: the engine's entry point, with the progress and
//! tile callbacks run on the calling thread.

use super::convert::{image_array, json_map, to_py};
use super::scene::PyScene;
use super::{guarded, to_pyerr};
use crate::film::Rect;
use crate::integrators::Event;
use crate::render::{RenderOptions, RenderOutput, render as engine_render};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn u32_of(x: i64, what: &str) -> PyResult<u32> {
    u32::try_from(x)
        .map_err(|_| PyValueError::new_err(format!("{what} must be >= 0 and < 2^32, got {x}")))
}

/// One engine event handed to its callback; `Ok(false)` cancels the render.
fn dispatch(
    py: Python<'_>,
    ev: Event,
    on_tile: &Option<Py<PyAny>>,
    on_progress: &Option<Py<PyAny>>,
) -> PyResult<bool> {
    py.check_signals()?;
    match ev {
        Event::Tile { x, y, w, h, rgba } => match on_tile {
            Some(cb) => image_array(py, rgba, h as usize, w as usize, 4)
                .and_then(|a| cb.call1(py, (x, y, w, h, a)))
                .map(|_| true),
            None => Ok(true),
        },
        Event::Progress { fraction, info } => match on_progress {
            Some(cb) => to_py(py, &info)
                .and_then(|i| cb.call1(py, (fraction, i)))
                .map(|r| r.extract::<bool>(py).unwrap_or(true)),
            None => Ok(true),
        },
    }
}

/// Render; returns (image f32[H,W,4], aovs {name: f32[H,W,C]}, report dict).
/// Callbacks run on the calling thread; `on_progress` returning False cancels.
#[pyfunction]
#[pyo3(name = "render", signature = (scene, method="pt", *, spp=None, time=None, target_error=None, size=(256, 256), crop=None, seed=0, threads=0, settings=None, light_passes=false, lpes=None, on_tile=None, on_progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn py_render<'py>(
    py: Python<'py>,
    scene: &PyScene,
    method: &str,
    spp: Option<i64>,
    time: Option<f64>,
    target_error: Option<f64>,
    size: (i64, i64),
    crop: Option<(i64, i64, i64, i64)>,
    seed: i64,
    threads: i64,
    settings: Option<&Bound<'py, PyAny>>,
    light_passes: bool,
    lpes: Option<Vec<(String, String)>>,
    on_tile: Option<Py<PyAny>>,
    on_progress: Option<Py<PyAny>>,
) -> PyResult<RenderResult<'py>> {
    let opts = options(
        method,
        spp,
        time,
        target_error,
        size,
        crop,
        seed,
        threads,
        settings,
        light_passes,
        lpes,
    )?;
    let scene_ref = &scene.inner;
    run(py, &opts, on_tile, on_progress, |opts, sink| {
        engine_render(scene_ref, opts, sink)
    })
}

/// What `render` returns to Python: image, aovs, report.
pub(super) type RenderResult<'py> = (Bound<'py, PyAny>, Bound<'py, PyDict>, Bound<'py, PyAny>);

/// The render options from `render`'s arguments (checked).
#[allow(clippy::too_many_arguments)]
pub(super) fn options(
    method: &str,
    spp: Option<i64>,
    time: Option<f64>,
    target_error: Option<f64>,
    size: (i64, i64),
    crop: Option<(i64, i64, i64, i64)>,
    seed: i64,
    threads: i64,
    settings: Option<&Bound<'_, PyAny>>,
    light_passes: bool,
    lpes: Option<Vec<(String, String)>>,
) -> PyResult<RenderOptions> {
    let crop = match crop {
        Some((x, y, w, h)) => Some(Rect {
            x: u32_of(x, "crop x")?,
            y: u32_of(y, "crop y")?,
            w: u32_of(w, "crop w")?,
            h: u32_of(h, "crop h")?,
        }),
        None => None,
    };
    Ok(RenderOptions {
        method: method.to_string(),
        spp: spp.map(|s| u32_of(s, "spp")).transpose()?,
        time,
        target_error,
        width: u32_of(size.0, "width")?,
        height: u32_of(size.1, "height")?,
        crop,
        seed: u64::try_from(seed)
            .map_err(|_| PyValueError::new_err(format!("seed must be >= 0, got {seed}")))?,
        threads: usize::try_from(threads)
            .map_err(|_| PyValueError::new_err(format!("threads must be >= 0, got {threads}")))?,
        settings: json_map(settings, "settings")?,
        light_passes,
        lpes: lpes.unwrap_or_default(),
    })
}

/// Run `f` (a render) without the GIL, its events dispatched to the callbacks on this
/// thread, a panic turned into an error; the output as numpy arrays and a dict.
pub(super) fn run<'py>(
    py: Python<'py>,
    opts: &RenderOptions,
    on_tile: Option<Py<PyAny>>,
    on_progress: Option<Py<PyAny>>,
    f: impl FnOnce(&RenderOptions, &mut dyn FnMut(Event) -> bool) -> crate::Result<RenderOutput> + Send,
) -> PyResult<RenderResult<'py>> {
    let mut callback_error: Option<PyErr> = None;
    let method = &opts.method;
    let out = py.detach(|| {
        let mut sink = |ev: Event| -> bool {
            Python::attach(|py| {
                dispatch(py, ev, &on_tile, &on_progress).unwrap_or_else(|e| {
                    callback_error.get_or_insert(e);
                    false
                })
            })
        };
        guarded(&format!("rendering with '{method}'"), || {
            f(opts, &mut sink).map_err(to_pyerr)
        })
    });
    if let Some(e) = callback_error {
        return Err(e);
    }
    let out = out?;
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
pub fn methods(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_py(py, &crate::render::methods())
}
