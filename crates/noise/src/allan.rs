//! The Allan deviation family — ADEV, OADEV, MDEV, TDEV, HDEV, OHDEV — with equivalent
//! degrees of freedom (Greenhall) and chi-squared confidence intervals.
//!
//! Everything here follows AllanTools (PyPI `allantools` 2024.6, A. Wallin et al.)
//! convention for convention: deviations, taus and `n` agree with it to rounding (1e-9
//! in the tests) and with the published NBS14 values of NIST SP 1065 to their digits;
//! confidence intervals agree with AllanTools, and with Stable32 to ~3e-4 (see the tests
//! for why not closer).
//!
//! # Conventions
//!
//! * **Input.** A rate series `y` ([`DataType::Rate`], AllanTools `"freq"`; rad/s for a
//!   gyro) or its integral, the phase/angle series `x` ([`DataType::Phase`], AllanTools
//!   `"phase"`; rad for a gyro), sampled at `rate` Hz (`τ₀ = 1/rate`). Rate input is
//!   integrated once per call by [`frequency_to_phase`]: `N` rate samples give `N + 1`
//!   phase points. All statistics are computed from phase.
//! * **Averaging times.** `τ = m τ₀` with an integer averaging factor `m ≥ 1`; [`Taus`]
//!   chooses the `m`. Only results with at least two terms (`n ≥ 2`) are kept, like
//!   AllanTools' `remove_small_ns`.
//! * **Output units.** Deviations are in the unit of the rate (`unit`); TDEV is a time
//!   (angle) deviation, `unit·s`. Taus are in seconds.
//! * **Number of terms `n`** is exactly AllanTools' (and Stable32's): with `N` phase
//!   points, ADEV `⌊(N−1)/m⌋ − 1`, OADEV `N − 2m`, MDEV/TDEV `N − 3m + 1`,
//!   HDEV `⌊(N−1)/m⌋ − 2`, OHDEV `N − 3m`.
//! * **Error bars.** `errs` is AllanTools' naive `σ/√n`. The honest ones are
//!   `dev_low..dev_high`: the two-sided 68.27 % ([`ONE_SIGMA_CI`]) chi-squared interval
//!   of NIST SP 1065 eq. (45), `σ²_low = edf·σ²/χ²(1−p)`, `σ²_high = edf·σ²/χ²(p)`,
//!   `p = (1 − 0.6827)/2`, with `edf` from Greenhall's algorithm ([`edf_greenhall`];
//!   C. A. Greenhall and W. J. Riley, "Uncertainty of stability variances based on finite
//!   differences", Proc. 35th PTTI, 2003) for the power-law noise type `α` identified at
//!   each τ by the lag-1 autocorrelation method ([`noise_id_lag1`]; W. J. Riley and
//!   C. A. Greenhall, "Power law noise identification using the lag 1 autocorrelation",
//!   Proc. 18th EFTF, 2004).
//!
//! # Where this module deliberately differs from AllanTools
//!
//! * A tau in [`Taus::List`] that is too long for the statistic (fewer than 2 terms)
//!   returns [`NoiseError::TauTooLong`]; AllanTools drops it silently. A listed tau that
//!   rounds to `m = 0` (`tau·rate < 0.5`), a non-positive or non-finite tau, and an empty
//!   list are errors too (AllanTools drops, drops, and uses "octave", respectively).
//!   Duplicates after rounding are merged, as in AllanTools.
//! * AllanTools computes no EDF per point on its own (`confidence_interval_noiseID` is a
//!   separate call) and raises when the noise identification has fewer than 30 points
//!   (the long taus). Here, a tau whose decimated series is too short (or degenerate, e.g.
//!   constant data) reuses the noise type identified at the nearest shorter tau, so that
//!   every point has an edf; if no shorter tau has one, `α = 0` (white rate noise) is
//!   assumed. Between 30 and [`NOISE_ID_RELIABLE_POINTS`] points the identification may
//!   only keep or lower `α` from one tau to the next (conservative error bars).
//! * The identified `α` is clamped into the range Greenhall's EDF supports for the
//!   statistic (`α + 2d > 1`, `−4 ≤ α ≤ 2`; `d = 2` for ADEV…TDEV, `d = 3` for the
//!   Hadamard pair), where AllanTools would raise. The `alpha` reported is the one used.
//! * [`edf_greenhall`] implements Greenhall's case 4 with `⌈r⌉ ≤ d` (white phase noise,
//!   unmodified variance, very few terms), which AllanTools leaves as
//!   `NotImplementedError`; invalid arguments give NaN instead of an exception.
//! * Non-finite input is rejected ([`NoiseError::NonFinite`]); AllanTools' frequency to
//!   phase conversion would trim leading/trailing NaNs.
//! * Noise identification always runs on the phase series (AllanTools' `"phase"` mode),
//!   so rate input and the equivalent phase input give identical results, `alpha` included.

use crate::error::{NoiseError, Result, at_least, finite_data, non_negative, positive};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::borrow::Cow;

/// `erf(1/√2)` ≈ 0.682 689: the coverage of a ±1 σ interval of a normal variable, the
/// default confidence of AllanTools' `confidence_interval` (and Stable32's 0.683).
pub const ONE_SIGMA_CI: f64 = 0.682_689_492_137_085_9;

/// Minimum length of the (decimated) series for the lag-1 noise identification, as in
/// AllanTools and Riley & Greenhall (2004).
pub const NOISE_ID_MIN_POINTS: usize = 30;

/// Below this many decimated points, [`deviation`] lets the lag-1 identification only
/// keep or *lower* `α` relative to the previous (shorter) τ.
///
/// With 30–100 points the lag-1 estimate misclassifies often (white rate noise is called
/// white phase noise, `α = 2`, in about 8 % of 32-point series), and a too-high `α` gives
/// an edf orders of magnitude too large — error bars far too narrow. A too-low `α` only
/// gives wider, conservative bars; and for a sum of power laws the dominant `α` can only
/// fall as τ grows, so the rule rarely costs anything.
pub const NOISE_ID_RELIABLE_POINTS: usize = 100;

/// Greenhall's `J_max`, the longest exact sum before the table approximations.
const J_MAX: f64 = 100.0;

/// Kind of the input series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DataType {
    /// Rate samples (unit, e.g. rad/s): AllanTools `data_type="freq"`.
    Rate,
    /// Their integral, phase/angle (unit·s, e.g. rad): AllanTools `data_type="phase"`.
    Phase,
}

/// Which averaging times to evaluate, as AllanTools' `tau_generator`.
///
/// With `N` phase points (rate input: `N − 1` samples), the averaging factors `m` are
///
/// * [`Taus::Octave`]: `1, 2, 4, …, 2^⌊log₂ N⌋`,
/// * [`Taus::Decade`]: `1, 2, 4, 10, 20, 40, 100, …` up to `4·10^⌊log₁₀ N⌋`,
/// * [`Taus::Log10`]: about ten per decade, `round(10^(k·log₁₀N/(K−1)))` for
///   `k = 0 … K−1`, `K = ⌊10 log₁₀ N⌋`, de-duplicated,
/// * [`Taus::All`]: `1, 2, 3, …`,
///
/// each stopped at the largest `m` that still gives two terms for the statistic. For
/// [`Taus::List`], the taus (seconds) become `m = round(tau·rate)` (ties to even, like
/// numpy), sorted and de-duplicated; a tau that is too long is an error
/// ([`NoiseError::TauTooLong`]) instead of being dropped. The reported taus are always
/// `m/rate`.
#[derive(Debug, Clone, PartialEq)]
pub enum Taus {
    /// Powers of two.
    Octave,
    /// 1, 2, 4 per decade.
    Decade,
    /// About ten per decade, logarithmically spaced (AllanTools' `"log10"`).
    Log10,
    /// Every averaging factor.
    All,
    /// Explicit averaging times in seconds.
    List(Vec<f64>),
}

/// The six statistics.
///
/// All are computed from phase `x` (`N` points, `τ = m τ₀`); NIST SP 1065 (W. J. Riley,
/// *Handbook of Frequency Stability Analysis*, 2008) equation numbers:
///
/// | statistic | variance | NIST SP 1065 |
/// |---|---|---|
/// | [`Adev`](Statistic::Adev) | `Σ_{i = 0, m, 2m, …} (x_{i+2m} − 2x_{i+m} + x_i)² / (2 n τ²)` | eq. (6), (7) |
/// | [`Oadev`](Statistic::Oadev) | `Σ_{i=0}^{N−2m−1} (x_{i+2m} − 2x_{i+m} + x_i)² / (2 n τ²)` | eq. (11) |
/// | [`Mdev`](Statistic::Mdev) | `Σ_{j=0}^{N−3m} [Σ_{i=j}^{j+m−1} (x_{i+2m} − 2x_{i+m} + x_i)]² / (2 m² τ² n)` | eq. (14) |
/// | [`Tdev`](Statistic::Tdev) | `τ² σ²_MDEV / 3` | eq. (15) |
/// | [`Hdev`](Statistic::Hdev) | `Σ_{i = 0, m, 2m, …} (x_{i+3m} − 3x_{i+2m} + 3x_{i+m} − x_i)² / (6 n τ²)` | eq. (17), (18) |
/// | [`Ohdev`](Statistic::Ohdev) | `Σ_{i=0}^{N−3m−1} (x_{i+3m} − 3x_{i+2m} + 3x_{i+m} − x_i)² / (6 n τ²)` | eq. (20) |
///
/// IEEE Std 952-1997 Annex C writes the Allan variance of a gyro in the same form, with
/// the angle `θ` as phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Statistic {
    /// Allan deviation, non-overlapping (stride `m`).
    Adev,
    /// Overlapping Allan deviation (stride 1): the general-purpose choice.
    Oadev,
    /// Modified Allan deviation: separates white from flicker phase (angle) noise.
    Mdev,
    /// Time deviation `τ·MDEV/√3`, in unit·s (an angle deviation for a gyro).
    Tdev,
    /// Hadamard deviation, non-overlapping: insensitive to a linear rate drift.
    Hdev,
    /// Overlapping Hadamard deviation.
    Ohdev,
}

impl Statistic {
    /// All six, in the order of the enum.
    pub const ALL: [Statistic; 6] = [
        Statistic::Adev,
        Statistic::Oadev,
        Statistic::Mdev,
        Statistic::Tdev,
        Statistic::Hdev,
        Statistic::Ohdev,
    ];

    /// Lower-case name, as AllanTools' function ("adev", …).
    pub fn name(self) -> &'static str {
        match self {
            Statistic::Adev => "adev",
            Statistic::Oadev => "oadev",
            Statistic::Mdev => "mdev",
            Statistic::Tdev => "tdev",
            Statistic::Hdev => "hdev",
            Statistic::Ohdev => "ohdev",
        }
    }

    /// Order `d` of the phase difference: 2 for the Allan family, 3 for Hadamard.
    pub fn difference_order(self) -> u32 {
        match self {
            Statistic::Hdev | Statistic::Ohdev => 3,
            _ => 2,
        }
    }

    /// Whether the estimator overlaps (stride 1) rather than steps by `m`.
    pub fn is_overlapping(self) -> bool {
        !matches!(self, Statistic::Adev | Statistic::Hdev)
    }

    /// Whether it is a modified variance (MDEV, TDEV).
    pub fn is_modified(self) -> bool {
        matches!(self, Statistic::Mdev | Statistic::Tdev)
    }

    /// Fewest phase points that give one averaging factor with `n ≥ 2`.
    fn min_phase_points(self) -> usize {
        match self {
            Statistic::Hdev | Statistic::Ohdev => 5,
            _ => 4,
        }
    }

    /// Number of terms at averaging factor `m ≥ 1` on `n_phase` points, as AllanTools
    /// reports it (values below 2 are discarded by the caller).
    fn n_terms(self, n_phase: usize, m: usize) -> usize {
        let last = n_phase.saturating_sub(1);
        match self {
            Statistic::Adev => (last / m).saturating_sub(1),
            Statistic::Oadev => n_phase.saturating_sub(m.saturating_mul(2)),
            Statistic::Mdev | Statistic::Tdev => n_phase.saturating_sub(m.saturating_mul(3)) + 1,
            Statistic::Hdev => (last / m).saturating_sub(2),
            Statistic::Ohdev => n_phase.saturating_sub(m.saturating_mul(3)),
        }
    }

    /// Largest `m` with `n_terms ≥ 2` (0 if none).
    fn max_m(self, n_phase: usize) -> usize {
        let last = n_phase.saturating_sub(1);
        match self {
            Statistic::Adev | Statistic::Mdev | Statistic::Tdev => last / 3,
            Statistic::Oadev => n_phase.saturating_sub(2) / 2,
            Statistic::Hdev => last / 4,
            Statistic::Ohdev => n_phase.saturating_sub(2) / 3,
        }
    }
}

impl std::fmt::Display for Statistic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One deviation curve with its error bars; all vectors have one entry per tau.
#[derive(Debug, Clone, PartialEq)]
pub struct AllanDeviation {
    /// Which statistic.
    pub statistic: Statistic,
    /// Averaging times `m/rate`, s, ascending.
    pub taus: Vec<f64>,
    /// Deviation, unit of the rate (TDEV: unit·s).
    pub devs: Vec<f64>,
    /// AllanTools' simple 1-σ error `dev/√n`.
    pub errs: Vec<f64>,
    /// Number of terms of each estimate, exactly as AllanTools reports.
    pub ns: Vec<usize>,
    /// Equivalent chi-squared degrees of freedom ([`edf_greenhall`] at `alpha`).
    pub edf: Vec<f64>,
    /// Lower end of the 68.27 % chi-squared interval (NIST SP 1065 eq. 45).
    pub dev_low: Vec<f64>,
    /// Upper end of the 68.27 % chi-squared interval.
    pub dev_high: Vec<f64>,
    /// Power-law exponent α of `S_y(f) ∝ f^α` used for `edf` (see the module docs for
    /// how it is identified and when it falls back).
    pub alpha: Vec<i32>,
}

/// Integrates rate samples into phase, AllanTools' `frequency2phase`:
/// `x[0] = 0`, `x[i+1] = Σ_{k≤i} (y[k] − ȳ) / rate`.
///
/// `N` samples give `N + 1` points (an empty input gives `[0]`); the mean is removed first
/// (for precision; it changes no deviation). Units: `y` in unit, `rate` in Hz, `x` in
/// unit·s. No validation: non-finite input or `rate` propagate into the output.
pub fn frequency_to_phase(y: &[f64], rate: f64) -> Vec<f64> {
    let mut x = Vec::with_capacity(y.len() + 1);
    x.extend_from_slice(y);
    integrate_in_place(x, rate)
}

/// [`frequency_to_phase`] in the buffer of `y` (one more element pushed): the phase at
/// `i` replaces the sample at `i` once the sample has been added to the running sum.
fn integrate_in_place(mut y: Vec<f64>, rate: f64) -> Vec<f64> {
    let dt = 1.0 / rate;
    let mean = if y.is_empty() {
        0.0
    } else {
        // Four interleaved partial sums: no serial chain of additions (speed; the order
        // is fixed, so the result is deterministic).
        let mut acc = [0.0f64; 4];
        let chunks = y.chunks_exact(4);
        let tail: f64 = chunks.remainder().iter().sum();
        for c in chunks {
            for j in 0..4 {
                acc[j] += c[j];
            }
        }
        ((acc[0] + acc[1]) + (acc[2] + acc[3]) + tail) / y.len() as f64
    };
    let mut s = 0.0;
    for v in y.iter_mut() {
        let sample = *v;
        *v = s * dt;
        s += sample - mean;
    }
    y.push(s * dt);
    y
}

/// Validates the input and returns the phase series (borrowed, or integrated from rate)
/// and the averaging factors of `taus`.
fn prepare<'a>(
    stat: Statistic,
    data: Cow<'a, [f64]>,
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<(Cow<'a, [f64]>, Vec<usize>)> {
    positive("rate", rate)?;
    let min_points = match data_type {
        DataType::Phase => stat.min_phase_points(),
        DataType::Rate => stat.min_phase_points() - 1,
    };
    if data.len() < min_points {
        let kind = match data_type {
            DataType::Phase => "phase points",
            DataType::Rate => "rate samples",
        };
        return Err(NoiseError::TooShort {
            name: "data",
            len: data.len(),
            allowed: format!("at least {min_points} {kind} needed for {stat}"),
        });
    }
    finite_data("data", &data, min_points)?;
    let n_data = data.len();
    let x = match (data_type, data) {
        (DataType::Phase, data) => data,
        (DataType::Rate, Cow::Borrowed(y)) => frequency_to_phase(y, rate).into(),
        (DataType::Rate, Cow::Owned(y)) => integrate_in_place(y, rate).into(),
    };
    let ms = averaging_factors(stat, x.len(), n_data, rate, taus)?;
    Ok((x, ms))
}

/// A deviation curve without error bars: AllanTools' `(taus, devs, errs, ns)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Deviations {
    /// Which statistic.
    pub statistic: Statistic,
    /// Averaging times `m/rate`, s, ascending.
    pub taus: Vec<f64>,
    /// Deviation, unit of the rate (TDEV: unit·s).
    pub devs: Vec<f64>,
    /// AllanTools' simple 1-σ error `dev/√n`.
    pub errs: Vec<f64>,
    /// Number of terms of each estimate.
    pub ns: Vec<usize>,
}

/// The deviations of [`deviation`] without the noise identification, edf and confidence
/// intervals: exactly AllanTools' outputs, at a fraction of the cost (the lag-1
/// identification at every tau costs about as much as the deviation itself). Same
/// arguments, conventions and errors as [`deviation`]; the same `devs` bit for bit.
///
/// ```
/// use gyroalign_noise::allan::{deviations, deviation, DataType, Statistic, Taus};
/// let y: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 1000) as f64 / 1000.0 - 0.5).collect();
/// let fast = deviations(Statistic::Oadev, &y, 100.0, DataType::Rate, &Taus::Octave)?;
/// let full = deviation(Statistic::Oadev, &y, 100.0, DataType::Rate, &Taus::Octave)?;
/// assert_eq!(fast.devs, full.devs);
/// # Ok::<(), gyroalign_noise::NoiseError>(())
/// ```
pub fn deviations<'a>(
    stat: Statistic,
    data: impl Into<Cow<'a, [f64]>>,
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<Deviations> {
    let (x, ms) = prepare(stat, data.into(), rate, data_type, taus)?;
    let x = x.as_ref();
    let points: Vec<(f64, usize)> = ms
        .par_iter()
        .map(|&m| {
            let n = stat.n_terms(x.len(), m);
            (deviation_at(stat, x, rate, m, n), n)
        })
        .collect();
    Ok(Deviations {
        statistic: stat,
        taus: ms.iter().map(|&m| m as f64 / rate).collect(),
        errs: points.iter().map(|&(d, n)| d / (n as f64).sqrt()).collect(),
        devs: points.iter().map(|p| p.0).collect(),
        ns: points.iter().map(|p| p.1).collect(),
    })
}

/// Computes one statistic of `data` at the averaging times `taus`, with edf and 68.27 %
/// confidence intervals.
///
/// * `data`: rate (unit) or phase (unit·s) samples, per `data_type`; finite, at least
///   4 phase points (3 rate samples), 5 (4) for HDEV/OHDEV. A slice, or a `Vec` given
///   away: rate data in a `Vec` are integrated into phase in its own buffer, one
///   allocation and copy fewer (the Python bindings, which copy the array anyway).
/// * `rate`: sample rate, Hz, finite and > 0.
/// * `taus`: see [`Taus`].
///
/// The formulas are in [`Statistic`]; each is O(N) per tau (MDEV with AllanTools' running
/// sum of third differences), and the taus are computed in parallel with rayon (each tau
/// independently, so the result is bit-identical to a sequential run). Errors name the
/// parameter: `rate` ([`NoiseError::InvalidParameter`]), `data`
/// ([`NoiseError::TooShort`], [`NoiseError::NonFinite`]), `taus`
/// ([`NoiseError::InvalidParameter`], [`NoiseError::TooShort`] for an empty list,
/// [`NoiseError::TauTooLong`]).
pub fn deviation<'a>(
    stat: Statistic,
    data: impl Into<Cow<'a, [f64]>>,
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<AllanDeviation> {
    let (x, ms) = prepare(stat, data.into(), rate, data_type, taus)?;
    let x = x.as_ref();
    let d = stat.difference_order();
    let points: Vec<(f64, usize, Option<i32>)> = ms
        .par_iter()
        .map(|&m| {
            let n = stat.n_terms(x.len(), m);
            let dev = deviation_at(stat, x, rate, m, n);
            let id = noise_id_core(x, m, DataType::Phase, 0, d).ok();
            (dev, n, id.map(|id| id.alpha))
        })
        .collect();

    let (alpha_lo, alpha_hi) = edf_alpha_range(d);
    let mut out = AllanDeviation {
        statistic: stat,
        taus: Vec::with_capacity(ms.len()),
        devs: Vec::with_capacity(ms.len()),
        errs: Vec::with_capacity(ms.len()),
        ns: Vec::with_capacity(ms.len()),
        edf: Vec::with_capacity(ms.len()),
        dev_low: Vec::with_capacity(ms.len()),
        dev_high: Vec::with_capacity(ms.len()),
        alpha: Vec::with_capacity(ms.len()),
    };
    let mut last_alpha: Option<i32> = None;
    for (&m, &(dev, n, id)) in ms.iter().zip(&points) {
        let alpha = match (id, last_alpha) {
            // Few points: the id may only keep or lower α (see NOISE_ID_RELIABLE_POINTS).
            (Some(a), Some(prev)) if x.len().div_ceil(m) < NOISE_ID_RELIABLE_POINTS => {
                a.clamp(alpha_lo, alpha_hi).min(prev)
            }
            (Some(a), _) => a.clamp(alpha_lo, alpha_hi),
            (None, prev) => prev.unwrap_or(0),
        };
        last_alpha = Some(alpha);
        let edf = edf_greenhall(
            alpha,
            d,
            m,
            stat.is_overlapping(),
            stat.is_modified(),
            x.len(),
        );
        let (lo, hi) = chi2_interval(dev, edf, ONE_SIGMA_CI);
        out.taus.push(m as f64 / rate);
        out.devs.push(dev);
        out.errs.push(dev / (n as f64).sqrt());
        out.ns.push(n);
        out.edf.push(edf);
        out.dev_low.push(lo);
        out.dev_high.push(hi);
        out.alpha.push(alpha);
    }
    Ok(out)
}

/// Allan deviation (non-overlapping), NIST SP 1065 eq. (6)–(7); see [`deviation`].
pub fn adev(data: &[f64], rate: f64, data_type: DataType, taus: &Taus) -> Result<AllanDeviation> {
    deviation(Statistic::Adev, data, rate, data_type, taus)
}

/// Overlapping Allan deviation, NIST SP 1065 eq. (11); see [`deviation`].
///
/// `σ²(mτ₀) = Σ_{i=0}^{N−2m−1} (x_{i+2m} − 2x_{i+m} + x_i)² / (2 (mτ₀)² (N − 2m))` on the
/// `N` phase points.
///
/// ```
/// use gyroalign_noise::allan::{oadev, DataType, Taus};
///
/// // 1000 rate samples at 100 Hz: a deterministic "noise" for the example.
/// let y: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 1000) as f64 / 1000.0 - 0.5).collect();
/// let r = oadev(&y, 100.0, DataType::Rate, &Taus::Octave)?;
/// assert_eq!(r.taus[..3], [0.01, 0.02, 0.04]);
/// assert_eq!(r.ns[0], 999); // N − 2m with N = 1001 phase points
/// assert!(r.dev_low[0] < r.devs[0] && r.devs[0] < r.dev_high[0]);
/// # Ok::<(), gyroalign_noise::NoiseError>(())
/// ```
pub fn oadev(data: &[f64], rate: f64, data_type: DataType, taus: &Taus) -> Result<AllanDeviation> {
    deviation(Statistic::Oadev, data, rate, data_type, taus)
}

/// Modified Allan deviation, NIST SP 1065 eq. (14); see [`deviation`].
pub fn mdev(data: &[f64], rate: f64, data_type: DataType, taus: &Taus) -> Result<AllanDeviation> {
    deviation(Statistic::Mdev, data, rate, data_type, taus)
}

/// Time deviation `τ·MDEV/√3` (unit·s), NIST SP 1065 eq. (15); see [`deviation`].
pub fn tdev(data: &[f64], rate: f64, data_type: DataType, taus: &Taus) -> Result<AllanDeviation> {
    deviation(Statistic::Tdev, data, rate, data_type, taus)
}

/// Hadamard deviation (non-overlapping), NIST SP 1065 eq. (17)–(18); see [`deviation`].
pub fn hdev(data: &[f64], rate: f64, data_type: DataType, taus: &Taus) -> Result<AllanDeviation> {
    deviation(Statistic::Hdev, data, rate, data_type, taus)
}

/// Overlapping Hadamard deviation, NIST SP 1065 eq. (20); see [`deviation`].
pub fn ohdev(data: &[f64], rate: f64, data_type: DataType, taus: &Taus) -> Result<AllanDeviation> {
    deviation(Statistic::Ohdev, data, rate, data_type, taus)
}

/// The averaging factors for `taus` (sorted, unique, all with `n ≥ 2`).
fn averaging_factors(
    stat: Statistic,
    n_phase: usize,
    n_data: usize,
    rate: f64,
    taus: &Taus,
) -> Result<Vec<usize>> {
    let max_m = stat.max_m(n_phase);
    let ms = match taus {
        Taus::Octave => (0..usize::BITS)
            .map_while(|k| 1usize.checked_shl(k))
            .take_while(|&m| m <= max_m)
            .collect(),
        Taus::Decade => {
            let mut ms = Vec::new();
            let mut p = 1usize;
            'outer: loop {
                for f in [1, 2, 4] {
                    match p.checked_mul(f) {
                        Some(m) if m <= max_m => ms.push(m),
                        _ => break 'outer,
                    }
                }
                match p.checked_mul(10) {
                    Some(next) => p = next,
                    None => break,
                }
            }
            ms
        }
        Taus::Log10 => {
            // AllanTools: `np.logspace(0, log10(N), int(10 log10(N)))` rounded (ties to
            // even), kept below N and de-duplicated; numpy's linspace sets the last
            // exponent to the end point exactly.
            // `prepare` guarantees N ≥ 4 phase points, so `count` ≥ 6.
            let top = (n_phase as f64).log10();
            let count = (10.0 * top) as usize;
            let step = top / (count - 1) as f64;
            let mut ms: Vec<usize> = (0..count)
                .map(|k| {
                    let e = if k + 1 == count { top } else { k as f64 * step };
                    10f64.powf(e).round_ties_even() as usize
                })
                .filter(|&m| m >= 1 && m <= max_m)
                .collect();
            ms.dedup();
            ms
        }
        Taus::All => (1..=max_m).collect(),
        Taus::List(list) => {
            at_least("taus", list.len(), 1)?;
            let mut ms = Vec::with_capacity(list.len());
            for &tau in list {
                positive("taus", tau)?;
                let mf = (tau * rate).round_ties_even();
                if mf < 1.0 {
                    return Err(NoiseError::invalid(
                        "taus",
                        tau,
                        "must be at least half a sample interval (round(tau * rate) >= 1)",
                    ));
                }
                // Saturating float-to-int conversion: huge taus become usize::MAX.
                let m = mf as usize;
                if m > max_m {
                    return Err(NoiseError::TauTooLong {
                        tau,
                        m,
                        len: n_data,
                        max_tau: max_m as f64 / rate,
                    });
                }
                ms.push(m);
            }
            ms.sort_unstable();
            ms.dedup();
            ms
        }
    };
    Ok(ms)
}

/// The deviation at one averaging factor `m` with `n ≥ 2` terms (checked by the caller).
fn deviation_at(stat: Statistic, x: &[f64], rate: f64, m: usize, n: usize) -> f64 {
    let mf = m as f64;
    let nf = n as f64;
    match stat {
        Statistic::Adev | Statistic::Oadev => {
            let stride = if stat == Statistic::Adev { m } else { 1 };
            let s = sum_sq_second_differences(x, m, stride, n);
            // AllanTools: sqrt(s / (2 n)) / m * rate
            (s / (2.0 * nf)).sqrt() / mf * rate
        }
        Statistic::Mdev | Statistic::Tdev => {
            let tau = mf / rate;
            let s = mdev_sum(x, m, n);
            let md = (s / (2.0 * mf * mf * tau * tau * nf)).sqrt();
            if stat == Statistic::Tdev {
                tau * md / 3f64.sqrt()
            } else {
                md
            }
        }
        Statistic::Hdev | Statistic::Ohdev => {
            let stride = if stat == Statistic::Hdev { m } else { 1 };
            let s = sum_sq_third_differences(x, m, stride, n);
            let tau0 = 1.0 / rate;
            (s / 6.0 / nf).sqrt() / (tau0 * mf)
        }
    }
}

/// `Σ_{k<n} f(k)²`, with four interleaved partial sums (speed; the order is fixed, so the
/// result is deterministic).
#[inline(always)]
fn sum_sq(n: usize, f: impl Fn(usize) -> f64) -> f64 {
    let (mut s0, mut s1, mut s2, mut s3) = (0.0, 0.0, 0.0, 0.0);
    let mut k = 0;
    while k + 4 <= n {
        let (a, b, c, d) = (f(k), f(k + 1), f(k + 2), f(k + 3));
        s0 += a * a;
        s1 += b * b;
        s2 += c * c;
        s3 += d * d;
        k += 4;
    }
    while k < n {
        let a = f(k);
        s0 += a * a;
        k += 1;
    }
    (s0 + s1) + (s2 + s3)
}

/// `Σ_k (x_{i+2m} − 2x_{i+m} + x_i)²` over `i = k·stride`, `k < n`.
fn sum_sq_second_differences(x: &[f64], m: usize, stride: usize, n: usize) -> f64 {
    if stride == 1 {
        // The same four partial sums as `sum_sq`, over exact chunks: no bounds checks,
        // so the loop vectorises.
        let (x0, x1, x2) = (&x[..n], &x[m..m + n], &x[2 * m..2 * m + n]);
        let mut acc = [0.0f64; 4];
        let (c0, c1, c2) = (x0.chunks_exact(4), x1.chunks_exact(4), x2.chunks_exact(4));
        let tail = c0.remainder().len();
        for ((a, b), c) in c0.zip(c1).zip(c2) {
            for j in 0..4 {
                let d = c[j] - 2.0 * b[j] + a[j];
                acc[j] += d * d;
            }
        }
        for i in n - tail..n {
            let d = x2[i] - 2.0 * x1[i] + x0[i];
            acc[0] += d * d;
        }
        (acc[0] + acc[1]) + (acc[2] + acc[3])
    } else {
        let (x0, x1, x2) = (x, &x[m..], &x[2 * m..]);
        sum_sq(n, |k| {
            let i = k * stride;
            x2[i] - 2.0 * x1[i] + x0[i]
        })
    }
}

/// `Σ_k (x_{i+3m} − 3x_{i+2m} + 3x_{i+m} − x_i)²` over `i = k·stride`, `k < n`.
fn sum_sq_third_differences(x: &[f64], m: usize, stride: usize, n: usize) -> f64 {
    if stride == 1 {
        let (x0, x1, x2, x3) = (
            &x[..n],
            &x[m..m + n],
            &x[2 * m..2 * m + n],
            &x[3 * m..3 * m + n],
        );
        sum_sq(n, |i| x3[i] - 3.0 * x2[i] + 3.0 * x1[i] - x0[i])
    } else {
        let (x0, x1, x2, x3) = (x, &x[m..], &x[2 * m..], &x[3 * m..]);
        sum_sq(n, |k| {
            let i = k * stride;
            x3[i] - 3.0 * x2[i] + 3.0 * x1[i] - x0[i]
        })
    }
}

/// MDEV's `Σ_j v_j²`, `v_j = Σ_{i=j}^{j+m−1} (x_{i+2m} − 2x_{i+m} + x_i)`, for `n` values of
/// `j`: `v_0` directly, then `v_j = v_0 + Σ_{k<j} (x_{k+3m} − 3x_{k+2m} + 3x_{k+m} − x_k)`,
/// AllanTools' (and `adev_lib.c`'s) running form.
fn mdev_sum(x: &[f64], m: usize, n: usize) -> f64 {
    let v: f64 = x[..m]
        .iter()
        .zip(&x[m..2 * m])
        .zip(&x[2 * m..3 * m])
        .map(|((&a, &b), &c)| c - 2.0 * b + a)
        .sum();
    let e = n - 1;
    let mut s = v * v;
    let mut c = 0.0;
    for (((&a, &b), &cc), &dd) in x[..e]
        .iter()
        .zip(&x[m..m + e])
        .zip(&x[2 * m..2 * m + e])
        .zip(&x[3 * m..3 * m + e])
    {
        c += dd - 3.0 * cc + 3.0 * b - a;
        let w = v + c;
        s += w * w;
    }
    s
}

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
enum IdFailure {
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

fn noise_id_core(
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

/// The α range Greenhall's EDF supports for difference order `d`: `α + 2d > 1`,
/// `−4 ≤ α ≤ 2`.
fn edf_alpha_range(d: u32) -> (i32, i32) {
    ((2 - 2 * d as i32).max(-4), 2)
}

/// Equivalent degrees of freedom of a finite-difference variance estimator, by Greenhall's
/// algorithm (C. A. Greenhall and W. J. Riley, "Uncertainty of stability variances based
/// on finite differences", Proc. 35th PTTI, 2003, §3), as AllanTools' `edf_greenhall`.
///
/// * `alpha`: power-law exponent of `S_y(f) ∝ f^α`, `−4…2`, with `α + 2d > 1`;
/// * `d`: difference order, 1 (first difference), 2 (Allan: ADEV…TDEV), 3 (Hadamard);
/// * `m`: averaging factor (`τ = m τ₀`);
/// * `overlapping`: stride factor `S = m` (OADEV, MDEV, TDEV, OHDEV) instead of 1;
/// * `modified`: filter factor `F = 1` (MDEV, TDEV) instead of `m`;
/// * `n_phase`: number of phase points `N`.
///
/// With `L = m/F + m d` and `M = 1 + ⌊S (N − L)/m⌋` summands, `1/edf` is Greenhall's
/// `BasicSum(J, M, S, F)/(M s_z(0)²)` (his eq. 10, `J = min(M, (d+1)S) ≤ J_max = 100`), or
/// the Table 1–3 approximations for larger `J`, in his four cases (modified; unmodified
/// α ≤ 0; α = 1; α = 2). Unlike AllanTools, case 4 with `⌈M/S⌉ ≤ d` is implemented
/// (`1/edf = [1 + 2 Σ_{k=1}^{K−1} (1 − k/r) C(2d, d−k)² / C(2d, d)²]/M`, `r = M/S`).
/// Returns NaN for arguments outside these ranges or too few points (`M < 1`).
pub fn edf_greenhall(
    alpha: i32,
    d: u32,
    m: usize,
    overlapping: bool,
    modified: bool,
    n_phase: usize,
) -> f64 {
    if !(1..=3).contains(&d) || !(-4..=2).contains(&alpha) || alpha + 2 * d as i32 <= 1 || m == 0 {
        return f64::NAN;
    }
    let mf = m as f64;
    let df = f64::from(d);
    let f = if modified { 1.0 } else { mf };
    let s = if overlapping { mf } else { 1.0 };
    let l = mf / f + mf * df;
    let big_m = 1.0 + (s * (n_phase as f64 - l) / mf).floor();
    if big_m < 1.0 {
        return f64::NAN;
    }
    let j = big_m.min((df + 1.0) * s);
    let r = big_m / s;
    let inv_edf = if modified {
        // Case 1: modified variances, all alpha.
        if j <= J_MAX {
            (1.0 / (sz(0.0, 1.0, alpha, d).powi(2) * big_m)) * basic_sum(j, big_m, s, 1.0, alpha, d)
        } else if r > df + 1.0 {
            let (a0, a1) = greenhall_table1(alpha, d);
            (1.0 / r) * (a0 - a1 / r)
        } else {
            let m_prime = J_MAX / r;
            (1.0 / (sz(0.0, 1.0, alpha, d).powi(2) * J_MAX))
                * basic_sum(J_MAX, J_MAX, m_prime, 1.0, alpha, d)
        }
    } else if alpha <= 0 {
        // Case 2: unmodified variances, alpha <= 0.
        if j <= J_MAX {
            let m_prime = if mf * (df + 1.0) <= J_MAX {
                mf
            } else {
                f64::INFINITY
            };
            (1.0 / (sz(0.0, m_prime, alpha, d).powi(2) * big_m))
                * basic_sum(j, big_m, s, m_prime, alpha, d)
        } else if r > df + 1.0 {
            let (a0, a1) = greenhall_table2(alpha, d);
            (1.0 / r) * (a0 - a1 / r)
        } else {
            let m_prime = J_MAX / r;
            (1.0 / (sz(0.0, f64::INFINITY, alpha, d).powi(2) * J_MAX))
                * basic_sum(J_MAX, J_MAX, m_prime, f64::INFINITY, alpha, d)
        }
    } else if alpha == 1 {
        // Case 3: unmodified variances, flicker phase noise.
        if j <= J_MAX {
            (1.0 / (sz(0.0, mf, 1, d).powi(2) * big_m)) * basic_sum(j, big_m, s, mf, 1, d)
        } else {
            let (b0, b1) = greenhall_table3(d);
            let b = b0 + b1 * mf.ln();
            if r > df + 1.0 {
                let (a0, a1) = greenhall_table2(alpha, d);
                (1.0 / (b.powi(2) * r)) * (a0 - a1 / r)
            } else {
                let m_prime = J_MAX / r;
                (1.0 / (b.powi(2) * J_MAX)) * basic_sum(J_MAX, J_MAX, m_prime, m_prime, 1, d)
            }
        }
    } else {
        // Case 4: unmodified variances, white phase noise (alpha = 2).
        let k = r.ceil();
        let c2d = binomial(2 * d, d);
        if k <= df {
            let mut sum = 0.0;
            let mut kk = 1u32;
            while f64::from(kk) < k {
                sum += (1.0 - f64::from(kk) / r) * binomial(2 * d, d - kk).powi(2);
                kk += 1;
            }
            (1.0 + 2.0 * sum / (c2d * c2d)) / big_m
        } else {
            let a0 = binomial(4 * d, 2 * d) / c2d.powi(2);
            let a1 = df / 2.0;
            (1.0 / big_m) * (a0 - a1 / r)
        }
    };
    1.0 / inv_edf
}

/// Binomial coefficient for the small arguments of case 4.
fn binomial(n: u32, k: u32) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * f64::from(n - i) / f64::from(i + 1))
}

/// Greenhall's eq. (10).
fn basic_sum(j: f64, big_m: f64, s: f64, f: f64, alpha: i32, d: u32) -> f64 {
    let first = sz(0.0, f, alpha, d).powi(2);
    let second = (1.0 - j / big_m) * sz(j / s, f, alpha, d).powi(2);
    let mut third = 0.0;
    let mut jj = 1.0;
    while jj < j.trunc() {
        third += 2.0 * (1.0 - jj / big_m) * sz(jj / s, f, alpha, d).powi(2);
        jj += 1.0;
    }
    first + second + third
}

/// Greenhall's eq. (9): autocovariance of the `d`-th difference.
fn sz(t: f64, f: f64, alpha: i32, d: u32) -> f64 {
    let x = |u: f64| sx(u, f, alpha);
    match d {
        1 => 2.0 * x(t) - x(t - 1.0) - x(t + 1.0),
        2 => 6.0 * x(t) - 4.0 * x(t - 1.0) - 4.0 * x(t + 1.0) + x(t - 2.0) + x(t + 2.0),
        _ => {
            20.0 * x(t) - 15.0 * x(t - 1.0) - 15.0 * x(t + 1.0)
                + 6.0 * x(t - 2.0)
                + 6.0 * x(t + 2.0)
                - x(t - 3.0)
                - x(t + 3.0)
        }
    }
}

/// Greenhall's eq. (8).
fn sx(t: f64, f: f64, alpha: i32) -> f64 {
    if f.is_infinite() {
        return sw(t, alpha + 2);
    }
    let a = 2.0 * sw(t, alpha);
    let b = sw(t - 1.0 / f, alpha);
    let c = sw(t + 1.0 / f, alpha);
    f.powf(2.0) * (a - b - c)
}

/// Greenhall's eq. (7): generalized autocovariance of the pure power law (up to a sign per
/// α, which cancels in the EDF), as AllanTools writes it.
fn sw(t: f64, alpha: i32) -> f64 {
    let log_term = |p: f64| {
        if t == 0.0 {
            0.0
        } else {
            t.powf(p) * t.abs().ln()
        }
    };
    match alpha {
        2 => -t.abs(),
        1 => log_term(2.0),
        0 => t.powf(3.0).abs(),
        -1 => log_term(4.0),
        -2 => t.powf(5.0).abs(),
        -3 => log_term(6.0),
        _ => t.powf(7.0).abs(),
    }
}

/// Greenhall's Table 1 (modified variances), `(a0, a1)` by α (rows +2…−4) and `d`.
fn greenhall_table1(alpha: i32, d: u32) -> (f64, f64) {
    const T: [[(f64, f64); 3]; 7] = [
        [
            (2.0 / 3.0, 1.0 / 3.0),
            (7.0 / 9.0, 1.0 / 2.0),
            (22.0 / 25.0, 2.0 / 3.0),
        ],
        [(0.840, 0.345), (0.997, 0.616), (1.141, 0.843)],
        [(1.079, 0.368), (1.033, 0.607), (1.184, 0.848)],
        [(-1.0, -1.0), (1.048, 0.534), (1.180, 0.816)],
        [(-1.0, -1.0), (1.302, 0.535), (1.175, 0.777)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.194, 0.703)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.489, 0.702)],
    ];
    T[(2 - alpha) as usize][(d - 1) as usize]
}

/// Greenhall's Table 2 (unmodified variances), `(a0, a1)` by α (rows +2…−4) and `d`.
fn greenhall_table2(alpha: i32, d: u32) -> (f64, f64) {
    const T: [[(f64, f64); 3]; 7] = [
        [
            (3.0 / 2.0, 1.0 / 2.0),
            (35.0 / 18.0, 1.0),
            (231.0 / 100.0, 3.0 / 2.0),
        ],
        [(78.6, 25.2), (790.0, 410.0), (9950.0, 6520.0)],
        [
            (2.0 / 3.0, 1.0 / 6.0),
            (2.0 / 3.0, 1.0 / 3.0),
            (7.0 / 9.0, 1.0 / 2.0),
        ],
        [(-1.0, -1.0), (0.852, 0.375), (0.997, 0.617)],
        [(-1.0, -1.0), (1.079, 0.368), (1.033, 0.607)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.053, 0.553)],
        [(-1.0, -1.0), (-1.0, -1.0), (1.302, 0.535)],
    ];
    T[(2 - alpha) as usize][(d - 1) as usize]
}

/// Greenhall's Table 3 (α = 1, unmodified), `(b0, b1)` by `d`.
fn greenhall_table3(d: u32) -> (f64, f64) {
    const T: [(f64, f64); 3] = [(6.0, 4.0), (15.23, 12.0), (47.8, 40.0)];
    T[(d - 1) as usize]
}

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
    if !(ci > 0.0 && ci < 1.0) {
        return Err(NoiseError::invalid("ci", ci, "must be in (0, 1)"));
    }
    Ok(chi2_interval(dev, edf, ci))
}

/// [`confidence_interval`] without validation: NaN where undefined.
fn chi2_interval(dev: f64, edf: f64, ci: f64) -> (f64, f64) {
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
fn chi2_quantile(k: f64, p: f64) -> f64 {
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{RngExt, SeedableRng};
    use rand_distr::StandardNormal;
    use rand_xoshiro::Xoshiro256PlusPlus;

    // ---------------------------------------------------------------- helpers

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// One unit of the last digit of a published decimal literal ("91.22945" → 1e-5,
    /// "2.922319e-01" → 1e-7).
    fn last_digit_unit(published: &str) -> f64 {
        let (mantissa, exp) = match published.split_once(['e', 'E']) {
            Some((m, e)) => (m, e.parse::<i32>().unwrap()),
            None => (published, 0),
        };
        let decimals = mantissa.split_once('.').map_or(0, |(_, f)| f.len()) as i32;
        10f64.powi(exp - decimals)
    }

    /// `|got − published| ≤ units × (one unit of the last published digit)`.
    ///
    /// `units = 0.5` is "the computed value rounded to the published digits equals the
    /// published value".
    fn check_published(got: f64, published: &str, units: f64, what: &str) {
        let p: f64 = published.parse().unwrap();
        let tol = units * last_digit_unit(published) + 1e-13 * p.abs();
        assert!(
            (got - p).abs() <= tol,
            "{what}: computed {got:.10e}, published {published}, |diff| = {:.3e} > {tol:.3e}",
            (got - p).abs()
        );
    }

    fn list(taus: &[f64]) -> Taus {
        Taus::List(taus.to_vec())
    }

    // ---------------------------------------------------------------- NBS14 data

    /// NBS14 10-point frequency data (NIST SP 1065 p. 107), tau0 = 1 s.
    const NBS14_10_FREQ: [f64; 9] = [
        892.0, 809.0, 823.0, 798.0, 671.0, 644.0, 883.0, 903.0, 677.0,
    ];

    /// The same as published phase (rounded to 5 decimals; 48.55555 is truncated in the
    /// publication and used as is, like the AllanTools test).
    const NBS14_10_PHASE: [f64; 10] = [
        0.00000, 103.11111, 123.22222, 157.33333, 166.44444, 48.55555, -96.33333, -2.22222,
        111.88889, 0.00000,
    ];

    /// Published NBS14 10-point values at tau = 1, 2 and AllanTools' n (NIST SP 1065
    /// pp. 107–108, Riley's test suite).
    #[rustfmt::skip]
    const NBS14_10_PUBLISHED: [(Statistic, &str, &str, usize, usize); 6] = [
        (Statistic::Adev, "91.22945", "115.8082", 8, 3),
        (Statistic::Oadev, "91.22945", "85.95287", 8, 6),
        (Statistic::Mdev, "91.22945", "74.78849", 8, 5),
        (Statistic::Tdev, "52.67135", "86.35831", 8, 5),
        (Statistic::Hdev, "70.80608", "116.7980", 7, 2),
        (Statistic::Ohdev, "70.80607", "85.61487", 7, 4),
    ];

    /// Full-precision AllanTools 2024.6 values (obtained by running
    /// `allantools.<stat>(data, 1.0, data_type, [1, 2])`): devs at tau = 1, 2 from
    /// frequency input, then from the rounded phase input.
    #[rustfmt::skip]
    const NBS14_10_ALLANTOOLS: [(Statistic, [f64; 2], [f64; 2]); 6] = [
        (Statistic::Adev, [91.22944974074983, 115.80821070488338], [91.22944791842167, 115.80820790931304]),
        (Statistic::Oadev, [91.22944974074983, 85.952869837681], [91.22944791842167, 85.95286796650053]),
        (Statistic::Mdev, [91.22944974074983, 74.78849343314786], [91.22944791842167, 74.7884917509038]),
        (Statistic::Tdev, [52.67134736584335, 86.35831363182896], [52.6713463137217, 86.35831168934084]),
        (Statistic::Hdev, [70.80607318585038, 116.79799156378218], [70.80607099677269, 116.79798838878465]),
        (Statistic::Ohdev, [70.80607318585038, 85.61487166374776], [70.80607099677269, 85.61486977909664]),
    ];

    /// The NBS14 1000-point frequency data: Park–Miller "minimal standard" LCG
    /// `n[i+1] = 16807 n[i] mod (2³¹ − 1)`, `n[0] = 1234567890`, `y = n/(2³¹ − 1)`.
    fn nbs14_1000_ints() -> Vec<u64> {
        let mut n = vec![1_234_567_890u64];
        for i in 0..999 {
            n.push(16807 * n[i] % 2_147_483_647);
        }
        n
    }

    fn nbs14_1000() -> Vec<f64> {
        nbs14_1000_ints()
            .into_iter()
            .map(|n| n as f64 / 2_147_483_647.0)
            .collect()
    }

    /// Published 1000-point values at tau = 1, 10, 100 (NIST SP 1065 p. 108) with
    /// AllanTools' n.
    #[rustfmt::skip]
    const NBS14_1000_PUBLISHED: [(Statistic, [&str; 3], [usize; 3]); 6] = [
        (Statistic::Adev, ["2.922319e-01", "9.965736e-02", "3.897804e-02"], [999, 99, 9]),
        (Statistic::Oadev, ["2.922319e-01", "9.159953e-02", "3.241343e-02"], [999, 981, 801]),
        (Statistic::Mdev, ["2.922319e-01", "6.172376e-02", "2.170921e-02"], [999, 972, 702]),
        (Statistic::Tdev, ["1.687202e-01", "3.563623e-01", "1.253382e+00"], [999, 972, 702]),
        (Statistic::Hdev, ["2.943883e-01", "1.052754e-01", "3.910860e-02"], [998, 98, 8]),
        (Statistic::Ohdev, ["2.943883e-01", "9.581083e-02", "3.237638e-02"], [998, 971, 701]),
    ];

    /// Octave table of the 1000-point set at full precision (AllanTools 2024.6; agrees
    /// with every Stable32 value to its 5 digits), m = 1, 2, 4, …, 256, and n.
    #[rustfmt::skip]
    const NBS14_1000_OCTAVE: [(Statistic, &[f64], &[usize]); 6] = [
        (
            Statistic::Adev,
            &[
                2.922318781e-01, 2.051016156e-01, 1.494271424e-01, 1.101348033e-01, 6.238133981e-02,
                5.623294473e-02, 3.254990544e-02, 3.385519512e-02, 1.079927226e-02,
            ],
            &[999, 499, 249, 124, 61, 30, 14, 6, 2],
        ),
        (
            Statistic::Oadev,
            &[
                2.922318781e-01, 2.010160422e-01, 1.447913072e-01, 1.057038501e-01, 6.191477842e-02,
                4.808214262e-02, 3.623721299e-02, 2.767385582e-02, 1.028221764e-02,
            ],
            &[999, 997, 993, 985, 969, 937, 873, 745, 489],
        ),
        (
            Statistic::Mdev,
            &[
                2.922318781e-01, 1.582071983e-01, 1.077973745e-01, 7.419220013e-02, 4.137594628e-02,
                3.425498087e-02, 2.787105115e-02, 1.866932874e-02, 4.254511495e-03,
            ],
            &[999, 996, 990, 978, 954, 906, 810, 618, 234],
        ),
        (
            Statistic::Tdev,
            &[
                1.687201535e-01, 1.826819370e-01, 2.489473728e-01, 3.426790937e-01, 3.822146195e-01,
                6.328679176e-01, 1.029846969e+00, 1.379678973e+00, 6.288238994e-01,
            ],
            &[999, 996, 990, 978, 954, 906, 810, 618, 234],
        ),
        (
            Statistic::Hdev,
            &[
                2.943883291e-01, 2.071573833e-01, 1.488979675e-01, 1.164908142e-01, 5.958868770e-02,
                5.469689616e-02, 3.056864017e-02, 3.805990930e-02,
            ],
            &[998, 498, 248, 123, 60, 29, 13, 5],
        ),
        (
            Statistic::Ohdev,
            &[
                2.943883291e-01, 2.012483296e-01, 1.436803306e-01, 1.098722637e-01, 6.063762921e-02,
                4.509503283e-02, 3.382370898e-02, 2.914663224e-02, 1.013781915e-02,
            ],
            &[998, 995, 989, 977, 953, 905, 809, 617, 233],
        ),
    ];

    // ---------------------------------------------------------------- NBS14 tests

    #[test]
    fn frequency_to_phase_follows_allantools() {
        let x = frequency_to_phase(&NBS14_10_FREQ, 1.0);
        assert_eq!(x.len(), 10);
        assert_eq!(x[0], 0.0);
        // The published phase is rounded to 5 decimals (48.55555 truncated).
        for (a, b) in x.iter().zip(NBS14_10_PHASE) {
            assert!((a - b).abs() <= 1.0e-5, "{a} vs {b}");
        }
        assert!(x[9].abs() < 1e-10);
        // dt = 1/rate scales the phase.
        let x2 = frequency_to_phase(&NBS14_10_FREQ, 4.0);
        for (a, b) in x.iter().zip(&x2) {
            assert!((a / 4.0 - b).abs() <= 1e-12 * a.abs().max(1.0));
        }
        assert_eq!(frequency_to_phase(&[], 1.0), vec![0.0]);
    }

    /// NBS14 10-point: the published digits, from frequency and from phase input.
    ///
    /// Tolerance: the computed value rounded to the published digits must equal the
    /// published value (|diff| ≤ 0.5 unit of the last digit), except HDEV at tau = 1,
    /// allowed 1 unit: the published 70.80608 disagrees with the published OHDEV 70.80607
    /// for what is at m = 1 the very same estimator (exact value 70.806073; AllanTools'
    /// own test uses 70.80607).
    #[test]
    fn nbs14_10_point_published_values() {
        for (data, data_type) in [
            (&NBS14_10_FREQ[..], DataType::Rate),
            (&NBS14_10_PHASE[..], DataType::Phase),
        ] {
            for (stat, p1, p2, n1, n2) in NBS14_10_PUBLISHED {
                let r = deviation(stat, data, 1.0, data_type, &list(&[1.0, 2.0])).unwrap();
                assert_eq!(r.taus, vec![1.0, 2.0]);
                assert_eq!(r.ns, vec![n1, n2], "{stat} {data_type:?}");
                let units1 = if stat == Statistic::Hdev { 1.0 } else { 0.5 };
                check_published(
                    r.devs[0],
                    p1,
                    units1,
                    &format!("{stat} {data_type:?} tau=1"),
                );
                check_published(r.devs[1], p2, 0.5, &format!("{stat} {data_type:?} tau=2"));
                // The same with the default octave taus (m = 1, 2 for all but OADEV,
                // which also has m = 4 with n = 2).
                let o = deviation(stat, data, 1.0, data_type, &Taus::Octave).unwrap();
                assert_eq!(o.devs[..2], r.devs[..]);
            }
        }
    }

    #[test]
    fn nbs14_10_point_matches_allantools_to_1e_9() {
        for (stat, from_freq, from_phase) in NBS14_10_ALLANTOOLS {
            let f = deviation(
                stat,
                &NBS14_10_FREQ,
                1.0,
                DataType::Rate,
                &list(&[1.0, 2.0]),
            )
            .unwrap();
            let p = deviation(
                stat,
                &NBS14_10_PHASE,
                1.0,
                DataType::Phase,
                &list(&[1.0, 2.0]),
            )
            .unwrap();
            for k in 0..2 {
                assert!(
                    rel(f.devs[k], from_freq[k]) < 1e-9,
                    "{stat} freq {k}: {}",
                    f.devs[k]
                );
                assert!(
                    rel(p.devs[k], from_phase[k]) < 1e-9,
                    "{stat} phase {k}: {}",
                    p.devs[k]
                );
                let n = f.ns[k] as f64;
                assert!(rel(f.errs[k], from_freq[k] / n.sqrt()) < 1e-9);
            }
            // Too few points for the lag-1 noise identification: alpha falls back to 0.
            assert_eq!(f.alpha, vec![0, 0]);
        }
        assert_eq!(
            oadev(&NBS14_10_FREQ, 1.0, DataType::Rate, &Taus::Octave)
                .unwrap()
                .ns,
            vec![8, 6, 2]
        );
    }

    #[test]
    fn nbs14_1000_point_generator() {
        let n = nbs14_1000_ints();
        assert_eq!(
            n[1..5],
            [395_529_916, 1_209_410_747, 633_705_974, 1_324_899_545]
        );
        assert_eq!(n.iter().sum::<u64>(), 1_051_782_649_709);
        let y = nbs14_1000();
        let head = [
            0.574890473,
            0.184182970,
            0.563175766,
            0.295092340,
            0.616954428,
            0.153070815,
            0.661187349,
            0.575777924,
            0.099567935,
            0.438289978,
        ];
        for (a, b) in y.iter().zip(head) {
            assert!((a - b).abs() < 5e-10);
        }
        assert!((y.iter().sum::<f64>() - 489.774462859507).abs() < 1e-9);
    }

    /// 1000-point published values at tau = 1, 10, 100, to the published digits
    /// (0.5 unit of the last digit), except HDEV at tau = 100, allowed 1 unit: the exact
    /// value is 3.9108606e-02 (AllanTools prints 3.910861e-02), published 3.910860e-02.
    #[test]
    fn nbs14_1000_point_published_values() {
        let y = nbs14_1000();
        let x = frequency_to_phase(&y, 1.0);
        for (stat, published, ns) in NBS14_1000_PUBLISHED {
            for (data, data_type) in [(&y, DataType::Rate), (&x, DataType::Phase)] {
                let r = deviation(stat, data, 1.0, data_type, &list(&[1.0, 10.0, 100.0])).unwrap();
                assert_eq!(r.taus, vec![1.0, 10.0, 100.0]);
                assert_eq!(r.ns, ns.to_vec(), "{stat}");
                for (k, (&dev, value)) in r.devs.iter().zip(published).enumerate() {
                    let units = if stat == Statistic::Hdev && k == 2 {
                        1.0
                    } else {
                        0.5
                    };
                    check_published(dev, value, units, &format!("{stat} tau={}", r.taus[k]));
                }
            }
        }
    }

    /// The full-precision octave table (m = 1 … 256) to 1e-9 relative, with n, from
    /// frequency and from phase input.
    #[test]
    fn nbs14_1000_point_octave_table() {
        let y = nbs14_1000();
        let x = frequency_to_phase(&y, 1.0);
        for (stat, devs, ns) in NBS14_1000_OCTAVE {
            for (data, data_type) in [(&y, DataType::Rate), (&x, DataType::Phase)] {
                let r = deviation(stat, data, 1.0, data_type, &Taus::Octave).unwrap();
                let taus: Vec<f64> = (0..devs.len()).map(|k| (1u32 << k) as f64).collect();
                assert_eq!(r.taus, taus, "{stat}");
                assert_eq!(r.ns, ns.to_vec(), "{stat}");
                for (k, (&got, &want)) in r.devs.iter().zip(devs.iter()).enumerate() {
                    assert!(
                        rel(got, want) < 1e-9,
                        "{stat} m={}: {got:.10e} vs {want:.10e}",
                        1 << k
                    );
                }
                // Rate and the equivalent phase give the same noise types; the data are
                // white rate noise, and AllanTools identifies alpha = 0 up to m = 32 (it
                // cannot beyond, where we carry 0 forward).
                assert!(r.alpha.iter().all(|&a| a == 0), "{stat}: {:?}", r.alpha);
            }
        }
    }

    /// Confidence intervals on the 1000-point set against Stable32 1.60's min/max sigma
    /// (PHASE.DAT octave runs, noise type set to white FM, confidence factor 0.683;
    /// NBS14 notes, and AllanTools' `tests/phasedat/phase_dat_{adev,oadev}_octave.txt`
    /// for the other rows).
    ///
    /// Our intervals are AllanTools': Greenhall's EDF with α = 0 and the exact chi-squared
    /// quantiles for 68.27 %; they match AllanTools to 1e-9. They do **not** reproduce
    /// Stable32 to its 5 digits everywhere: solving Stable32's bounds for the EDF gives
    /// ≈ 790 for OADEV/ADEV at m = 1 where Greenhall's algorithm gives 782.03, and about
    /// 1 % more than Greenhall up to m = 4 (ADEV) or 8 (OADEV); beyond, the implied EDF
    /// agrees with Greenhall's to the 4–5 digits Stable32 prints (86.4 vs 86.37 for OADEV
    /// at m = 16; 4.24 vs 4.235 for ADEV at m = 128, where our lower bound 2.6481e-02
    /// matches to all digits) and the bounds agree to ≤ 1.5e-4. So Stable32 1.60 uses a
    /// slightly different EDF at small m and, apparently, a coarser chi-squared inverse;
    /// its confidence factor 0.683 instead of 0.6827 accounts for only ~1e-5. What is
    /// defensible, and asserted: agreement with AllanTools to 1e-9, and with Stable32 to
    /// 5e-4 relative (AllanTools' own test allows 1e-3); the largest difference is 3.3e-4
    /// (OADEV m = 8).
    #[test]
    fn confidence_intervals_against_allantools_and_stable32() {
        let y = nbs14_1000();
        // (statistic, m, Stable32 min sigma, Stable32 max sigma)
        #[rustfmt::skip]
        let stable32: [(Statistic, usize, f64, f64); 16] = [
            (Statistic::Oadev, 1, 2.8515e-01, 2.9987e-01),
            (Statistic::Oadev, 2, 1.9520e-01, 2.0738e-01),
            (Statistic::Oadev, 4, 1.3931e-01, 1.5098e-01),
            (Statistic::Oadev, 8, 1.0038e-01, 1.1198e-01),
            (Statistic::Oadev, 16, 5.7696e-02, 6.7217e-02),
            (Statistic::Oadev, 32, 4.3654e-02, 5.4202e-02),
            (Statistic::Oadev, 64, 3.1755e-02, 4.3377e-02),
            (Statistic::Oadev, 128, 2.3045e-02, 3.7027e-02),
            (Statistic::Adev, 1, 2.8515e-01, 2.9987e-01),
            (Statistic::Adev, 2, 1.9787e-01, 2.1319e-01),
            (Statistic::Adev, 4, 1.4201e-01, 1.5815e-01),
            (Statistic::Adev, 8, 1.0254e-01, 1.1971e-01),
            (Statistic::Adev, 16, 5.6510e-02, 7.0567e-02),
            (Statistic::Adev, 32, 4.9153e-02, 6.7635e-02),
            (Statistic::Adev, 64, 2.7109e-02, 4.3537e-02),
            (Statistic::Adev, 128, 2.6481e-02, 5.5744e-02),
        ];
        let oa = oadev(&y, 1.0, DataType::Rate, &Taus::Octave).unwrap();
        let ad = adev(&y, 1.0, DataType::Rate, &Taus::Octave).unwrap();
        for (stat, m, lo, hi) in stable32 {
            let r = if stat == Statistic::Oadev { &oa } else { &ad };
            let k = m.trailing_zeros() as usize;
            assert_eq!(r.taus[k], m as f64);
            assert_eq!(r.alpha[k], 0);
            assert!(
                rel(r.dev_low[k], lo) < 5e-4,
                "{stat} m={m} low {:.5e} vs {lo:.4e}",
                r.dev_low[k]
            );
            assert!(
                rel(r.dev_high[k], hi) < 5e-4,
                "{stat} m={m} high {:.5e} vs {hi:.4e}",
                r.dev_high[k]
            );
        }
        // AllanTools 2024.6: ci.edf_greenhall(0, 2, m, 1001, overlapping, False) and
        // ci.confidence_interval(dev, edf) (ci = erf(1/sqrt 2)).
        assert!(rel(oa.edf[0], 782.0302990727438) < 1e-12);
        assert!(rel(oa.dev_low[0], 0.2851144907726304) < 1e-9);
        assert!(rel(oa.dev_high[0], 0.29991034449598813) < 1e-9);
        assert!(rel(ad.edf[7], 4.235294117647059) < 1e-12);
        assert!(rel(ad.dev_low[7], 0.026480904887977098) < 1e-9);
        assert!(rel(ad.dev_high[7], 0.05573712775404141) < 1e-9);
        // ADEV m=128 lower bound matches Stable32 to all its digits.
        check_published(ad.dev_low[7], "2.6481e-02", 0.5, "ADEV m=128 min sigma");
        // The public helper agrees with the per-point values.
        let (lo, hi) = confidence_interval(oa.devs[0], oa.edf[0], ONE_SIGMA_CI).unwrap();
        assert_eq!((lo, hi), (oa.dev_low[0], oa.dev_high[0]));
    }

    // ---------------------------------------------------------------- tau generators

    /// Averaging factors AllanTools 2024.6 returns (`allantools.<stat>(x, rate=2.0,
    /// data_type="phase", taus=kind)`, m = 2·tau) on N phase points: octave, decade, and
    /// the largest m of "all" (which is always 1, 2, …, max).
    /// (N, statistic, octave m, decade m, largest m of "all").
    type TauRow = (usize, Statistic, &'static [usize], &'static [usize], usize);

    #[rustfmt::skip]
    const ALLANTOOLS_TAUS: [TauRow; 30] = [
        (5, Statistic::Adev, &[1], &[1], 1),
        (5, Statistic::Oadev, &[1], &[1], 1),
        (5, Statistic::Mdev, &[1], &[1], 1),
        (5, Statistic::Tdev, &[1], &[1], 1),
        (5, Statistic::Hdev, &[1], &[1], 1),
        (5, Statistic::Ohdev, &[1], &[1], 1),
        (10, Statistic::Adev, &[1, 2], &[1, 2], 3),
        (10, Statistic::Oadev, &[1, 2, 4], &[1, 2, 4], 4),
        (10, Statistic::Mdev, &[1, 2], &[1, 2], 3),
        (10, Statistic::Tdev, &[1, 2], &[1, 2], 3),
        (10, Statistic::Hdev, &[1, 2], &[1, 2], 2),
        (10, Statistic::Ohdev, &[1, 2], &[1, 2], 2),
        (37, Statistic::Adev, &[1, 2, 4, 8], &[1, 2, 4, 10], 12),
        (37, Statistic::Oadev, &[1, 2, 4, 8, 16], &[1, 2, 4, 10], 17),
        (37, Statistic::Mdev, &[1, 2, 4, 8], &[1, 2, 4, 10], 12),
        (37, Statistic::Tdev, &[1, 2, 4, 8], &[1, 2, 4, 10], 12),
        (37, Statistic::Hdev, &[1, 2, 4, 8], &[1, 2, 4], 9),
        (37, Statistic::Ohdev, &[1, 2, 4, 8], &[1, 2, 4, 10], 11),
        (100, Statistic::Adev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20], 33),
        (100, Statistic::Oadev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20, 40], 49),
        (100, Statistic::Mdev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20], 33),
        (100, Statistic::Tdev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20], 33),
        (100, Statistic::Hdev, &[1, 2, 4, 8, 16], &[1, 2, 4, 10, 20], 24),
        (100, Statistic::Ohdev, &[1, 2, 4, 8, 16, 32], &[1, 2, 4, 10, 20], 32),
        (1001, Statistic::Adev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200], 333),
        (1001, Statistic::Oadev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200, 400], 499),
        (1001, Statistic::Mdev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200], 333),
        (1001, Statistic::Tdev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200], 333),
        (1001, Statistic::Hdev, &[1, 2, 4, 8, 16, 32, 64, 128], &[1, 2, 4, 10, 20, 40, 100, 200], 250),
        (1001, Statistic::Ohdev, &[1, 2, 4, 8, 16, 32, 64, 128, 256], &[1, 2, 4, 10, 20, 40, 100, 200], 333),
    ];

    #[test]
    fn owned_and_borrowed_data_give_the_same_result() {
        let y: Vec<f64> = (0..5001)
            .map(|i| ((i * 7919) % 1009) as f64 - 500.0)
            .collect();
        for stat in Statistic::ALL {
            let borrowed = deviation(stat, &y, 3.0, DataType::Rate, &Taus::Octave).unwrap();
            let owned = deviation(stat, y.clone(), 3.0, DataType::Rate, &Taus::Octave).unwrap();
            assert_eq!(owned, borrowed, "{stat}");
            let fast = deviations(stat, y.clone(), 3.0, DataType::Rate, &Taus::Octave).unwrap();
            assert_eq!(fast.devs, borrowed.devs, "{stat}");
        }
    }

    #[test]
    fn log10_taus_match_allantools() {
        // allantools 2024.6 `tau_generator(..., taus="log10")` on 1001 phase points, rate
        // 2 Hz, after its removal of the taus with fewer than two terms.
        let x: Vec<f64> = (0..1001).map(|i| ((i * 7919) % 1009) as f64).collect();
        let ms = |stat| -> Vec<usize> {
            let r = deviation(stat, &x, 2.0, DataType::Phase, &Taus::Log10).unwrap();
            r.taus.iter().map(|t| (t * 2.0) as usize).collect()
        };
        let want = [
            1, 2, 3, 4, 5, 7, 9, 11, 14, 17, 22, 28, 36, 45, 57, 73, 92, 117, 149, 189, 240, 304,
            386, 490,
        ];
        assert_eq!(ms(Statistic::Oadev), want);
        assert_eq!(ms(Statistic::Adev), want[..22]);
        assert_eq!(ms(Statistic::Hdev), want[..21]);
    }

    #[test]
    fn tau_generators_match_allantools() {
        let rate = 2.0;
        for (n, stat, octave, decade, all_max) in ALLANTOOLS_TAUS {
            let x: Vec<f64> = (0..n).map(|i| ((i * 7919) % 1009) as f64).collect();
            let ms = |taus: &Taus| -> Vec<usize> {
                let r = deviation(stat, &x, rate, DataType::Phase, taus).unwrap();
                assert!(r.ns.iter().all(|&k| k >= 2));
                r.taus.iter().map(|t| (t * rate) as usize).collect()
            };
            assert_eq!(ms(&Taus::Octave), octave, "{n} {stat} octave");
            assert_eq!(ms(&Taus::Decade), decade, "{n} {stat} decade");
            assert_eq!(
                ms(&Taus::All),
                (1..=all_max).collect::<Vec<_>>(),
                "{n} {stat} all"
            );
            // The reported taus are m / rate.
            let r = deviation(stat, &x, rate, DataType::Phase, &Taus::Octave).unwrap();
            assert_eq!(r.taus[0], 0.5);
            // The longest "all" tau is accepted in a list, one sample more is too long.
            let max_tau = all_max as f64 / rate;
            assert!(deviation(stat, &x, rate, DataType::Phase, &list(&[max_tau])).is_ok());
            let e =
                deviation(stat, &x, rate, DataType::Phase, &list(&[max_tau + 0.5])).unwrap_err();
            assert_eq!(
                e,
                NoiseError::TauTooLong {
                    tau: max_tau + 0.5,
                    m: all_max + 1,
                    len: n,
                    max_tau
                }
            );
        }
    }

    #[test]
    fn n_terms_and_max_m_agree() {
        for stat in Statistic::ALL {
            for n in 0..300 {
                let max_m = stat.max_m(n);
                for m in 1..n + 2 {
                    assert_eq!(stat.n_terms(n, m) >= 2, m <= max_m, "{stat} N={n} m={m}");
                }
            }
        }
    }

    #[test]
    fn list_taus_round_like_numpy_sort_and_deduplicate() {
        let y = nbs14_1000();
        // round half to even: 2.5 -> 2, 3.5 -> 4; 0.9, 1.2 -> 1.
        let r = oadev(
            &y,
            1.0,
            DataType::Rate,
            &list(&[3.5, 1.2, 2.5, 0.9, 1.0, 4.0]),
        )
        .unwrap();
        assert_eq!(r.taus, vec![1.0, 2.0, 4.0]);
        // rate scales: tau = 0.25 s at 4 Hz is m = 1.
        let r = oadev(&y, 4.0, DataType::Rate, &list(&[0.25, 0.5])).unwrap();
        assert_eq!(r.taus, vec![0.25, 0.5]);
        assert_eq!(r.ns, vec![999, 997]);
    }

    // ---------------------------------------------------------------- EDF and noise ID

    /// AllanTools 2024.6 `ci.edf_greenhall(alpha, d, m, N, overlapping, modified)`, with
    /// the case it reports (verbose=True): every branch of Greenhall's algorithm.
    #[rustfmt::skip]
    const ALLANTOOLS_EDF: [(i32, u32, usize, usize, bool, bool, f64); 31] = [
        (0, 2, 1, 1001, true, false, 782.0302990727438), // case 2.1a
        (0, 2, 128, 1001, false, false, 4.235294117647059), // case 2.1b
        (-2, 2, 1, 50, true, true, 36.79992959915519), // case 1.1
        (2, 2, 64, 250, true, true, 2.7076322459528237), // case 1.1
        (-1, 3, 40, 250, true, true, 2.7624816250916995), // case 1.1
        (0, 2, 34, 1001, true, true, 26.20671572650128), // case 1.2
        (-4, 3, 33, 5000, true, true, 99.40794035815672), // case 1.2
        (2, 1, 1000, 100000, true, true, 147.75534611439883), // case 1.2
        (0, 2, 200, 1001, true, true, 2.7468011587168784), // case 1.3
        (-4, 3, 34, 250, true, true, 2.6384431701639546), // case 1.3
        (0, 2, 1, 1001, false, false, 782.0302990727438), // case 2.1a
        (0, 2, 33, 100000, true, false, 4411.548860384212), // case 2.1a
        (-1, 3, 16, 100000, true, false, 6236.191848024566), // case 2.1a
        (0, 2, 40, 101, true, false, 1.7261751862316983), // case 2.1b
        (0, 3, 33, 250, false, false, 2.8662420382165608), // case 2.1b
        (-2, 2, 34, 1001, true, false, 25.752108637700672), // case 2.2
        (0, 3, 1000, 100000, true, false, 125.54633061527056), // case 2.2
        (-3, 3, 33, 250, true, false, 4.908843755341902), // case 2.2
        (0, 2, 64, 250, true, false, 3.874569471509157), // case 2.3
        (-4, 3, 200, 1001, true, false, 1.9368495998066366), // case 2.3
        (1, 2, 1, 101, false, false, 63.18407149965469), // case 3.1
        (1, 3, 64, 250, true, false, 10.049550269681617), // case 3.1
        (1, 1, 64, 1001, true, false, 97.5741239508825), // case 3.2
        (1, 2, 34, 250, true, false, 24.84794973729164), // case 3.2
        (1, 2, 64, 250, true, false, 14.276338586822888), // case 3.3
        (1, 3, 200, 1001, true, false, 20.45274424046735), // case 3.3
        (2, 2, 1, 101, false, false, 51.180156657963444), // case 4.2
        (2, 2, 1000, 100000, true, false, 50665.88511137163), // case 4.2
        (2, 3, 1, 50, false, false, 20.631362659942095), // case 4.2
        (0, 2, 256, 1001, true, false, 3.879630664270347), // case 2.3
        (1, 2, 128, 1001, false, false, 3.482671192300299), // case 3.1
    ];

    #[test]
    fn edf_greenhall_matches_allantools_in_every_case() {
        for (alpha, d, m, n, overlapping, modified, want) in ALLANTOOLS_EDF {
            let got = edf_greenhall(alpha, d, m, overlapping, modified, n);
            assert!(
                rel(got, want) < 1e-9,
                "alpha={alpha} d={d} m={m} N={n}: {got} vs {want}"
            );
        }
    }

    /// Case 4 with ⌈r⌉ ≤ d (AllanTools: NotImplementedError), checked by hand, and its
    /// continuity with the ⌈r⌉ > d formula at r = d, where the extra term vanishes.
    #[test]
    fn edf_greenhall_case_4_short() {
        // d = 2, m = 10, overlapping: L = 21, M = N − 20, r = M/10.
        // N = 35: M = 15, r = 1.5, K = 2: 1/edf = (1 + 2 (1 − 1/1.5) 4² / 6²) / 15.
        assert!(rel(edf_greenhall(2, 2, 10, true, false, 35), 81.0 / 7.0) < 1e-14);
        // N = 30: M = 10, r = 1, K = 1: edf = M.
        assert!(rel(edf_greenhall(2, 2, 10, true, false, 30), 10.0) < 1e-14);
        // N = 40: M = 20, r = 2 = d: equals (a0 − a1/r)/M with a0 = 35/18, a1 = 1.
        let table = 1.0 / ((35.0 / 18.0 - 1.0 / 2.0) / 20.0);
        assert!(rel(edf_greenhall(2, 2, 10, true, false, 40), table) < 1e-14);
    }

    #[test]
    fn edf_greenhall_invalid_arguments_give_nan() {
        assert!(edf_greenhall(-3, 2, 1, true, false, 1000).is_nan()); // alpha + 2d = 1
        assert!(edf_greenhall(3, 2, 1, true, false, 1000).is_nan());
        assert!(edf_greenhall(0, 0, 1, true, false, 1000).is_nan());
        assert!(edf_greenhall(0, 4, 1, true, false, 1000).is_nan());
        assert!(edf_greenhall(0, 2, 0, true, false, 1000).is_nan());
        assert!(edf_greenhall(0, 2, 40, true, false, 50).is_nan()); // M < 1
        assert!(edf_greenhall(0, 2, usize::MAX, false, false, usize::MAX).is_nan());
        assert!(edf_greenhall(0, 2, 1, false, false, usize::MAX).is_finite());
    }

    /// AllanTools 2024.6 `ci.autocorr_noise_id(x, af, data_type, dmin=0, dmax)` on series
    /// built from the NBS14 1000-point data y: "wpm" = y, "wfm" = cumsum(y − 0.5),
    /// "rwfm" = cumsum(cumsum(y − 0.5)); rows are (series, data type, dmax, af, alpha_int,
    /// d, alpha, rho).
    /// (series, data type, dmax, af, alpha, d, alpha estimate, rho).
    type NoiseIdRow = (&'static str, DataType, u32, usize, i32, u32, f64, f64);

    #[rustfmt::skip]
    const ALLANTOOLS_NOISE_ID: [NoiseIdRow; 72] = [
        ("wpm", DataType::Phase, 2, 1, 2, 0, 2.055974805742119, -0.027987402871059705),
        ("wpm", DataType::Phase, 2, 2, 2, 0, 1.9893144085183945, 0.005342795740802787),
        ("wpm", DataType::Phase, 2, 4, 2, 0, 1.7528875875077206, 0.12355620624613967),
        ("wpm", DataType::Phase, 2, 8, 2, 0, 1.763806561818435, 0.1180967190907825),
        ("wpm", DataType::Phase, 2, 16, 2, 0, 2.0532885438457367, -0.02664427192286837),
        ("wpm", DataType::Phase, 2, 32, 2, 0, 1.84511265296844, 0.07744367351577998),
        ("wpm", DataType::Phase, 3, 1, 2, 0, 2.055974805742119, -0.027987402871059705),
        ("wpm", DataType::Phase, 3, 2, 2, 0, 1.9893144085183945, 0.005342795740802787),
        ("wpm", DataType::Phase, 3, 4, 2, 0, 1.7528875875077206, 0.12355620624613967),
        ("wpm", DataType::Phase, 3, 8, 2, 0, 1.763806561818435, 0.1180967190907825),
        ("wpm", DataType::Phase, 3, 16, 2, 0, 2.0532885438457367, -0.02664427192286837),
        ("wpm", DataType::Phase, 3, 32, 2, 0, 1.84511265296844, 0.07744367351577998),
        ("wpm", DataType::Rate, 2, 1, 0, 0, 0.05485581578247463, -0.027427907891237314),
        ("wpm", DataType::Rate, 2, 2, 0, 0, 0.05852211236692698, -0.02926105618346349),
        ("wpm", DataType::Rate, 2, 4, 0, 0, 0.10668100217654215, -0.053340501088271076),
        ("wpm", DataType::Rate, 2, 8, 0, 0, 0.3982492729374712, -0.1991246364687356),
        ("wpm", DataType::Rate, 2, 16, 0, 0, -0.30399204872661506, 0.15199602436330753),
        ("wpm", DataType::Rate, 2, 32, 0, 0, 0.1100194933332117, -0.05500974666660585),
        ("wpm", DataType::Rate, 3, 1, 0, 0, 0.05485581578247463, -0.027427907891237314),
        ("wpm", DataType::Rate, 3, 2, 0, 0, 0.05852211236692698, -0.02926105618346349),
        ("wpm", DataType::Rate, 3, 4, 0, 0, 0.10668100217654215, -0.053340501088271076),
        ("wpm", DataType::Rate, 3, 8, 0, 0, 0.3982492729374712, -0.1991246364687356),
        ("wpm", DataType::Rate, 3, 16, 0, 0, -0.30399204872661506, 0.15199602436330753),
        ("wpm", DataType::Rate, 3, 32, 0, 0, 0.1100194933332117, -0.05500974666660585),
        ("wfm", DataType::Phase, 2, 1, 0, 1, 0.05418100212428967, -0.027090501062144817),
        ("wfm", DataType::Phase, 2, 2, 0, 1, -0.06870858080718101, 0.03435429040359055),
        ("wfm", DataType::Phase, 2, 4, 0, 1, 0.12587121892499087, -0.0629356094624954),
        ("wfm", DataType::Phase, 2, 8, 0, 1, 0.23196284771712294, -0.1159814238585615),
        ("wfm", DataType::Phase, 2, 16, 0, 1, -0.1886854169887595, 0.09434270849437983),
        ("wfm", DataType::Phase, 2, 32, 0, 1, -7.562529339200097e-05, 3.781264669591171e-05),
        ("wfm", DataType::Phase, 3, 1, 0, 1, 0.05418100212428967, -0.027090501062144817),
        ("wfm", DataType::Phase, 3, 2, 0, 1, -0.06870858080718101, 0.03435429040359055),
        ("wfm", DataType::Phase, 3, 4, 0, 1, 0.12587121892499087, -0.0629356094624954),
        ("wfm", DataType::Phase, 3, 8, 0, 1, 0.23196284771712294, -0.1159814238585615),
        ("wfm", DataType::Phase, 3, 16, 0, 1, -0.1886854169887595, 0.09434270849437983),
        ("wfm", DataType::Phase, 3, 32, 0, 1, -7.562529339200097e-05, 3.781264669591171e-05),
        ("wfm", DataType::Rate, 2, 1, -2, 1, -1.9458789265500946, -0.02706053672495268),
        ("wfm", DataType::Rate, 2, 2, -2, 1, -2.283379888920239, 0.1416899444601194),
        ("wfm", DataType::Rate, 2, 4, -2, 1, -2.3574296049707932, 0.17871480248539673),
        ("wfm", DataType::Rate, 2, 8, -2, 1, -2.3015769802747412, 0.1507884901373706),
        ("wfm", DataType::Rate, 2, 16, -4, 2, -3.695307571704485, -0.15234621414775737),
        ("wfm", DataType::Rate, 2, 32, -2, 1, -2.4087288326184773, 0.20436441630923857),
        ("wfm", DataType::Rate, 3, 1, -2, 1, -1.9458789265500946, -0.02706053672495268),
        ("wfm", DataType::Rate, 3, 2, -2, 1, -2.283379888920239, 0.1416899444601194),
        ("wfm", DataType::Rate, 3, 4, -2, 1, -2.3574296049707932, 0.17871480248539673),
        ("wfm", DataType::Rate, 3, 8, -2, 1, -2.3015769802747412, 0.1507884901373706),
        ("wfm", DataType::Rate, 3, 16, -4, 2, -3.695307571704485, -0.15234621414775737),
        ("wfm", DataType::Rate, 3, 32, -2, 1, -2.4087288326184773, 0.20436441630923857),
        ("rwfm", DataType::Phase, 2, 1, -2, 2, -1.946386742113575, -0.026806628943212462),
        ("rwfm", DataType::Phase, 2, 2, -2, 2, -2.311675671600484, 0.15583783580024196),
        ("rwfm", DataType::Phase, 2, 4, -2, 2, -2.3117966333821354, 0.15589831669106782),
        ("rwfm", DataType::Phase, 2, 8, -2, 2, -2.1868918587353274, 0.09344592936766362),
        ("rwfm", DataType::Phase, 2, 16, -3, 2, -2.613866107372349, 0.3069330536861745),
        ("rwfm", DataType::Phase, 2, 32, -2, 2, -2.396983472841586, 0.19849173642079287),
        ("rwfm", DataType::Phase, 3, 1, -2, 2, -1.946386742113575, -0.026806628943212462),
        ("rwfm", DataType::Phase, 3, 2, -2, 2, -2.311675671600484, 0.15583783580024196),
        ("rwfm", DataType::Phase, 3, 4, -2, 2, -2.3117966333821354, 0.15589831669106782),
        ("rwfm", DataType::Phase, 3, 8, -2, 2, -2.1868918587353274, 0.09344592936766362),
        ("rwfm", DataType::Phase, 3, 16, -4, 3, -3.734139123698628, -0.13293043815068578),
        ("rwfm", DataType::Phase, 3, 32, -2, 2, -2.396983472841586, 0.19849173642079287),
        ("rwfm", DataType::Rate, 2, 1, -4, 2, -3.94638674211365, -0.02680662894317507),
        ("rwfm", DataType::Rate, 2, 2, -4, 2, -4.487245548225189, 0.24362277411259456),
        ("rwfm", DataType::Rate, 2, 4, -4, 2, -4.451222201307483, 0.22561110065374174),
        ("rwfm", DataType::Rate, 2, 8, -4, 2, -4.484699942330744, 0.24234997116537205),
        ("rwfm", DataType::Rate, 2, 16, -5, 2, -4.630294922561185, 0.31514746128059234),
        ("rwfm", DataType::Rate, 2, 32, -5, 2, -4.556600395332277, 0.2783001976661385),
        ("rwfm", DataType::Rate, 3, 1, -4, 2, -3.94638674211365, -0.02680662894317507),
        ("rwfm", DataType::Rate, 3, 2, -4, 2, -4.487245548225189, 0.24362277411259456),
        ("rwfm", DataType::Rate, 3, 4, -4, 2, -4.451222201307483, 0.22561110065374174),
        ("rwfm", DataType::Rate, 3, 8, -4, 2, -4.484699942330744, 0.24234997116537205),
        ("rwfm", DataType::Rate, 3, 16, -6, 3, -5.956683077840006, -0.02165846107999678),
        ("rwfm", DataType::Rate, 3, 32, -6, 3, -5.742552980807212, -0.12872350959639403),
    ];

    #[test]
    fn noise_id_matches_allantools() {
        let y = nbs14_1000();
        let cumsum = |v: &[f64], offset: f64| -> Vec<f64> {
            let mut s = 0.0;
            v.iter()
                .map(|&a| {
                    s += a - offset;
                    s
                })
                .collect()
        };
        let wfm = cumsum(&y, 0.5);
        let rwfm = cumsum(&wfm, 0.0);
        for (name, data_type, dmax, af, alpha, d, alpha_estimate, rho) in ALLANTOOLS_NOISE_ID {
            let x = match name {
                "wpm" => &y,
                "wfm" => &wfm,
                _ => &rwfm,
            };
            let id = noise_id_lag1(x, af, data_type, 0, dmax).unwrap();
            let what = format!("{name} {data_type:?} dmax={dmax} af={af}");
            assert_eq!((id.alpha, id.d), (alpha, d), "{what}");
            assert!(
                (id.rho - rho).abs() < 1e-9,
                "{what}: rho {} vs {rho}",
                id.rho
            );
            assert!((id.alpha_estimate - alpha_estimate).abs() < 2e-9, "{what}");
        }
    }

    #[test]
    fn noise_id_errors() {
        let y = nbs14_1000();
        let e = noise_id_lag1(&y, 0, DataType::Phase, 0, 2).unwrap_err();
        assert!(matches!(e, NoiseError::InvalidParameter { name: "af", .. }));
        let e = noise_id_lag1(&y, 1, DataType::Phase, 3, 2).unwrap_err();
        assert!(matches!(
            e,
            NoiseError::InvalidParameter { name: "dmin", .. }
        ));
        // 1000 points decimated by 34 leave 30, by 35 only 29.
        assert!(noise_id_lag1(&y, 34, DataType::Phase, 0, 2).is_ok());
        let e = noise_id_lag1(&y, 35, DataType::Phase, 0, 2).unwrap_err();
        assert!(
            matches!(
                e,
                NoiseError::TooShort {
                    name: "data",
                    len: 1000,
                    ..
                }
            ),
            "{e}"
        );
        assert!(noise_id_lag1(&y, 33, DataType::Rate, 0, 2).is_ok());
        assert!(noise_id_lag1(&y, 34, DataType::Rate, 0, 2).is_err());
        let e = noise_id_lag1(&[1.0, f64::NAN], 1, DataType::Phase, 0, 2).unwrap_err();
        assert!(matches!(
            e,
            NoiseError::NonFinite {
                name: "data",
                index: 1,
                ..
            }
        ));
        // A constant has nothing left after detrending.
        let e = noise_id_lag1(&[2.5; 100], 1, DataType::Phase, 0, 2).unwrap_err();
        assert!(
            matches!(e, NoiseError::InvalidParameter { name: "data", .. }),
            "{e}"
        );
        // Constant data in deviation(): zero deviations, alpha falls back to 0.
        let c = vec![1.5; 200];
        let r = oadev(&c, 1.0, DataType::Rate, &Taus::Octave).unwrap();
        assert!(r.devs.iter().all(|&v| v == 0.0));
        assert!(r.alpha.iter().all(|&a| a == 0));
        assert!(r.dev_low.iter().chain(&r.dev_high).all(|&v| v == 0.0));
    }

    #[test]
    fn confidence_interval_validates() {
        assert!(matches!(
            confidence_interval(1.0, 0.0, 0.5).unwrap_err(),
            NoiseError::InvalidParameter { name: "edf", .. }
        ));
        assert!(matches!(
            confidence_interval(-1.0, 10.0, 0.5).unwrap_err(),
            NoiseError::InvalidParameter { name: "dev", .. }
        ));
        for ci in [0.0, 1.0, f64::NAN, 1.5] {
            assert!(matches!(
                confidence_interval(1.0, 10.0, ci).unwrap_err(),
                NoiseError::InvalidParameter { name: "ci", .. }
            ));
        }
        // Large edf switches to Wilson–Hilferty: continuous across the switch.
        let (a, b) = confidence_interval(1.0, 1e6, ONE_SIGMA_CI).unwrap();
        let (c, d) = confidence_interval(1.0, 1e6 * (1.0 + 1e-12), ONE_SIGMA_CI).unwrap();
        assert!(rel(a, c) < 1e-9 && rel(b, d) < 1e-9);
        // Half-width ≈ 1/sqrt(2 edf) for large edf.
        assert!(rel((d - c) / 2.0, 1.0 / (2e6f64).sqrt()) < 1e-3);
        // Huge edf does not hang.
        let (e, f) = confidence_interval(1.0, 1e300, ONE_SIGMA_CI).unwrap();
        assert!(e <= 1.0 && f >= 1.0);
    }

    // ---------------------------------------------------------------- parallelism

    #[test]
    fn parallel_is_bit_identical_to_sequential() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        let y: Vec<f64> = (0..3000)
            .map(|_| rng.sample::<f64, _>(StandardNormal))
            .collect();
        let run = |threads: usize| -> Vec<AllanDeviation> {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                Statistic::ALL
                    .iter()
                    .map(|&s| deviation(s, &y, 10.0, DataType::Rate, &Taus::All).unwrap())
                    .collect()
            })
        };
        let (one, four) = (run(1), run(4));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (a, b) in one.iter().zip(&four) {
            assert!(a.taus.len() > 700);
            assert_eq!(bits(&a.taus), bits(&b.taus));
            assert_eq!(bits(&a.devs), bits(&b.devs));
            assert_eq!(bits(&a.errs), bits(&b.errs));
            assert_eq!(bits(&a.edf), bits(&b.edf));
            assert_eq!(bits(&a.dev_low), bits(&b.dev_low));
            assert_eq!(bits(&a.dev_high), bits(&b.dev_high));
            assert_eq!(a.ns, b.ns);
            assert_eq!(a.alpha, b.alpha);
        }
    }

    // ---------------------------------------------------------------- bad input

    #[test]
    fn bad_input_is_an_error_naming_the_parameter() {
        let y = nbs14_1000();
        let t = &Taus::Octave;
        for stat in Statistic::ALL {
            for data_type in [DataType::Rate, DataType::Phase] {
                let e = deviation(stat, &[], 1.0, data_type, t).unwrap_err();
                assert!(
                    matches!(
                        e,
                        NoiseError::TooShort {
                            name: "data",
                            len: 0,
                            ..
                        }
                    ),
                    "{e}"
                );
                let mut bad = y.clone();
                bad[17] = f64::NAN;
                let e = deviation(stat, &bad, 1.0, data_type, t).unwrap_err();
                assert!(
                    matches!(
                        e,
                        NoiseError::NonFinite {
                            name: "data",
                            index: 17,
                            ..
                        }
                    ),
                    "{e}"
                );
                bad[17] = f64::NEG_INFINITY;
                assert!(deviation(stat, &bad, 1.0, data_type, t).is_err());
                for rate in [0.0, -1.0, f64::NAN, f64::INFINITY] {
                    let e = deviation(stat, &y, rate, data_type, t).unwrap_err();
                    assert!(
                        matches!(e, NoiseError::InvalidParameter { name: "rate", .. }),
                        "{e}"
                    );
                }
                for tau in [0.0, -1.0, f64::NAN, f64::INFINITY, 0.4] {
                    let e = deviation(stat, &y, 1.0, data_type, &list(&[1.0, tau])).unwrap_err();
                    assert!(
                        matches!(e, NoiseError::InvalidParameter { name: "taus", .. }),
                        "{e}"
                    );
                }
                let e = deviation(stat, &y, 1.0, data_type, &list(&[])).unwrap_err();
                assert!(
                    matches!(
                        e,
                        NoiseError::TooShort {
                            name: "taus",
                            len: 0,
                            ..
                        }
                    ),
                    "{e}"
                );
                let e = deviation(stat, &y, 1.0, data_type, &list(&[1.0, 1e6])).unwrap_err();
                assert!(
                    matches!(
                        e,
                        NoiseError::TauTooLong {
                            m: 1_000_000,
                            len: 1000,
                            ..
                        }
                    ),
                    "{e}"
                );
                let e = deviation(stat, &y, 1.0, data_type, &list(&[1e300])).unwrap_err();
                assert!(matches!(e, NoiseError::TauTooLong { .. }), "{e}");
            }
        }
        // The exact limits of the example in the docs.
        let e = oadev(&y, 1.0, DataType::Rate, &list(&[500.0])).unwrap_err();
        assert_eq!(
            e.to_string(),
            "taus: tau = 500 s (m = 500) is too long for 1000 data points; the longest allowed is 499 s"
        );
        // Minimum lengths: 3 rate samples (4 phase points), 4 (5) for Hadamard.
        assert!(adev(&[1.0, 2.0, 4.0], 1.0, DataType::Rate, t).is_ok());
        assert!(adev(&[1.0, 2.0], 1.0, DataType::Rate, t).is_err());
        assert!(oadev(&[1.0, 2.0, 4.0, 3.0], 1.0, DataType::Phase, t).is_ok());
        assert!(mdev(&[1.0, 2.0, 4.0], 1.0, DataType::Phase, t).is_err());
        assert!(hdev(&[1.0, 2.0, 4.0, 3.0], 1.0, DataType::Rate, t).is_ok());
        let e = ohdev(&[1.0, 2.0, 4.0, 3.0], 1.0, DataType::Phase, t).unwrap_err();
        assert_eq!(
            e.to_string(),
            "data has 4 points: at least 5 phase points needed for ohdev"
        );
    }

    proptest! {
        #[test]
        fn nothing_panics(
            len in 0usize..50,
            seed in any::<u64>(),
            rate in prop_oneof![any::<f64>(), 1e-3f64..1e3],
            taus in prop::collection::vec(prop_oneof![any::<f64>(), 0.0f64..60.0], 0..5),
            kind in 0u8..5,
            scale in prop_oneof![Just(1.0), Just(1e300), Just(1e-300), Just(0.0)],
            nan_at in prop::option::of(0usize..50),
            af in 0usize..60,
            dmax in 0u32..6,
        ) {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut data: Vec<f64> =
                (0..len).map(|_| scale * rng.sample::<f64, _>(StandardNormal)).collect();
            if let Some(i) = nan_at.filter(|&i| i < len) {
                data[i] = f64::NAN;
            }
            let taus = match kind {
                0 => Taus::Octave,
                1 => Taus::Decade,
                2 => Taus::All,
                3 => Taus::Log10,
                _ => Taus::List(taus),
            };
            for stat in Statistic::ALL {
                for data_type in [DataType::Rate, DataType::Phase] {
                    if let Ok(r) = deviation(stat, &data, rate, data_type, &taus) {
                        let k = r.taus.len();
                        prop_assert!(k >= 1);
                        for v in [&r.devs, &r.errs, &r.edf, &r.dev_low, &r.dev_high] {
                            prop_assert_eq!(v.len(), k);
                        }
                        prop_assert!(r.ns.iter().all(|&n| n >= 2));
                    }
                }
            }
            let _ = noise_id_lag1(&data, af, DataType::Phase, 0, dmax);
            let _ = noise_id_lag1(&data, af, DataType::Rate, dmax / 2, dmax);
            let _ = edf_greenhall(dmax as i32 - 4, dmax, af, af % 2 == 0, af % 3 == 0, len * 100);
            let _ = confidence_interval(rate, rate, rate);
        }
    }

    // ---------------------------------------------------------------- statistics

    /// OADEV of white rate noise with two-sided PSD N² is N/√τ (IEEE Std 952: the angle
    /// random walk; discrete samples of variance N²·fs). Each tau must lie within
    /// 4/√(2·edf) relative (4 σ of a deviation with edf degrees of freedom), and the lag-1
    /// identification must find white rate noise (α = 0) at most taus.
    #[test]
    fn white_rate_noise_follows_n_over_sqrt_tau() {
        let (n_arw, fs, len): (f64, f64, usize) = (0.01, 100.0, 1 << 16);
        let sigma = n_arw * fs.sqrt();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(20240601);
        let y: Vec<f64> = (0..len)
            .map(|_| sigma * rng.sample::<f64, _>(StandardNormal))
            .collect();
        let r = oadev(&y, fs, DataType::Rate, &Taus::Octave).unwrap();
        assert_eq!(r.taus.len(), 15);
        for k in 0..r.taus.len() {
            let want = n_arw / r.taus[k].sqrt();
            let tol = 4.0 / (2.0 * r.edf[k]).sqrt();
            assert!(
                rel(r.devs[k], want) < tol,
                "tau={}: {} vs {want} (tol {tol})",
                r.taus[k],
                r.devs[k]
            );
            assert!(r.dev_low[k] < r.devs[k] && r.devs[k] < r.dev_high[k]);
        }
        let white = r.alpha.iter().filter(|&&a| a == 0).count();
        assert!(white * 5 >= r.alpha.len() * 4, "alphas {:?}", r.alpha);
        // Same curve from the integrated (angle) input.
        let x = frequency_to_phase(&y, fs);
        let p = oadev(&x, fs, DataType::Phase, &Taus::Octave).unwrap();
        assert_eq!(p, r);
    }
}
