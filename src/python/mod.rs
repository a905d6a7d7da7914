//! The pyo3 surface (`penumbra._core`) and nothing else. Arrays cross as
//! numpy, small dicts as JSON-like values. No panic crosses into Python: it
//! becomes a `RuntimeError` with the message.
//!
//! convert: values across the boundary; scene: `Scene`; render: `render`,
//! `methods`; session: `Session`; io: image files and metrics; bench: `RayBench`; shader: `eval_nodes`.

mod bench;
mod convert;
mod io;
mod render;
mod scene;
mod session;
mod shader;

use crate::Error;
use pyo3::exceptions::{PyNotImplementedError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

fn to_pyerr(e: Error) -> PyErr {
    match e {
        Error::Invalid(m) => PyValueError::new_err(m),
        Error::NotBuilt(m) => PyNotImplementedError::new_err(m),
        Error::Runtime(m) => PyRuntimeError::new_err(m),
    }
}

/// Run `f`, turning a Rust panic into a `RuntimeError` naming `what`.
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

/// Test hook: panics inside the guard, to prove no panic crosses into Python.
#[pyfunction]
fn _test_panic() -> PyResult<()> {
    guarded("_test_panic", || -> PyResult<()> {
        panic!("deliberate test panic")
    })
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<scene::PyScene>()?;
    m.add_class::<bench::RayBench>()?;
    m.add_class::<session::PySession>()?;
    m.add_function(wrap_pyfunction!(render::py_render, m)?)?;
    m.add_function(wrap_pyfunction!(render::methods, m)?)?;
    m.add_function(wrap_pyfunction!(io::py_error_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(io::write_exr, m)?)?;
    m.add_function(wrap_pyfunction!(io::write_png, m)?)?;
    m.add_function(wrap_pyfunction!(io::read_exr, m)?)?;
    m.add_function(wrap_pyfunction!(io::read_hdr, m)?)?;
    m.add_function(wrap_pyfunction!(shader::eval_nodes, m)?)?;
    m.add_function(wrap_pyfunction!(_test_panic, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
