//! `splinetess._native`: the library behind the Python package `splinetess` (numpy in, numpy
//! out). The package's Python layer (`splinetess/__init__.py`) checks and converts arrays and
//! keyword arguments; this module holds curves and scenes as the library's own types and runs
//! the work with the GIL released.
//!
//! - [`model`]: curves and scenes (`CurveData`, `SceneData`), scene JSON, `load`;
//! - [`work`]: tessellation into `.npy` records, evaluation at times, rendering, animation,
//!   the power form of a curve (`to_ppoly`).
//!
//! Errors are the CLI's one-line messages: bad input a `ValueError`, machine failures a
//! `RuntimeError`.

mod model;
mod work;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use splinetess::{Error, Gpu};
use std::sync::{Mutex, MutexGuard, OnceLock};

/// The library's error as Python's: the CLI's exit-2 errors (the input) are `ValueError`s,
/// the rest (`no GPU adapter`, a device lost, a full disk) `RuntimeError`s.
pub(crate) fn py_err(e: Error) -> PyErr {
    if e.is_input() {
        PyValueError::new_err(e.to_string())
    } else {
        PyRuntimeError::new_err(e.to_string())
    }
}

/// A `ValueError` of `message`.
pub(crate) fn bad(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// The process's GPU: opened by the first call that needs it and reused by every later one
/// (an adapter and device cost about 80 ms on lavapipe). A failure to open is remembered too,
/// so a machine without an adapter answers at once after the first try.
static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();

/// Serialises the GPU work of this process's threads (Dask's threads in one worker, say), so
/// that two batches never compete for device memory.
static GPU_WORK: Mutex<()> = Mutex::new(());

/// The process's GPU and the right to use it until the guard is dropped.
pub(crate) fn gpu() -> Result<(&'static Gpu, MutexGuard<'static, ()>), Error> {
    let gpu = GPU
        .get_or_init(|| Gpu::new().map_err(|e| e.to_string()))
        .as_ref()
        .map_err(|m| Error::Gpu(m.clone()))?;
    let guard = GPU_WORK
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    Ok((gpu, guard))
}

/// The adapter the process's GPU runs on (opening it if not yet open).
#[pyfunction]
fn gpu_name(py: Python<'_>) -> PyResult<String> {
    py.detach(|| gpu().map(|(g, _)| g.describe()))
        .map_err(py_err)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // A panic inside an importer's parser is that file's error, raised without a Rust report.
    splinetess::import::guard::install_quiet_hook();
    m.add_class::<model::CurveData>()?;
    m.add_class::<model::SceneData>()?;
    m.add_function(wrap_pyfunction!(model::curve_new, m)?)?;
    m.add_function(wrap_pyfunction!(model::scene_new, m)?)?;
    m.add_function(wrap_pyfunction!(model::scene_from_json, m)?)?;
    m.add_function(wrap_pyfunction!(model::scene_from_tracks, m)?)?;
    m.add_function(wrap_pyfunction!(model::load, m)?)?;
    m.add_function(wrap_pyfunction!(work::tessellate, m)?)?;
    m.add_function(wrap_pyfunction!(work::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(work::render, m)?)?;
    m.add_function(wrap_pyfunction!(work::animate, m)?)?;
    m.add_function(wrap_pyfunction!(work::ppoly, m)?)?;
    m.add_function(wrap_pyfunction!(gpu_name, m)?)?;
    m.add(
        "KINDS",
        splinetess::KindName::ALL.map(|k| k.as_str()).to_vec(),
    )?;
    Ok(())
}
