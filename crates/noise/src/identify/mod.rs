//! From an Allan deviation curve back to a [`NoiseModel`]: the IEEE Std 952 five-term
//! fit and the classic slope read-off.
//!
//! Both work on the Allan variance of a rate signal (ADEV or OADEV, see [`crate::allan`])
//! and use the asymptotic forms of IEEE Std 952-1997 Annex C (Table C.2), with the IEEE
//! coefficients defined on the two-sided PSD (crate docs):
//!
//! `σ²(τ) = 3Q²/τ² + N²/τ + (2 ln 2/π) B² + K²τ/3 + R²τ²/2`
//!
//! (quantization Q, angle/velocity random walk N, bias instability B, rate/acceleration
//! random walk K, rate ramp R). Flicker angle noise and Gauss–Markov terms are not
//! fitted: a Gauss–Markov term shows as a bump that the fit spreads over N, B and K.
//!
//! The coefficients come back in SI, as the fields of [`NoiseModel`], so that the fitted
//! model can be handed to the simulation as is (example at [`Fit`]). [`fit_curve`] fits
//! a curve given as numbers (a datasheet, AllanTools, Stable32). The weighted
//! non-negative least squares behind [`fit`] are in `nnls`.

use crate::allan::{AllanDeviation, DataType, Statistic, StreamingAllan, Taus, oadev};
use crate::error::{NoiseError, Result, finite_data, positive};
use crate::model::NoiseModel;
use std::f64::consts::{LN_2, PI};

mod nnls;

use nnls::weighted_nnls;

/// Number of IEEE terms fitted.
const TERMS: usize = 5;

/// Most least-squares fits in [`fit`]: the first, weighted by the measured values, and up
/// to four re-weighted by the model.
const MAX_FITS: usize = 5;

/// Re-weighting stops when no weight moved by more than this (relative, in σ²).
const REWEIGHT_TOL: f64 = 1e-3;

/// The IEEE Std 952 basis at `tau` (s): `σ²(τ) = Σ_j c_j g_j(τ)` with
/// `c = [Q², N², B², K², R²]`.
fn basis(tau: f64) -> [f64; TERMS] {
    [
        3.0 / (tau * tau),
        1.0 / tau,
        2.0 * LN_2 / PI,
        tau / 3.0,
        tau * tau / 2.0,
    ]
}

/// One identified coefficient with its 1-σ uncertainty, in SI (the unit of the matching
/// [`NoiseModel`] field).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The coefficient (≥ 0; exactly 0 when the fit pinned it at zero).
    pub value: f64,
    /// Its 1-σ uncertainty; for a pinned coefficient a 1-σ upper bound (see [`fit`]).
    pub sigma: f64,
}

/// The result of [`fit`]: the five IEEE Std 952 coefficients and how they were obtained.
///
/// From a rate record to a model that drives the simulation:
///
/// ```
/// use gyroalign_noise::{NoiseModel, batch::{self, Method}, identify, stream::NoiseStream};
/// use rand::SeedableRng;
///
/// // White rate noise N and rate random walk K, crossing at τ = √3 N/K = 5 s.
/// let truth = NoiseModel { random_walk: 1e-4, rate_random_walk: 3.5e-5, ..NoiseModel::none() };
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
/// let rate = batch::model(&truth, 1 << 16, 100.0, Method::Spectral, &mut rng)?;
/// let fit = identify::from_rate_data(&rate, 100.0)?;
/// // Within 5 of the fit's sigmas, doubled for the correlation of neighbouring taus.
/// assert!((fit.n.value - 1e-4).abs() < 10.0 * fit.n.sigma);
/// assert!((fit.k.value - 3.5e-5).abs() < 10.0 * fit.k.sigma);
/// // The fitted model drives the simulation's noise directly.
/// let mut noise = NoiseStream::new(&fit.model, 100.0, &mut rng)?;
/// assert!(noise.next(&mut rng).is_finite());
/// # Ok::<(), gyroalign_noise::NoiseError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The fitted noise, the five IEEE fields set, the others at their defaults.
    pub model: NoiseModel,
    /// Quantization noise Q (unit·s).
    pub q: Estimate,
    /// Angle/velocity random walk N (unit·√s).
    pub n: Estimate,
    /// Bias instability B (unit).
    pub b: Estimate,
    /// Rate/acceleration random walk K (unit/√s).
    pub k: Estimate,
    /// Rate ramp R (unit/s).
    pub r: Estimate,
    /// Number of weighted least-squares fits done (the first plus the re-weightings).
    pub iterations: usize,
    /// Number of taus fitted (every tau of the curve).
    pub taus_used: usize,
    /// Weighted residual sum of squares `Σ (σ̂²ᵢ − σ²(τᵢ))² / var(σ̂²ᵢ)` of the last fit.
    /// About `taus_used −` (number of free coefficients) when the five-term model fits,
    /// somewhat more because neighbouring taus are correlated; much more means a term
    /// the model lacks (e.g. a Gauss–Markov bump).
    pub chi2: f64,
}

/// The classic IEEE Std 952 graphical read-off of an Allan deviation curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readoff {
    /// N = σ(1 s) (unit·√s); `None` when τ = 1 s is outside the curve.
    pub n: Option<f64>,
    /// K = σ(3 s) (unit/√s); `None` when τ = 3 s is outside the curve.
    pub k: Option<f64>,
    /// B = min σ / √(2 ln 2/π) (unit); `None` when the smallest deviation is at the first
    /// or the last tau (the curve has no floor within its range).
    pub b: Option<f64>,
}

/// Checks that `adev` is an Allan deviation curve the IEEE model applies to: ADEV or
/// OADEV, and [`validate_curve`] on its taus, devs and edf (named `adev.*`).
fn validate(adev: &AllanDeviation) -> Result<()> {
    if !matches!(adev.statistic, Statistic::Adev | Statistic::Oadev) {
        return Err(NoiseError::invalid(
            "adev.statistic",
            adev.statistic,
            "must be adev or oadev (the IEEE Std 952 model is that of the Allan variance)",
        ));
    }
    validate_curve(
        ["adev.taus", "adev.devs", "adev.edf"],
        &adev.taus,
        &adev.devs,
        Some(&adev.edf),
    )
}

/// Checks a curve: at least one tau, `taus` finite, > 0 and strictly increasing, `devs`
/// and `weights` (if any) finite and > 0 with one value per tau; errors use `names`.
fn validate_curve(
    names: [&'static str; 3],
    taus: &[f64],
    devs: &[f64],
    weights: Option<&[f64]>,
) -> Result<()> {
    let [taus_name, devs_name, weights_name] = names;
    let len = taus.len();
    let columns = [
        (taus_name, Some(taus)),
        (devs_name, Some(devs)),
        (weights_name, weights),
    ];
    for (name, v) in columns.iter().skip(1) {
        if let Some(v) = v.filter(|v| v.len() != len) {
            return Err(NoiseError::invalid(
                name,
                format!("{} values for {len} taus", v.len()),
                "must have one value per tau",
            ));
        }
    }
    for (name, v) in columns {
        let Some(v) = v else { continue };
        finite_data(name, v, 1)?;
        if let Some(i) = v.iter().position(|&x| x <= 0.0) {
            return Err(NoiseError::invalid(
                name,
                format!("{} at index {i}", v[i]),
                "must be > 0",
            ));
        }
    }
    if let Some(i) = taus.windows(2).position(|w| w[1] <= w[0]) {
        return Err(NoiseError::invalid(
            taus_name,
            format!("{} after {} at index {}", taus[i + 1], taus[i], i + 1),
            "must be strictly increasing",
        ));
    }
    Ok(())
}

/// What is known of the uncertainty of each point of a curve given as numbers
/// ([`fit_curve`]); see docs/allan.md, "identify from any curve".
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Weights<'a> {
    /// Equivalent chi-squared degrees of freedom `ν` of each deviation, as
    /// [`AllanDeviation::edf`]: the weights of [`fit`].
    Edf(&'a [f64]),
    /// 1-σ error `s` of each deviation `σ̂`, taken as `ν = σ̂²/(2 s²)` degrees of freedom:
    /// the delta method on `var(σ̂²) = 2σ⁴/ν` gives `s = σ/√(2ν)`. AllanTools' naive
    /// `errs = σ/√n` thus mean `ν = n/2`.
    Errors(&'a [f64]),
    /// Unknown (a datasheet curve): every point the same relative uncertainty (the same
    /// `ν`), and the sigmas of the estimates scaled to the scatter of the residuals
    /// about the fit, as unweighted least squares do.
    Unknown,
}

/// [`fit`] on a curve given as numbers: the Allan deviation `devs` (unit) of a rate
/// signal at `taus` (s), e.g. read off a datasheet, from AllanTools or from Stable32,
/// weighted as `weights` says.
///
/// With [`Weights::Unknown`], the fit is that of [`fit`] with one `ν` for all points,
/// and each sigma is multiplied by `√(χ²/dof)` of that fit (`dof` = taus − free
/// coefficients; the sigmas are infinite when `dof = 0`; the upper bound of a pinned
/// coefficient by the square root of that); [`Fit::chi2`] is then that of `ν = 1`.
///
/// Errors: as [`fit`], naming `taus`, `devs`, `edf` or `errs`.
pub fn fit_curve(taus: &[f64], devs: &[f64], weights: Weights<'_>) -> Result<Fit> {
    let (name, given) = match weights {
        Weights::Edf(v) => ("edf", Some(v)),
        Weights::Errors(v) => ("errs", Some(v)),
        Weights::Unknown => ("edf", None),
    };
    validate_curve(["taus", "devs", name], taus, devs, given)?;
    let edf: Vec<f64> = match weights {
        Weights::Edf(v) => v.to_vec(),
        // The ratio first: squaring a tiny deviation alone could underflow.
        Weights::Errors(s) => devs
            .iter()
            .zip(s)
            .map(|(d, s)| 0.5 * (d / s).powi(2))
            .collect(),
        Weights::Unknown => vec![1.0; taus.len()],
    };
    if let Some(i) = edf.iter().position(|v| !v.is_finite() || *v <= 0.0) {
        return Err(NoiseError::invalid(
            "errs",
            format!(
                "{} for devs {} at index {i}",
                given.map_or(0.0, |g| g[i]),
                devs[i]
            ),
            "must give a finite devs²/(2 errs²) > 0",
        ));
    }
    let mut f = fit_points(taus, devs, &edf);
    if weights == Weights::Unknown {
        let free = [f.q, f.n, f.b, f.k, f.r]
            .iter()
            .filter(|e| e.value > 0.0)
            .count();
        let dof = taus.len().saturating_sub(free);
        let scale = if dof == 0 {
            f64::INFINITY
        } else {
            (f.chi2 / dof as f64).sqrt()
        };
        // (An infinite bound stays infinite, also when the fit is exact: scale 0.)
        for e in [&mut f.q, &mut f.n, &mut f.b, &mut f.k, &mut f.r] {
            if e.sigma.is_finite() {
                // A pinned coefficient's bound is the square root of a sigma of its square.
                e.sigma *= if e.value > 0.0 { scale } else { scale.sqrt() };
            }
        }
    }
    Ok(f)
}

/// Fits the five IEEE Std 952 terms to an Allan deviation curve (IEEE Std 952-1997
/// Annex C, `σ²(τ)` in the module docs), weighted and non-negative.
///
/// **Weights.** A variance estimate with `ν = edf` equivalent degrees of freedom is
/// `σ² χ²_ν/ν`, of variance `2σ⁴/ν` (NIST SP 1065 §5.3); each `σ̂²(τᵢ)` (= `devs[i]²`)
/// is weighted by `ν_i/(2σ⁴(τᵢ))` with `ν_i = adev.edf[i]`. The first fit uses the
/// measured `σ̂²` for `σ²` in the weights; since low values then get high weights, that
/// fit is biased low, so the fit is repeated with the weights of the previous fit's model
/// `σ²(τ)` (iteratively re-weighted least squares) until no weight changes by more than
/// 0.1 % (at most 5 fits in all).
///
/// **EDF.** `adev.edf` is Greenhall's for the noise type identified at each tau (see
/// [`crate::allan`], whose identification is conservative where it rests on few points).
///
/// **Non-negativity.** The unknowns `c = [Q², N², B², K², R²] ≥ 0` are found by the
/// active-set NNLS algorithm of C. L. Lawson and R. J. Hanson, *Solving Least Squares
/// Problems* (Prentice-Hall 1974), ch. 23, on the weighted design matrix with its columns
/// scaled to unit norm (they span many orders of magnitude), each sub-problem solved by
/// Householder QR.
///
/// **Uncertainties.** For a free coefficient (`c_j > 0`), `σ_{c_j}` is from the inverse
/// of the weighted normal matrix restricted to the free coefficients, and the delta
/// method gives the coefficient's: `σ_Q = σ_{Q²}/(2Q)` (poor when `σ_{Q²}` is not small
/// against `Q²`). A coefficient pinned at zero gets `value = 0` and, as `sigma`, the 1-σ
/// upper bound `√σ_{c_j}`, where `σ_{c_j}` is the standard error `c_j` would have if it
/// were freed alongside the free ones: the optimality (Kuhn–Tucker) conditions put that
/// unconstrained estimate at or below zero, so `c_j < σ_{c_j}` at about 84 % confidence
/// (one-sided); `f64::INFINITY` when the curve has too few taus to free it. These sigmas
/// treat the taus as independent; overlapping-ADEV values at neighbouring taus are
/// correlated (they share data), so the sigmas are **optimistic**: at octave taus the
/// true scatter is up to 2 times larger for N, B and K, about 3 times for Q (tests).
/// For a deterministic rate ramp the weights overstate the scatter, and `r.sigma` is
/// pessimistic instead.
///
/// Errors (no panics): a statistic other than ADEV/OADEV, an empty curve, `devs` or
/// `edf` of another length than `taus`, non-finite or non-positive `taus`, `devs`
/// (e.g. constant data) or `edf`, taus not strictly increasing.
///
/// ```
/// use gyroalign_noise::allan::{oadev, DataType, Taus};
/// use gyroalign_noise::{NoiseModel, batch::{self, Method}, identify::fit};
/// use rand::SeedableRng;
///
/// // White rate noise and bias instability, the floor reached from τ ≈ 5 s on.
/// let truth = NoiseModel { random_walk: 2e-4, bias_instability: 1.35e-4, ..NoiseModel::none() };
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
/// let rate = batch::model(&truth, 1 << 17, 100.0, Method::Spectral, &mut rng)?;
/// let curve = oadev(&rate, 100.0, DataType::Rate, &Taus::Octave)?;
/// let f = fit(&curve)?;
/// // Within 5 of the fit's sigmas, doubled for the correlation of neighbouring taus.
/// assert!((f.n.value - 2e-4).abs() < 10.0 * f.n.sigma);
/// assert!((f.b.value - 1.35e-4).abs() < 10.0 * f.b.sigma);
/// assert_eq!(f.taus_used, curve.taus.len());
/// # Ok::<(), gyroalign_noise::NoiseError>(())
/// ```
pub fn fit(adev: &AllanDeviation) -> Result<Fit> {
    validate(adev)?;
    Ok(fit_points(&adev.taus, &adev.devs, &adev.edf))
}

/// The fit of [`fit`] on validated points.
fn fit_points(taus: &[f64], devs: &[f64], edf: &[f64]) -> Fit {
    let design: Vec<[f64; TERMS]> = taus.iter().map(|&t| basis(t)).collect();
    // Work in units of the largest deviation, so that squaring cannot overflow.
    let unit = devs.iter().cloned().fold(0.0, f64::max);
    let measured: Vec<f64> = devs.iter().map(|d| (d / unit).powi(2)).collect();
    let mut reference = measured.clone();
    let mut iterations = 0;
    loop {
        iterations += 1;
        // Standard deviation of each σ̂², √(2/ν) σ².
        let sd: Vec<f64> = reference
            .iter()
            .zip(edf)
            .map(|(s2, nu)| s2 * (2.0 / nu).sqrt())
            .collect();
        let (c, sigma_c) = weighted_nnls(&design, &measured, &sd);
        let model: Vec<f64> = design
            .iter()
            .map(|g| g.iter().zip(&c).map(|(g, c)| g * c).sum())
            .collect();
        let change = model
            .iter()
            .zip(&reference)
            .map(|(m, r)| (m / r - 1.0).abs())
            .fold(0.0, f64::max);
        if (iterations > 1 && change <= REWEIGHT_TOL) || iterations == MAX_FITS {
            let chi2 = measured
                .iter()
                .zip(&model)
                .zip(&sd)
                .map(|((y, m), s)| ((y - m) / s).powi(2))
                .sum();
            let est: Vec<Estimate> = (0..TERMS)
                .map(|j| {
                    if c[j] > 0.0 {
                        let value = c[j].sqrt();
                        Estimate {
                            value: unit * value,
                            sigma: unit * sigma_c[j] / (2.0 * value),
                        }
                    } else {
                        Estimate {
                            value: 0.0,
                            sigma: unit * sigma_c[j].sqrt(),
                        }
                    }
                })
                .collect();
            let model = NoiseModel {
                quantization: est[0].value,
                random_walk: est[1].value,
                bias_instability: est[2].value,
                rate_random_walk: est[3].value,
                rate_ramp: est[4].value,
                ..NoiseModel::default()
            };
            return Fit {
                model,
                q: est[0],
                n: est[1],
                b: est[2],
                k: est[3],
                r: est[4],
                iterations,
                taus_used: taus.len(),
                chi2,
            };
        }
        reference = model;
    }
}

/// The deviation at `tau` by log-log interpolation between the two taus around it
/// (exact at a tau of the curve); `None` outside the curve.
fn deviation_at(taus: &[f64], devs: &[f64], tau: f64) -> Option<f64> {
    let i = taus.partition_point(|&t| t < tau);
    if i == taus.len() {
        return None;
    }
    if taus[i] == tau {
        return Some(devs[i]);
    }
    if i == 0 {
        return None;
    }
    let (t0, t1) = (taus[i - 1].ln(), taus[i].ln());
    let (d0, d1) = (devs[i - 1].ln(), devs[i].ln());
    Some((d0 + (d1 - d0) * (tau.ln() - t0) / (t1 - t0)).exp())
}

/// The classic graphical read-off of IEEE Std 952-1997 Annex C (§C.1, Fig. C.2):
///
/// * N = σ(τ = 1 s), the value of the slope −1/2 line (`σ² = N²/τ`) at 1 s;
/// * K = σ(τ = 3 s), the value of the slope +1/2 line (`σ² = K²τ/3`) at 3 s;
/// * B = min σ / √(2 ln 2/π) = min σ / 0.6643, from the flat floor `σ² = (2 ln 2/π) B²`.
///
/// σ at 1 s and 3 s is interpolated log-log between the two taus around it (a power
/// law, so exact on a straight stretch of the curve). Each value is right only where its
/// term dominates the curve at that tau: the read-off N is too high when B or K
/// contributes at 1 s, K is too high when N or B contributes at 3 s (on most gyros K
/// must be read on the +1/2 line extended back to 3 s, which [`fit`] does properly), and
/// B is too high by what N and K add at the minimum. Units: those of the curve (N in
/// unit·√s, K in unit/√s, B in unit).
///
/// Errors: as [`fit`].
pub fn slope_readoff(adev: &AllanDeviation) -> Result<Readoff> {
    validate(adev)?;
    Ok(readoff(&adev.taus, &adev.devs))
}

/// [`slope_readoff`] of a curve given as arrays (a datasheet's, another tool's): `taus`
/// \[s\] finite, > 0 and strictly increasing, `devs` finite and > 0, one per tau — an ADEV
/// or OADEV curve, which the arrays cannot say. Errors name `taus` and `devs`.
pub fn slope_readoff_curve(taus: &[f64], devs: &[f64]) -> Result<Readoff> {
    validate_curve(["taus", "devs", "edf"], taus, devs, None)?;
    Ok(readoff(taus, devs))
}

/// The read-off of a valid curve.
fn readoff(taus: &[f64], devs: &[f64]) -> Readoff {
    let imin = (1..devs.len()).fold(0, |best, i| if devs[i] < devs[best] { i } else { best });
    let interior = imin > 0 && imin + 1 < devs.len();
    Readoff {
        n: deviation_at(taus, devs, 1.0),
        k: deviation_at(taus, devs, 3.0),
        b: interior.then(|| devs[imin] / (2.0 * LN_2 / PI).sqrt()),
    }
}

/// Identifies the IEEE terms of a rate record: the overlapping Allan deviation at octave
/// taus ([`oadev`] with [`Taus::Octave`]), then [`fit`].
///
/// `data`: rate samples (unit, e.g. rad/s), finite, at least 3; `fs`: sample rate, Hz.
///
/// ```
/// use gyroalign_noise::{NoiseModel, batch::{self, Method}, identify::from_rate_data};
/// use rand::SeedableRng;
///
/// let truth = NoiseModel::white(3e-4);
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
/// let rate = batch::model(&truth, 1 << 15, 100.0, Method::Spectral, &mut rng)?;
/// let f = from_rate_data(&rate, 100.0)?;
/// assert!((f.n.value - 3e-4).abs() < 10.0 * f.n.sigma);
/// assert_eq!(f.model.random_walk, f.n.value);
/// # Ok::<(), gyroalign_noise::NoiseError>(())
/// ```
pub fn from_rate_data(data: &[f64], fs: f64) -> Result<Fit> {
    let fs = positive("fs", fs)?;
    fit(&oadev(data, fs, DataType::Rate, &Taus::Octave)?)
}

/// [`from_rate_data`] for a record fed sample by sample: the streaming overlapping Allan
/// deviation ([`StreamingAllan::deviation`], bounded memory, each tau weighted by the edf
/// of its own stride), then [`fit`]. `fs`: sample rate, Hz. Errors: as
/// [`StreamingAllan::deviation`] (naming `fs` for the rate) and [`fit`].
pub fn from_stream(allan: &StreamingAllan, fs: f64) -> Result<Fit> {
    let fs = positive("fs", fs)?;
    fit(&allan.deviation(fs)?)
}
