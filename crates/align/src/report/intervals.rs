//! Two-sided 95 % confidence intervals of the summary statistics ([`super::summary`]);
//! `docs/statistics.md` states each with its assumptions.
//!
//! * [`mean_t`]: Student t, `x̄ ± t_{0.975, n−1}·s/√n` — exact for Gaussian samples,
//!   asymptotically right for any finite variance (NIST/SEMATECH e-Handbook of Statistical
//!   Methods, §7.2.2.1).
//! * [`std_chi2`]: χ² with `n − 1` degrees of freedom on the sample variance,
//!   `s·√((n−1)/χ²_{0.975, n−1}) … s·√((n−1)/χ²_{0.025, n−1})` (e-Handbook §7.2.3.1) —
//!   exact for Gaussian samples only (it is not robust to heavy tails).
//! * [`rms_chi2`]: χ² with `n` degrees of freedom on the mean square,
//!   `rms·√(n/χ²_{0.975, n}) … rms·√(n/χ²_{0.025, n})` — exact for **zero-mean** Gaussian
//!   samples (then `n·rms²/σ² ~ χ²_n`); with a bias it is too narrow.
//! * [`quantile_order`]: distribution-free, `[x_(l), x_(u)]` with ranks from binomial(n, p)
//!   quantiles so that the coverage is at least 95 % for any continuous distribution
//!   (Hahn & Meeker, *Statistical Intervals*, 1991, §5.2; Meeker, Hahn & Escobar, 2nd ed.
//!   2017, §5.3). Each tail gets at most 2.5 %; where `n` is too small for one tail, the
//!   extreme order statistic takes that side and the other side gets the rest of the 5 %.
//! * [`wilson`]: the Wilson score interval of a binomial proportion (E. B. Wilson, "Probable
//!   inference, the law of succession, and statistical inference", JASA 22, 1927), whose
//!   coverage stays near the nominal one down to small `n` and `p` near 0 or 1 (Brown, Cai &
//!   DasGupta, "Interval estimation for a binomial proportion", Stat. Sci. 16, 2001).
//!
//! Every function returns `None` (the files' `null` / empty cell) where the interval is not
//! defined — too few values or a non-finite input — and never panics.

use statrs::distribution::{Binomial, ContinuousCDF, DiscreteCDF, StudentsT};

/// The two-sided confidence level of every interval.
pub const LEVEL: f64 = 0.95;

/// `1 − LEVEL`, split equally between the two tails where possible.
const ALPHA: f64 = 1.0 - LEVEL;

/// `z_{0.975} = Φ⁻¹(0.975)`, the standard normal quantile of the Wilson interval.
pub const Z_975: f64 = 1.959_963_984_540_054;

/// `[lo, hi]` if both ends are finite.
fn finite(lo: f64, hi: f64) -> Option<[f64; 2]> {
    (lo.is_finite() && hi.is_finite()).then_some([lo, hi])
}

/// Quantile of Student's t with `dof > 0` degrees of freedom at `0 < p < 1` (NaN
/// otherwise). statrs' inverse CDF up to `dof = 100`; above, where statrs loses accuracy
/// (1e-4 at `dof = 10⁶`), the Cornish–Fisher expansion of Abramowitz & Stegun 26.7.5,
/// `z + g₁/ν + g₂/ν² + g₃/ν³ + g₄/ν⁴`, whose error is below 1e-10 there (1e-15 from
/// `dof = 1000`).
pub fn t_quantile(dof: f64, p: f64) -> f64 {
    if !(dof > 0.0 && p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    if dof > 100.0 {
        let z = -std::f64::consts::SQRT_2 * statrs::function::erf::erfc_inv(2.0 * p);
        let z2 = z * z;
        let g1 = (z2 + 1.0) * z / 4.0;
        let g2 = ((5.0 * z2 + 16.0) * z2 + 3.0) * z / 96.0;
        let g3 = (((3.0 * z2 + 19.0) * z2 + 17.0) * z2 - 15.0) * z / 384.0;
        let g4 = ((((79.0 * z2 + 776.0) * z2 + 1482.0) * z2 - 1920.0) * z2 - 945.0) * z / 92160.0;
        return z + (g1 + (g2 + (g3 + g4 / dof) / dof) / dof) / dof;
    }
    StudentsT::new(0.0, 1.0, dof).map_or(f64::NAN, |t| t.inverse_cdf(p))
}

/// Quantile of χ² with `k > 0` degrees of freedom at `0 < p < 1` (NaN otherwise): the
/// noise crate's, which the Allan confidence intervals use.
pub use gyroalign_noise::allan::chi2_quantile;

/// Student-t interval of the mean of `n ≥ 2` values of mean `mean` and sample standard
/// deviation `std`: `mean ± t_{0.975, n−1}·std/√n`.
pub fn mean_t(mean: f64, std: f64, n: usize) -> Option<[f64; 2]> {
    if n < 2 || std.is_nan() || std < 0.0 {
        return None;
    }
    let nf = n as f64;
    let half = t_quantile(nf - 1.0, 1.0 - ALPHA / 2.0) * std / nf.sqrt();
    finite(mean - half, mean + half)
}

/// χ² interval of a deviation `dev ≥ 0` whose square has `dof` degrees of freedom:
/// `dev·√(dof/χ²_{0.975, dof}) … dev·√(dof/χ²_{0.025, dof})`.
fn chi2_interval(dev: f64, dof: f64) -> Option<[f64; 2]> {
    if dev.is_nan() || dev < 0.0 {
        return None;
    }
    let lo = dev * (dof / chi2_quantile(dof, 1.0 - ALPHA / 2.0)).sqrt();
    let hi = dev * (dof / chi2_quantile(dof, ALPHA / 2.0)).sqrt();
    finite(lo, hi)
}

/// χ² interval of the standard deviation from the sample standard deviation `std` of
/// `n ≥ 2` Gaussian values (`n − 1` degrees of freedom).
pub fn std_chi2(std: f64, n: usize) -> Option<[f64; 2]> {
    if n < 2 {
        None
    } else {
        chi2_interval(std, n as f64 - 1.0)
    }
}

/// χ² interval of the RMS `√E[x²]` from the sample RMS `rms` of `n ≥ 1` values, assuming
/// them **zero-mean** Gaussian (`n` degrees of freedom).
pub fn rms_chi2(rms: f64, n: usize) -> Option<[f64; 2]> {
    if n < 1 {
        None
    } else {
        chi2_interval(rms, n as f64)
    }
}

/// The `q`-quantile of `b ~ binomial(n, ·)`: the smallest `k` in `0..=n` with
/// `P(B ≤ k) ≥ q`, by bisection on statrs' CDF (its own `inverse_cdf` unwraps a search that
/// gives up where rounding makes the CDF look non-monotone).
fn binomial_quantile(b: &Binomial, n: u64, q: f64) -> u64 {
    let (mut lo, mut hi) = (0, n);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if b.cdf(mid) >= q {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

/// The largest rank `l` in `1..=n` with `P(B ≤ l − 1) ≤ budget`, `B ~ b`
/// (`P(x_(l) > ξ_p) = P(B ≤ l − 1)`), if any.
fn lower_rank(b: &Binomial, n: u64, budget: f64) -> Option<u64> {
    if budget.is_nan() || budget <= 0.0 {
        return None;
    }
    // The binomial quantile as the start, then the exact condition on its neighbours.
    let mut l = binomial_quantile(b, n, budget);
    while l < n && b.cdf(l) <= budget {
        l += 1;
    }
    while l >= 1 && b.cdf(l - 1) > budget {
        l -= 1;
    }
    (l >= 1).then_some(l)
}

/// The smallest rank `u` in `1..=n` with `P(B ≥ u) ≤ budget`, `B ~ b`
/// (`P(x_(u) < ξ_p) = P(B ≥ u)`), if any.
fn upper_rank(b: &Binomial, n: u64, budget: f64) -> Option<u64> {
    if budget.is_nan() || budget <= 0.0 {
        return None;
    }
    let mut u = (binomial_quantile(b, n, 1.0 - budget) + 1).min(n);
    while u > 1 && b.sf(u - 2) <= budget {
        u -= 1;
    }
    while u <= n && b.sf(u - 1) > budget {
        u += 1;
    }
    (u <= n).then_some(u)
}

/// The ranks `(l, u)` (1-based) of the distribution-free 95 % interval `[x_(l), x_(u)]` of
/// the `p`-quantile from `n` values, with `B ~ binomial(n, p)` the count of values below it:
/// its coverage `1 − P(B ≤ l − 1) − P(B ≥ u)` ([`order_coverage`]) is at least 95 %.
///
/// Each tail gets at most 2.5 % where `n` allows it (`l` the largest, `u` the smallest rank
/// that does). Where one side cannot reach 2.5 % — `p^n > 0.025` for the upper end,
/// `(1 − p)^n > 0.025` for the lower — that end is the extreme value and the other gets
/// what is left of the 5 %. `None` where even that is impossible: the median needs `n ≥ 6`,
/// the 95th percentile `n ≥ 59` (`0.95^59 = 0.048 < 0.05`); from `n = 72` both of its
/// tails get 2.5 %.
pub fn quantile_ranks(n: usize, p: f64) -> Option<(usize, usize)> {
    if n == 0 || !(p > 0.0 && p < 1.0) {
        return None;
    }
    let nn = n as u64;
    let b = Binomial::new(p, nn).ok()?;
    let half = ALPHA / 2.0;
    let (l, u) = match (lower_rank(&b, nn, half), upper_rank(&b, nn, half)) {
        (Some(l), Some(u)) => (l, u),
        (None, Some(_)) => (1, upper_rank(&b, nn, ALPHA - b.cdf(0))?),
        (Some(_), None) => (lower_rank(&b, nn, ALPHA - b.sf(nn - 1))?, nn),
        (None, None) => return None,
    };
    (l <= u).then_some((l as usize, u as usize))
}

/// The coverage `P(x_(l) ≤ ξ_p ≤ x_(u)) = 1 − P(B ≤ l − 1) − P(B ≥ u)` of the order
/// statistics of ranks `1 ≤ l ≤ u ≤ n` for the `p`-quantile of a continuous distribution,
/// `B ~ binomial(n, p)` (NaN for ranks out of range).
pub fn order_coverage(n: usize, p: f64, l: usize, u: usize) -> f64 {
    match Binomial::new(p, n as u64) {
        Ok(b) if 1 <= l && l <= u && u <= n => 1.0 - b.cdf(l as u64 - 1) - b.sf(u as u64 - 1),
        _ => f64::NAN,
    }
}

/// Distribution-free 95 % interval `[x_(l), x_(u)]` of the `p`-quantile from the values
/// `sorted` in ascending order ([`quantile_ranks`]).
pub fn quantile_order(sorted: &[f64], p: f64) -> Option<[f64; 2]> {
    let (l, u) = quantile_ranks(sorted.len(), p)?;
    finite(sorted[l - 1], sorted[u - 1])
}

/// Wilson score 95 % interval of a proportion from `k` successes in `n` trials:
/// `(p̂ + z²/2n ± z·√(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n)`, `z = z_{0.975}`, clamped to
/// `[0, 1]` (0 at `k = 0`, 1 at `k = n`). With no trial (`n = 0`) it is all of `[0, 1]`;
/// `k` above `n` counts as `n`.
pub fn wilson(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (nf, z2) = (n as f64, Z_975 * Z_975);
    let p = k.min(n) as f64 / nf;
    let centre = p + z2 / (2.0 * nf);
    let half = Z_975 * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt();
    let d = 1.0 + z2 / nf;
    // At k = 0 and k = n the ends are 0 and 1 exactly; rounding would leave 1 − 1e-16.
    let lo = if k == 0 { 0.0 } else { (centre - half) / d };
    let hi = if k >= n { 1.0 } else { (centre + half) / d };
    [lo.clamp(0.0, 1.0), hi.clamp(0.0, 1.0)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_samples_have_no_interval_and_never_panic() {
        assert_eq!(mean_t(1.0, 0.5, 1), None);
        assert_eq!(std_chi2(0.5, 1), None);
        assert_eq!(rms_chi2(0.5, 0), None);
        assert_eq!(quantile_order(&[], 0.5), None);
        assert_eq!(quantile_order(&[1.0; 5], 0.5), None);
        assert_eq!(quantile_order(&[1.0; 6], 0.5), Some([1.0, 1.0]));
        assert_eq!(quantile_ranks(58, 0.95), None);
        assert_eq!(wilson(0, 0), [0.0, 1.0]);
        // All values equal: zero-width intervals.
        assert_eq!(mean_t(2.0, 0.0, 3), Some([2.0, 2.0]));
        assert_eq!(std_chi2(0.0, 3), Some([0.0, 0.0]));
        // Non-finite input: no interval.
        assert_eq!(mean_t(f64::NAN, 1.0, 3), None);
        assert_eq!(std_chi2(f64::INFINITY, 3), None);
        assert_eq!(
            quantile_order(&[0.0, 1.0, 2.0, 3.0, 4.0, f64::INFINITY], 0.5),
            None
        );
    }
}
