//! The one error type of `gyroalign-noise`.

use std::fmt::Display;

/// Everything that can go wrong in this crate: always bad input, named by parameter.
///
/// Every variant names the parameter, the value it had and what is allowed, so that the
/// message can be shown to a user as is (the CLI prints it, Python raises it as
/// `ValueError`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NoiseError {
    /// A scalar parameter is out of its allowed range (or NaN).
    #[error("{name} = {value}: {allowed}")]
    InvalidParameter {
        /// Parameter name as the user sees it.
        name: &'static str,
        /// The offending value, formatted.
        value: String,
        /// What is allowed, as a phrase ("must be finite and > 0").
        allowed: &'static str,
    },
    /// An input series is empty or too short for the requested statistic.
    #[error("{name} has {len} points: {allowed}")]
    TooShort {
        /// Parameter name of the series.
        name: &'static str,
        /// Its length.
        len: usize,
        /// What is needed.
        allowed: String,
    },
    /// An input series holds a NaN or an infinity.
    #[error("{name}[{index}] = {value}: data must be finite")]
    NonFinite {
        /// Parameter name of the series.
        name: &'static str,
        /// Index of the first non-finite value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// No averaging time of an explicit list is in range for the data (each is dropped
    /// when `round(tau·rate)` is 0 or gives fewer than two terms).
    #[error(
        "taus: none of the {count} listed taus ({shortest} s to {longest} s) is in range for \
         {len} data points: each must round to m = round(tau * rate) >= 1 (tau > {min_tau} s) \
         and be at most {max_tau} s"
    )]
    NoTauInRange {
        /// Number of listed taus.
        count: usize,
        /// The shortest listed tau, s.
        shortest: f64,
        /// The longest listed tau, s.
        longest: f64,
        /// Number of data points.
        len: usize,
        /// Half a sample interval, s: shorter taus round to `m = 0`.
        min_tau: f64,
        /// The longest tau the statistic allows on this data, s.
        max_tau: f64,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, NoiseError>;

impl NoiseError {
    /// Shorthand for [`NoiseError::InvalidParameter`].
    pub fn invalid(name: &'static str, value: impl Display, allowed: &'static str) -> Self {
        NoiseError::InvalidParameter {
            name,
            value: value.to_string(),
            allowed,
        }
    }
}

/// `v` must be finite and strictly positive.
pub(crate) fn positive(name: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(NoiseError::invalid(name, v, "must be finite and > 0"))
    }
}

/// `v` must be finite and not negative.
pub(crate) fn non_negative(name: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(NoiseError::invalid(name, v, "must be finite and >= 0"))
    }
}

/// `n` must be at least `min`.
pub(crate) fn at_least(name: &'static str, n: usize, min: usize) -> Result<usize> {
    if n >= min {
        Ok(n)
    } else {
        Err(NoiseError::TooShort {
            name,
            len: n,
            allowed: format!("at least {min} needed"),
        })
    }
}

/// A data series must have at least `min` points, all finite.
pub(crate) fn finite_data(name: &'static str, data: &[f64], min: usize) -> Result<()> {
    at_least(name, data.len(), min)?;
    // A branch-free pass first (it vectorises), the search only when it fails.
    let all_finite = data
        .chunks(1024)
        .all(|c| c.iter().fold(true, |ok, v| ok & v.is_finite()));
    if all_finite {
        return Ok(());
    }
    match data.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(NoiseError::NonFinite {
            name,
            index,
            value: data[index],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_field_value_and_range() {
        let e = positive("rate", -1.0).unwrap_err();
        assert_eq!(e.to_string(), "rate = -1: must be finite and > 0");
        let e = non_negative("n", f64::NAN).unwrap_err();
        assert_eq!(e.to_string(), "n = NaN: must be finite and >= 0");
        let e = finite_data("data", &[1.0, f64::INFINITY], 1).unwrap_err();
        assert_eq!(e.to_string(), "data[1] = inf: data must be finite");
        let e = finite_data("data", &[], 2).unwrap_err();
        assert_eq!(e.to_string(), "data has 0 points: at least 2 needed");
    }
}
