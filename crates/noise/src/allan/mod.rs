//! The Allan deviation family — ADEV, OADEV, MDEV, TDEV, HDEV, OHDEV — with equivalent
//! degrees of freedom (Greenhall) and chi-squared confidence intervals.
//!
//! Everything here follows AllanTools (PyPI `allantools` 2024.6, A. Wallin et al.)
//! convention for convention: deviations, taus and `n` agree with it to rounding and with
//! NIST SP 1065's NBS14 values to their digits; intervals with AllanTools, Stable32 ~3e-4.
//!
//! In short: the input is a rate series ([`DataType::Rate`], AllanTools `"freq"`) or its
//! integral, phase ([`DataType::Phase`], `"phase"`), sampled at `rate` Hz; rate input is
//! integrated once per call ([`frequency_to_phase`]) and every statistic is computed from
//! phase, at `τ = m τ₀` for the integer factors `m` that [`Taus`] chooses, keeping only
//! results with `n ≥ 2` terms. Deviations are in the unit of the rate (TDEV: unit·s).
//! `errs` is AllanTools' naive `σ/√n`; `dev_low..dev_high` is the 68.27 %
//! ([`ONE_SIGMA_CI`]; [`AllanDeviation::with_confidence`]) chi-squared interval ([`confidence_interval`], NIST SP 1065
//! eq. 45) with Greenhall's edf ([`edf_greenhall`]) for the noise type identified at each
//! τ by the lag-1 autocorrelation ([`noise_id_lag1`]).
//!
//! The full conventions and references, and where this module deliberately differs from
//! AllanTools (a tau list of which no tau is left, or with a negative or NaN tau, is an
//! error; every point has an edf, `α` is clamped, Greenhall's case 4 is completed,
//! non-finite input is rejected): see docs/allan.md.
//!
//! Modules: `sums` (the O(N) sums), `edf` (Greenhall), `intervals` (chi-squared),
//! `noise_id`, `streaming` ([`StreamingAllan`]: OADEV in one pass, bounded memory) and
//! `total` (TOTDEV, MTOTDEV, TTOTDEV, HTOTDEV, Theo1: [`total_deviations`], no edf).

use crate::error::{NoiseError, Result, at_least, finite_data, positive};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

mod edf;
mod intervals;
mod noise_id;
mod streaming;
mod sums;
mod total;

pub use edf::{edf_greenhall, edf_greenhall_stride};
pub use intervals::{ONE_SIGMA_CI, chi2_quantile, confidence_interval};
pub use noise_id::{NOISE_ID_MIN_POINTS, NOISE_ID_RELIABLE_POINTS, NoiseId, noise_id_lag1};
pub use streaming::StreamingAllan;
pub use total::{TotalStatistic, htotdev, mtotdev, theo1, total_deviations, totdev, ttotdev};

use edf::edf_alpha_range;
use intervals::{check_ci, chi2_interval};
use noise_id::noise_id_core;
use sums::deviation_at;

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
/// numpy); as AllanTools, the `m` that give fewer than two terms (too long) or `m = 0`
/// (shorter than half a sample interval) are dropped, and the rest sorted and
/// de-duplicated. A list of which no tau remains is an error
/// ([`NoiseError::NoTauInRange`]), and so is a negative or NaN tau. The reported
/// taus are always `m/rate`.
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
    /// Two-sided confidence of `dev_low..dev_high`: [`ONE_SIGMA_CI`] (68.27 %) unless
    /// changed by [`AllanDeviation::with_confidence`].
    pub ci: f64,
    /// Lower end of the chi-squared interval at confidence `ci` (NIST SP 1065 eq. 45).
    pub dev_low: Vec<f64>,
    /// Upper end of the chi-squared interval at confidence `ci`.
    pub dev_high: Vec<f64>,
    /// Power-law exponent α of `S_y(f) ∝ f^α` used for `edf` (see docs/allan.md for how
    /// it is identified and when it falls back).
    pub alpha: Vec<i32>,
}

impl AllanDeviation {
    /// The same curve with `dev_low..dev_high` the chi-squared interval at two-sided
    /// confidence `ci` (NIST SP 1065 eq. 45, [`confidence_interval`]; AllanTools'
    /// `confidence_interval(dev, edf, ci)`), from the same `devs` and `edf`.
    ///
    /// `ci` must be in (0, 1) (an error naming `ci` otherwise). AllanTools takes
    /// `ci < 0.5` as `1 − ci`; here `ci` is always the coverage as given.
    pub fn with_confidence(mut self, ci: f64) -> Result<Self> {
        check_ci(ci)?;
        for k in 0..self.devs.len() {
            (self.dev_low[k], self.dev_high[k]) = chi2_interval(self.devs[k], self.edf[k], ci);
        }
        self.ci = ci;
        Ok(self)
    }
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

/// [`frequency_to_phase`] with its input checked, AllanTools' `frequency2phase(freqdata,
/// rate)`: `freqdata` finite (any length), `rate` finite and > 0; errors name them.
/// (AllanTools trims leading and trailing NaNs instead.)
pub fn frequency_to_phase_checked(freqdata: &[f64], rate: f64) -> Result<Vec<f64>> {
    positive("rate", rate)?;
    finite_data("freqdata", freqdata, 0)?;
    Ok(frequency_to_phase(freqdata, rate))
}

/// Differentiates phase into rate, AllanTools' `phase2frequency(phase, rate)`:
/// `y[i] = rate·(x[i+1] − x[i])`, so `N` points give `N − 1` samples (none for `N ≤ 1`).
/// Units: `x` in unit·s, `rate` in Hz, `y` in unit. `phase` must be finite and `rate`
/// finite and > 0 (errors name them).
pub fn phase_to_frequency(phase: &[f64], rate: f64) -> Result<Vec<f64>> {
    positive("rate", rate)?;
    finite_data("phase", phase, 0)?;
    Ok(phase.windows(2).map(|w| rate * (w[1] - w[0])).collect())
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
    validate(stat.name(), stat.min_phase_points(), &data, rate, data_type)?;
    let n_data = data.len();
    let x = to_phase(data, rate, data_type);
    let ms = averaging_factors(x.len(), stat.max_m(x.len()), n_data, rate, taus)?;
    Ok((x, ms))
}

/// Checks `rate` (finite, > 0) and `data` (finite, at least `min_phase_points` phase
/// points or one rate sample fewer); `stat` names the statistic in the error.
fn validate(
    stat: &str,
    min_phase_points: usize,
    data: &[f64],
    rate: f64,
    data_type: DataType,
) -> Result<()> {
    positive("rate", rate)?;
    let (min_points, kind) = match data_type {
        DataType::Phase => (min_phase_points, "phase points"),
        DataType::Rate => (min_phase_points - 1, "rate samples"),
    };
    if data.len() < min_points {
        return Err(NoiseError::TooShort {
            name: "data",
            len: data.len(),
            allowed: format!("at least {min_points} {kind} needed for {stat}"),
        });
    }
    finite_data("data", data, min_points)
}

/// The phase series of validated `data`: borrowed, or integrated from rate (in the
/// buffer of an owned `Vec`).
fn to_phase(data: Cow<'_, [f64]>, rate: f64, data_type: DataType) -> Cow<'_, [f64]> {
    match (data_type, data) {
        (DataType::Phase, data) => data,
        (DataType::Rate, Cow::Borrowed(y)) => frequency_to_phase(y, rate).into(),
        (DataType::Rate, Cow::Owned(y)) => integrate_in_place(y, rate).into(),
    }
}

/// A deviation curve without error bars: AllanTools' `(taus, devs, errs, ns)`, of a
/// [`Statistic`] or (`Deviations<TotalStatistic>`) of a [`TotalStatistic`].
#[derive(Debug, Clone, PartialEq)]
pub struct Deviations<S = Statistic> {
    /// Which statistic.
    pub statistic: S,
    /// Averaging times `m/rate`, s, ascending.
    pub taus: Vec<f64>,
    /// Deviation, unit of the rate (TDEV: unit·s).
    pub devs: Vec<f64>,
    /// AllanTools' simple 1-σ error `dev/√n` (Theo1: `dev/√(N − m)`).
    pub errs: Vec<f64>,
    /// Number of terms of each estimate, as AllanTools reports.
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
/// confidence intervals ([`AllanDeviation::with_confidence`] for another level).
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
/// [`NoiseError::NoTauInRange`] when no listed tau fits the data).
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
        ci: ONE_SIGMA_CI,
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

/// The averaging factors for `taus` (sorted, unique, at most `max_m`, the largest with
/// `n ≥ 2`) on a series of `n_series` points (AllanTools' `len(data)`: phase points,
/// HTOTDEV's rate samples); `n_data` is the input length, for the error.
fn averaging_factors(
    n_series: usize,
    max_m: usize,
    n_data: usize,
    rate: f64,
    taus: &Taus,
) -> Result<Vec<usize>> {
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
            // Every caller validated N ≥ 4 points, so `count` ≥ 6.
            let top = (n_series as f64).log10();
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
        Taus::List(list) => listed_factors(list, rate, max_m, n_data)?,
    };
    Ok(ms)
}

/// The averaging factors of an explicit tau list, as AllanTools' `tau_generator` and
/// `remove_small_ns`: `m = round(tau·rate)` (ties to even, like numpy), the `m` outside
/// `1..=max_m` dropped (+inf too), the rest sorted and de-duplicated. A negative or NaN tau
/// is an error, and so is a list of which no tau remains.
fn listed_factors(list: &[f64], rate: f64, max_m: usize, n_data: usize) -> Result<Vec<usize>> {
    at_least("taus", list.len(), 1)?;
    let mut ms = Vec::with_capacity(list.len());
    for &tau in list {
        if tau.is_nan() || tau < 0.0 {
            return Err(NoiseError::invalid(
                "taus",
                tau,
                "must be >= 0 s and not NaN",
            ));
        }
        // Saturating float-to-int conversion: huge taus and inf become usize::MAX.
        let m = (tau * rate).round_ties_even() as usize;
        if (1..=max_m).contains(&m) {
            ms.push(m);
        }
    }
    if ms.is_empty() {
        let (shortest, longest) = list.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &t| {
            (lo.min(t), hi.max(t))
        });
        return Err(NoiseError::NoTauInRange {
            count: list.len(),
            shortest,
            longest,
            len: n_data,
            min_tau: 0.5 / rate,
            max_tau: max_m as f64 / rate,
        });
    }
    ms.sort_unstable();
    ms.dedup();
    Ok(ms)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
