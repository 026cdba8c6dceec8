//! The one error type of `gyroalign-align`.

use gyroalign_platform::PlatformError;
use gyroalign_platform::check::under;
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
    /// The campaign was interrupted (Ctrl-C) between two chunks of runs; the finished runs
    /// are journaled.
    #[error("interrupted: {kept} of {total} runs are kept")]
    Interrupted {
        /// Runs journaled.
        kept: u64,
        /// Runs of the folder's range.
        total: u64,
    },
    /// The run diverged: the attitude error became non-finite.
    #[error("the run diverged: the misalignment is not finite at t = {t_s} s")]
    Diverged {
        /// When \[s\].
        t_s: f64,
    },
    /// The plant failed during the run (e.g. gimbal lock), or rejected its config in a way
    /// that is not one field's range.
    #[error(transparent)]
    Platform(PlatformError),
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

/// `s` cut to about `max` bytes (at a character boundary) and told so, for messages that
/// echo input: a 10 MB key or value is not printed whole.
pub fn clip(s: &str, max: usize) -> String {
    if s.len() <= max {
        return s.to_string();
    }
    let end = (0..=max)
        .rev()
        .find(|&i| s.is_char_boundary(i))
        .unwrap_or(0);
    format!("{}… ({} bytes in all)", &s[..end], s.len())
}

impl From<PlatformError> for AlignError {
    /// A bad parameter stays a bad parameter (the range checks of
    /// [`gyroalign_platform::check`] serve this crate's configs too); anything else is the
    /// plant's.
    fn from(e: PlatformError) -> Self {
        match e {
            PlatformError::InvalidParameter {
                field,
                value,
                allowed,
            } => AlignError::InvalidParameter {
                field,
                value,
                allowed: allowed.into(),
            },
            other => AlignError::Platform(other),
        }
    }
}

impl AlignError {
    /// This error with its field under `parent`, where it crosses from a part of a config
    /// into the whole (`at("plant")`, `at("algorithms[1]")`): composition, not rewriting.
    pub fn at(self, parent: &str) -> Self {
        match self {
            AlignError::InvalidParameter {
                field,
                value,
                allowed,
            } => AlignError::InvalidParameter {
                field: under(parent, &field),
                value,
                allowed,
            },
            AlignError::Platform(e) => AlignError::Platform(e.at(parent)),
            other => other,
        }
    }
}
