//! Two-sided chi-squared confidence intervals of a deviation (NIST SP 1065 eq. 45).

use crate::error::{NoiseError, Result, non_negative, positive};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// `erf(1/√2)` ≈ 0.682 689: the coverage of a ±1 σ interval of a normal variable, the
/// default confidence of AllanTools' `confidence_interval` (and Stable32's 0.683).
pub const ONE_SIGMA_CI: f64 = 0.682_689_492_137_085_9;

/// Two-sided chi-squared confidence interval of a deviation, AllanTools'
/// `confidence_interval` (NIST SP 1065 eq. 45).
///
/// For a deviation `dev ≥ 0` with `edf > 0` degrees of freedom and two-sided coverage
/// `0 < ci < 1` (use [`ONE_SIGMA_CI`] for ±1 σ), returns `(dev_low, dev_high)` with
/// `dev_low² = edf·dev²/χ²_edf(1 − p)`, `dev_high² = edf·dev²/χ²_edf(p)`, `p = (1 − ci)/2`
/// (AllanTools silently uses `1 − ci` for `ci < 0.5`; here `ci` is the coverage as given).
/// Errors name `dev`, `edf` or `ci`.
pub fn confidence_interval(dev: f64, edf: f64, ci: f64) -> Result<(f64, f64)> {
    non_negative("dev", dev)?;
    positive("edf", edf)?;
    check_ci(ci)?;
    Ok(chi2_interval(dev, edf, ci))
}

/// `ci` must be a coverage in (0, 1), both ends excluded.
pub(super) fn check_ci(ci: f64) -> Result<f64> {
    if ci > 0.0 && ci < 1.0 {
        Ok(ci)
    } else {
        Err(NoiseError::invalid(
            "ci",
            ci,
            "must be in (0, 1), both ends excluded",
        ))
    }
}

/// [`confidence_interval`] without validation: NaN where undefined.
pub(super) fn chi2_interval(dev: f64, edf: f64, ci: f64) -> (f64, f64) {
    let p = (1.0 - ci) / 2.0;
    let (q_low, q_high) = (chi2_quantile(edf, p), chi2_quantile(edf, 1.0 - p));
    let var = dev * dev;
    ((edf * var / q_high).sqrt(), (edf * var / q_low).sqrt())
}

/// Quantile of the chi-squared distribution with `k` degrees of freedom at `0 < p < 1`.
///
/// statrs' inverse CDF (relative accuracy ~1e-12) up to `k = 10⁶`; above, where its series
/// needs O(√k) terms per evaluation, the Wilson–Hilferty approximation
/// `k (1 − h + z_p √h)³`, `h = 2/(9k)`, whose relative error there is below 1e-10.
/// NaN outside `k > 0`, `0 < p < 1`.
pub fn chi2_quantile(k: f64, p: f64) -> f64 {
    if !(k > 0.0 && p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    if k > 1e6 {
        let z = -std::f64::consts::SQRT_2 * statrs::function::erf::erfc_inv(2.0 * p);
        let h = 2.0 / (9.0 * k);
        return k * (1.0 - h + z * h.sqrt()).powi(3);
    }
    match ChiSquared::new(k) {
        Ok(chi2) => chi2.inverse_cdf(p),
        Err(_) => f64::NAN,
    }
}
