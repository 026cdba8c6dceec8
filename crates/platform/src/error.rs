//! The one error type of `gyroalign-platform`.

use gyroalign_noise::NoiseError;
use std::fmt::Display;

/// Everything that can go wrong in this crate: bad configuration or commands (named by
/// field, with the value and what is allowed) and gimbal lock.
///
/// Field names are the config keys as a user writes them in TOML, with their path
/// (`gyro.noise.arw_deg_per_sqrt_h`, `base.sway.frequency_hz\[2\]`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlatformError {
    /// A parameter or command is out of its allowed range (or NaN).
    #[error("{field} = {value}: {allowed}")]
    InvalidParameter {
        /// The config key or command field, with its path.
        field: String,
        /// The offending value, formatted.
        value: String,
        /// What is allowed, as a phrase ("must be finite and > 0").
        allowed: &'static str,
    },
    /// The noise crate rejected a sensor's noise description.
    #[error("{field}: {source}")]
    Noise {
        /// The noise section (`gyro.noise`, `accel.noise`, `base.sway`).
        field: String,
        /// What the noise crate said.
        source: NoiseError,
    },
    /// The middle gimbal is too close to ±90°, where the outer and inner axes line up and
    /// the gimbal angles stop being defined.
    #[error(
        "gimbal lock: middle gimbal angle = {middle_deg}°: must stay within ±{limit_deg}° (90° − gimbal.lock_margin_deg)"
    )]
    GimbalLock {
        /// The middle gimbal angle \[deg\].
        middle_deg: f64,
        /// The allowed limit \[deg\].
        limit_deg: f64,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, PlatformError>;

impl PlatformError {
    /// Shorthand for [`PlatformError::InvalidParameter`].
    pub fn invalid(field: impl Into<String>, value: impl Display, allowed: &'static str) -> Self {
        PlatformError::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            allowed,
        }
    }
}

/// The same error under the path `parent` of the config it came from: `at("plant")` turns
/// `dt_s` into `plant.dt_s`, `at("noise_cases[2]")` turns `gyro.x` into
/// `noise_cases[2].gyro.x` (and `[1]` into `noise_cases[2][1]`). Errors without a field
/// are unchanged.
pub fn under(parent: &str, field: &str) -> String {
    if field.starts_with('[') {
        format!("{parent}{field}")
    } else {
        format!("{parent}.{field}")
    }
}

impl PlatformError {
    /// This error with its field under `parent` ([`under`]).
    pub fn at(self, parent: &str) -> Self {
        match self {
            PlatformError::InvalidParameter {
                field,
                value,
                allowed,
            } => PlatformError::InvalidParameter {
                field: under(parent, &field),
                value,
                allowed,
            },
            PlatformError::Noise { field, source } => PlatformError::Noise {
                field: under(parent, &field),
                source,
            },
            other => other,
        }
    }
}

/// A number for a message: as written for usual magnitudes, in exponent form for huge or
/// tiny ones (`1e160`, not 161 digits).
pub fn show(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-6..1e15).contains(&a) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// `v` must be finite.
pub fn finite(field: impl Into<String>, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PlatformError::invalid(field, show(v), "must be finite"))
    }
}

/// `v` must be finite and > 0.
pub fn positive(field: impl Into<String>, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(PlatformError::invalid(
            field,
            show(v),
            "must be finite and > 0",
        ))
    }
}

/// `v` must be finite and ≥ 0.
pub fn non_negative(field: impl Into<String>, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(PlatformError::invalid(
            field,
            show(v),
            "must be finite and >= 0",
        ))
    }
}

/// `v` must be > 0 (not NaN); +∞ is allowed and means "no limit".
pub fn limit(field: impl Into<String>, v: f64) -> Result<f64> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(PlatformError::invalid(
            field,
            show(v),
            "must be > 0 (inf for no limit)",
        ))
    }
}

/// `v` must lie in `[lo, hi]`; `allowed` states the range for the message.
pub fn within(
    field: impl Into<String>,
    v: f64,
    lo: f64,
    hi: f64,
    allowed: &'static str,
) -> Result<f64> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(PlatformError::invalid(field, show(v), allowed))
    }
}

/// Each element of `v` must be finite; the field is named with its index.
pub fn finite3(field: &str, v: &[f64; 3]) -> Result<()> {
    for (i, &x) in v.iter().enumerate() {
        finite(format!("{field}[{i}]"), x)?;
    }
    Ok(())
}

/// Each element of `v` must be finite and ≥ 0; the field is named with its index.
pub fn non_negative3(field: &str, v: &[f64; 3]) -> Result<()> {
    for (i, &x) in v.iter().enumerate() {
        non_negative(format!("{field}[{i}]"), x)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_field_value_and_range() {
        let e = positive("gimbal.servo.damping", -0.5).unwrap_err();
        assert_eq!(
            e.to_string(),
            "gimbal.servo.damping = -0.5: must be finite and > 0"
        );
        let e = finite3("base.sway.phase_deg", &[0.0, f64::NAN, 0.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "base.sway.phase_deg[1] = NaN: must be finite"
        );
        assert!(limit("x", f64::INFINITY).is_ok());
        assert!(limit("x", f64::NAN).is_err());
        let e = within(
            "site.latitude_deg",
            91.0,
            -90.0,
            90.0,
            "must be within [-90, 90]",
        );
        assert_eq!(
            e.unwrap_err().to_string(),
            "site.latitude_deg = 91: must be within [-90, 90]"
        );
    }
}
