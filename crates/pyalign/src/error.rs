//! Errors: bad arguments become `ValueError`, domain failures `pyalign.AlignmentError`.

use gyroalign_align::AlignError;
use gyroalign_noise::NoiseError;
use gyroalign_platform::PlatformError;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;

pyo3::create_exception!(
    pyalign,
    AlignmentError,
    PyException,
    "A domain failure of an alignment run (e.g. gimbal lock): the arguments were valid but \
     the simulated platform could not complete the run. Bad arguments raise ValueError."
);

/// The binding's error: a Rust error already mapped to its Python exception.
///
/// `NoiseError` (always bad input), `AlignError::InvalidParameter`, `AlignError::Config` and
/// the plant's `InvalidParameter`/`Noise` become `ValueError`; everything else an
/// [`AlignmentError`]. The message is the Rust one, which names the field, its value and
/// what is allowed.
#[derive(Debug)]
pub struct Error(PyErr);

/// Result alias of the binding.
pub type Result<T> = std::result::Result<T, Error>;

impl From<PyErr> for Error {
    fn from(e: PyErr) -> Self {
        Error(e)
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> Self {
        e.0
    }
}

impl From<NoiseError> for Error {
    fn from(e: NoiseError) -> Self {
        Error(PyValueError::new_err(e.to_string()))
    }
}

impl From<AlignError> for Error {
    fn from(e: AlignError) -> Self {
        let msg = e.to_string();
        Error(match e {
            AlignError::InvalidParameter { .. }
            | AlignError::Config(_)
            | AlignError::Platform(PlatformError::InvalidParameter { .. })
            | AlignError::Platform(PlatformError::Noise { .. }) => PyValueError::new_err(msg),
            _ => AlignmentError::new_err(msg),
        })
    }
}

/// A `ValueError` naming `name`, its `value` and what is `allowed`, in the Rust crates'
/// phrasing (`name = value: allowed`).
pub fn invalid(name: &str, value: impl std::fmt::Display, allowed: &str) -> Error {
    Error(PyValueError::new_err(format!(
        "{name} = {value}: {allowed}"
    )))
}
