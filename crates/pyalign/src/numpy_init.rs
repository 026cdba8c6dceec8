//! rust-numpy's lazy look-ups, done at import so that no later call can panic on them.
//!
//! rust-numpy finds numpy's C API (and its own borrow-checking capsule) on first use and
//! *panics* if that fails. The look-up runs Python code (`numpy.lib.NumpyVersion`, an
//! import's `_handle_fromlist`), so a Ctrl-C that arrived while the GIL was released — during
//! a `simulate` or a `colored_noise` — raised its `KeyboardInterrupt` inside the look-up,
//! which became a `PanicException` instead of the `KeyboardInterrupt`. Done here, at import,
//! on a helper thread: Python runs signal handlers on the main thread only, so no pending
//! Ctrl-C can fail the look-up there; a failure that is not a signal (numpy missing, an
//! incompatible numpy) fails the import with an ordinary error.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyImportError;
use pyo3::prelude::*;

/// Imports numpy and fills rust-numpy's caches (array API, borrow checking, the type of the
/// arrays made from Rust vectors).
pub fn prepare(py: Python<'_>) -> PyResult<()> {
    // On this thread first: the ImportError of a missing numpy, or a Ctrl-C at import, is
    // raised as it is.
    py.import("numpy")?;
    py.import("numpy.lib")?;
    let filled = py.detach(|| {
        std::thread::spawn(|| {
            Python::attach(|py| -> PyResult<()> {
                let a = PyArray1::from_vec(py, vec![0.0_f64]);
                a.try_readonly()?;
                Ok(())
            })
        })
        .join()
    });
    match filled {
        Ok(r) => r,
        Err(_) => Err(PyImportError::new_err(
            "pyalign: numpy's C API cannot be used (an incompatible numpy?)",
        )),
    }
}
