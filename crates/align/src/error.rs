//! The one error type of `gyroalign-align`.

use gyroalign_platform::PlatformError;
use std::fmt::Display;

/// What can go wrong in an alignment run: a bad algorithm parameter (named, with its value
/// and what is allowed), a site where the algorithm cannot work, or a plant failure.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AlignError {
    /// A parameter is out of its allowed range (or NaN).
    #[error("{field} = {value}: {allowed}")]
    InvalidParameter {
        /// The config key, with its path.
        field: String,
        /// The offending value, formatted.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A scenario file that is not valid TOML or does not fit the schema (unknown key,
    /// wrong type): where, and the parser's message.
    #[error("{0}")]
    Config(String),
    /// A campaign folder, journal or shard that cannot be used as asked: which, and why
    /// (bad input, like a bad parameter).
    #[error("{0}")]
    Folder(String),
    /// Reading or writing a file failed.
    #[error("{path}: {message}")]
    Io {
        /// The file or folder.
        path: String,
        /// What failed, and the system's reason.
        message: String,
    },
    /// The run diverged: the attitude error became non-finite.
    #[error("the run diverged: the misalignment is not finite at t = {t_s} s")]
    Diverged {
        /// When \[s\].
        t_s: f64,
    },
    /// The plant rejected its config or failed during the run (e.g. gimbal lock).
    #[error(transparent)]
    Platform(#[from] PlatformError),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, AlignError>;

impl AlignError {
    /// Shorthand for [`AlignError::InvalidParameter`].
    pub fn invalid(
        field: impl Into<String>,
        value: impl Display,
        allowed: impl Into<String>,
    ) -> Self {
        AlignError::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

impl AlignError {
    /// An [`AlignError::Io`] on `path`: `what` failed (e.g. "cannot write") because of `e`.
    pub fn io(path: &std::path::Path, what: &str, e: std::io::Error) -> Self {
        AlignError::Io {
            path: path.display().to_string(),
            message: format!("{what}: {e}"),
        }
    }
}

/// `v` must be finite and > 0.
pub(crate) fn positive(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(AlignError::invalid(field, v, "must be finite and > 0"))
    }
}

/// `v` must be finite and ≥ 0.
pub(crate) fn non_negative(field: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(AlignError::invalid(field, v, "must be finite and >= 0"))
    }
}
