//! Power-law noise identification by the lag-1 autocorrelation (W. J. Riley and
//! C. A. Greenhall, "Power law noise identification using the lag 1 autocorrelation",
//! Proc. 18th EFTF, 2004; AllanTools `autocorr_noise_id`), streamed without copies.

use super::DataType;
use crate::error::{NoiseError, Result, finite_data};

/// Minimum length of the (decimated) series for the lag-1 noise identification, as in
/// AllanTools and Riley & Greenhall (2004).
pub const NOISE_ID_MIN_POINTS: usize = 30;

/// Below this many decimated points, [`deviation`](super::deviation) lets the lag-1 identification only
/// keep or *lower* `α` relative to the previous (shorter) τ.
///
/// With 30–100 points the lag-1 estimate misclassifies often (white rate noise is called
/// white phase noise, `α = 2`, in about 8 % of 32-point series), and a too-high `α` gives
/// an edf orders of magnitude too large — error bars far too narrow. A too-low `α` only
/// gives wider, conservative bars; and for a sum of power laws the dominant `α` can only
/// fall as τ grows, so the rule rarely costs anything.
pub const NOISE_ID_RELIABLE_POINTS: usize = 100;

/// Result of the lag-1 autocorrelation noise identification ([`noise_id_lag1`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseId {
    /// The power-law exponent α of `S_y(f) ∝ f^α`, rounded: `−round(2ρ) − 2d (+2 for phase)`
    /// (ties to even, as numpy). Not clamped.
    pub alpha: i32,
    /// The unrounded estimate `−2(ρ + d) (+2 for phase)`.
    pub alpha_estimate: f64,
    /// Number of differences taken before `ρ < 0.25` (or `dmax`).
    pub d: u32,
    /// `ρ = r₁/(1 + r₁)` of the final series, `r₁` its lag-1 autocorrelation.
    pub rho: f64,
}

/// Why the internal identification failed.
pub(super) enum IdFailure {
    /// The prepared series has this many points, fewer than [`NOISE_ID_MIN_POINTS`].
    TooShort(usize),
    /// Zero (or non-finite) variance after detrending and `d` differences.
    Degenerate(u32),
}

/// Identifies the power-law noise type at averaging factor `af` by the lag-1
/// autocorrelation (Riley & Greenhall 2004; AllanTools `autocorr_noise_id`).
///
/// Phase data are decimated (`x[0], x[af], x[2af], …`) and a quadratic is removed; rate
/// data are averaged in blocks of `af` (the tail that does not fill a block is dropped) and
/// a line is removed. Then, with `r₁` the lag-1 autocorrelation (`Σ(x_n−x̄)(x_{n+1}−x̄) /
/// Σ(x_n−x̄)²`, Riley & Greenhall eq. 2) and `ρ = r₁/(1+r₁)`, the series is differenced
/// until `d ≥ dmin` and (`ρ < 0.25` or `d ≥ dmax`); then `α = −round(2ρ) − 2d`, plus 2 for
/// phase. Use `dmin = 0` and `dmax = 2` for the Allan family, `dmax = 3` for Hadamard.
///
/// The series is streamed (no copy), so this is O(N/af · (d + 2)) without allocation.
///
/// Errors: `af = 0`, `dmin > dmax` or `dmax > 8` ([`NoiseError::InvalidParameter`] naming
/// it); non-finite `data`; fewer than [`NOISE_ID_MIN_POINTS`] points after decimation
/// ([`NoiseError::TooShort`], `data`); a series with no variance left (e.g. constant data;
/// [`NoiseError::InvalidParameter`], `data`) — AllanTools raises in all of these.
pub fn noise_id_lag1(
    data: &[f64],
    af: usize,
    data_type: DataType,
    dmin: u32,
    dmax: u32,
) -> Result<NoiseId> {
    if af == 0 {
        return Err(NoiseError::invalid("af", af, "must be >= 1"));
    }
    if dmin > dmax {
        return Err(NoiseError::invalid("dmin", dmin, "must be <= dmax"));
    }
    if dmax > NOISE_ID_MAX_D {
        return Err(NoiseError::invalid(
            "dmax",
            dmax,
            "must be <= 8 (the method uses 2 or 3)",
        ));
    }
    finite_data("data", data, 0)?;
    noise_id_core(data, af, data_type, dmin, dmax).map_err(|e| match e {
        IdFailure::TooShort(k) => NoiseError::TooShort {
            name: "data",
            len: data.len(),
            allowed: format!(
                "at least {NOISE_ID_MIN_POINTS} points are needed after averaging by af = {af} \
                 (there are {k})"
            ),
        },
        IdFailure::Degenerate(d) => NoiseError::invalid(
            "data",
            format!("series with zero variance after detrending and {d} differences"),
            "noise identification needs data that are not a low-order polynomial",
        ),
    })
}

/// Largest `dmax` accepted by [`noise_id_lag1`].
const NOISE_ID_MAX_D: u32 = 8;

pub(super) fn noise_id_core(
    data: &[f64],
    af: usize,
    data_type: DataType,
    dmin: u32,
    dmax: u32,
) -> std::result::Result<NoiseId, IdFailure> {
    match data_type {
        DataType::Phase => lag1_noise_id(data.len().div_ceil(af), |j| data[j * af], 2, dmin, dmax),
        DataType::Rate => {
            let width = af as f64;
            lag1_noise_id(
                data.len() / af,
                |j| data[j * af..(j + 1) * af].iter().sum::<f64>() / width,
                1,
                dmin,
                dmax,
            )
        }
    }
}

/// The lag-1 identification on the series `s(j)`, `j < n`, streamed: no copy is made.
///
/// `deg` is the degree of the removed polynomial: 2 for phase (frequency offset and drift;
/// `α` then gets +2), 1 for rate. The `d`-th difference of the residual `r` is evaluated
/// on the fly as `Σ_k (−1)^{d−k} C(d, k) r(t+k)`, and the lag-1 autocorrelation from its
/// raw sums with the mean removed algebraically (the mean of a detrended, differenced
/// series is tiny, so nothing cancels).
fn lag1_noise_id(
    n: usize,
    s: impl Fn(usize) -> f64,
    deg: u32,
    dmin: u32,
    dmax: u32,
) -> std::result::Result<NoiseId, IdFailure> {
    if n < NOISE_ID_MIN_POINTS {
        return Err(IdFailure::TooShort(n));
    }
    let r = least_squares_residual(n, &s, deg);
    let phase_add: i32 = if deg == 2 { 2 } else { 0 };
    let mut d = 0u32;
    loop {
        let r1 = lag1_acf_of_difference(n, &r, d).ok_or(IdFailure::Degenerate(d))?;
        let rho = r1 / (1.0 + r1);
        if !rho.is_finite() {
            return Err(IdFailure::Degenerate(d));
        }
        if d >= dmin && (rho < 0.25 || d >= dmax) {
            let df = f64::from(d);
            // Saturating casts: |rho| is bounded here, but never panic.
            let alpha =
                ((-(2.0 * rho).round_ties_even() - 2.0 * df) as i32).saturating_add(phase_add);
            return Ok(NoiseId {
                alpha,
                alpha_estimate: -2.0 * (rho + df) + f64::from(phase_add),
                d,
                rho,
            });
        }
        d += 1;
        if d > NOISE_ID_MAX_D {
            return Err(IdFailure::Degenerate(d));
        }
    }
}

/// `t ↦ s(t) − p(t)`, `p` the least-squares polynomial of degree `deg ≤ 2` in
/// `t = 0, 1, …, n−1` (numpy `polyfit`/`polyval`), written in the discrete orthogonal
/// polynomials `1`, `u`, `u² − (n²−1)/12` with `u = t − (n−1)/2` for stability.
fn least_squares_residual(n: usize, s: &impl Fn(usize) -> f64, deg: u32) -> impl Fn(usize) -> f64 {
    let nf = n as f64;
    let c = (nf - 1.0) / 2.0;
    let q = (nf * nf - 1.0) / 12.0;
    let (mut s0, mut s1, mut n1, mut s2, mut n2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for t in 0..n {
        let v = s(t);
        let u = t as f64 - c;
        let w = u * u - q;
        s0 += v;
        s1 += v * u;
        n1 += u * u;
        s2 += v * w;
        n2 += w * w;
    }
    let mean = s0 / nf;
    let k1 = if n1 > 0.0 { s1 / n1 } else { 0.0 };
    let k2 = if deg >= 2 && n2 > 0.0 { s2 / n2 } else { 0.0 };
    move |t| {
        let u = t as f64 - c;
        s(t) - (mean + k1 * u + k2 * (u * u - q))
    }
}

/// Lag-1 autocorrelation (Riley & Greenhall 2004 eq. 2) of the `d`-th difference of
/// `r(t)`, `t < n`; `None` if undefined (fewer than 2 points, zero variance).
fn lag1_acf_of_difference(n: usize, r: &impl Fn(usize) -> f64, d: u32) -> Option<f64> {
    match d {
        0 => lag1_acf_window::<1>(n, r),
        1 => lag1_acf_window::<2>(n, r),
        2 => lag1_acf_window::<3>(n, r),
        3 => lag1_acf_window::<4>(n, r),
        4 => lag1_acf_window::<5>(n, r),
        5 => lag1_acf_window::<6>(n, r),
        6 => lag1_acf_window::<7>(n, r),
        7 => lag1_acf_window::<8>(n, r),
        8 => lag1_acf_window::<9>(n, r),
        _ => None,
    }
}

/// [`lag1_acf_of_difference`] for `d = W − 1`, with the window `r(t), …, r(t+d)` in
/// registers.
fn lag1_acf_window<const W: usize>(n: usize, r: &impl Fn(usize) -> f64) -> Option<f64> {
    let d = W - 1;
    let len = n.checked_sub(d).filter(|&l| l >= 2)?;
    // coef[k] = (−1)^{d−k} C(d, k)
    let mut coef = [0.0f64; W];
    let mut c = 1.0;
    for (k, ck) in coef.iter_mut().enumerate() {
        *ck = if (d - k).is_multiple_of(2) { c } else { -c };
        c = c * (d - k) as f64 / (k + 1) as f64;
    }
    let mut win = [0.0f64; W];
    for (k, w) in win.iter_mut().enumerate().take(d) {
        *w = r(k);
    }
    let diff = |win: &[f64; W]| -> f64 { coef.iter().zip(win).fold(0.0, |z, (a, b)| z + a * b) };
    win[d] = r(d);
    let first = diff(&win);
    let (mut sum, mut sum_sq, mut sum_lag, mut prev) = (first, first * first, 0.0, first);
    for t in 1..len {
        win.copy_within(1.., 0);
        win[d] = r(t + d);
        let z = diff(&win);
        sum_lag += prev * z;
        sum += z;
        sum_sq += z * z;
        prev = z;
    }
    let lf = len as f64;
    let mu = sum / lf;
    // Σ (z_t − μ)(z_{t+1} − μ) and Σ (z_t − μ)², expanded.
    let a = sum_lag - mu * (2.0 * sum - first - prev) + (lf - 1.0) * mu * mu;
    let b = sum_sq - sum * mu;
    let r1 = a / b;
    (b > 0.0 && r1.is_finite()).then_some(r1)
}
