//! `penumbra.Session`: a render session over one `Scene` (the viewport's): the meshes'
//! BVHs built once and kept, method caches kept while only the camera changes. The scene
//! is edited through its own methods (`set_camera`, `set_instance_transform`, `set_light`,
//! `set_material`, …) between renders.

use super::render::{RenderResult, options, run};
use super::scene::PyScene;
use crate::render::session::Session;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

struct Inner {
    session: Session,
    /// The scene's edit count at the last render.
    version: Option<u64>,
}

#[pyclass(name = "Session", module = "penumbra._core", frozen)]
pub struct PySession {
    scene: Py<PyScene>,
    inner: Mutex<Inner>,
    cancel: Arc<AtomicBool>,
}

impl PySession {
    fn stats_of(&self) -> crate::render::session::SessionStats {
        self.inner
            .lock()
            .map(|i| i.session.stats)
            .unwrap_or_default()
    }
}

#[pymethods]
impl PySession {
    #[new]
    fn new(scene: Py<PyScene>) -> Self {
        let session = Session::new();
        PySession {
            scene,
            cancel: session.cancel_flag(),
            inner: Mutex::new(Inner {
                session,
                version: None,
            }),
        }
    }

    /// Cancel the running render from any thread: it returns what it has (`cancelled` in
    /// its report) at its next check, without waiting for a callback.
    fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// The session's scene (edit it between renders).
    #[getter]
    fn scene(&self, py: Python<'_>) -> Py<PyScene> {
        self.scene.clone_ref(py)
    }

    /// Counters: `renders`, `blas_builds` (mesh BVHs built), `cache_resets` (kept method
    /// caches dropped because the scene changed other than by its camera).
    fn stats(&self) -> (u64, u64, u64) {
        let s = self.stats_of();
        (s.renders, s.blas_builds, s.cache_resets)
    }

    /// Render the session's scene as `penumbra.render` does (same arguments but the scene);
    /// the report gains `session`. Cancel with `on_progress` returning False.
    #[pyo3(signature = (method="pt", *, spp=None, time=None, target_error=None, size=(256, 256), crop=None, seed=0, threads=0, settings=None, light_passes=false, lpes=None, on_tile=None, on_progress=None))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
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
        let mut inner = self.inner.try_lock().map_err(|_| {
            PyRuntimeError::new_err("the session is rendering (on another thread): cancel it first")
        })?;
        let scene = self.scene.try_borrow(py)?;
        if inner.version.is_some_and(|v| v != scene.version) {
            inner.session.scene_changed();
        }
        inner.version = Some(scene.version);
        let (scene_ref, session) = (&scene.inner, &mut inner.session);
        run(py, &opts, on_tile, on_progress, |opts, sink| {
            session.render(scene_ref, opts, sink)
        })
    }

    fn __repr__(&self) -> String {
        let s = self.stats_of();
        format!(
            "<penumbra.Session renders={} blas_builds={}>",
            s.renders, s.blas_builds
        )
    }
}
