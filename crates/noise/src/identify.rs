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
//! The coefficients come back in SI, as the fields of [`NoiseModel`], so that the model
//! can be handed to the simulation as is:
//!
//! ```
//! use gyroalign_noise::{NoiseModel, batch::{self, Method}, identify, stream::NoiseStream};
//! use rand::SeedableRng;
//!
//! // White rate noise N and rate random walk K, crossing at τ = √3 N/K = 5 s.
//! let truth = NoiseModel { random_walk: 1e-4, rate_random_walk: 3.5e-5, ..NoiseModel::none() };
//! let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(7);
//! let rate = batch::model(&truth, 1 << 16, 100.0, Method::Spectral, &mut rng)?;
//! let fit = identify::from_rate_data(&rate, 100.0)?;
//! // Within 5 of the fit's sigmas, doubled for the correlation of neighbouring taus.
//! assert!((fit.n.value - 1e-4).abs() < 10.0 * fit.n.sigma);
//! assert!((fit.k.value - 3.5e-5).abs() < 10.0 * fit.k.sigma);
//! // The fitted model drives the simulation's noise directly.
//! let mut noise = NoiseStream::new(&fit.model, 100.0, &mut rng)?;
//! assert!(noise.next(&mut rng).is_finite());
//! # Ok::<(), gyroalign_noise::NoiseError>(())
//! ```

use crate::allan::{AllanDeviation, DataType, Statistic, Taus, oadev};
use crate::error::{NoiseError, Result, finite_data, positive};
use crate::model::NoiseModel;
use std::f64::consts::{LN_2, PI};

/// Number of IEEE terms fitted.
const TERMS: usize = 5;

/// Most least-squares fits in [`fit`]: the first, weighted by the measured values, and up
/// to four re-weighted by the model.
const MAX_FITS: usize = 5;

/// Re-weighting stops when no weight moved by more than this (relative, in σ²).
const REWEIGHT_TOL: f64 = 1e-3;

/// A column of the scaled design matrix whose part independent of the columns before it
/// is below this (its own norm is 1) is taken as linearly dependent on them.
const RANK_TOL: f64 = 1e-10;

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
/// OADEV, at least one tau, `taus` finite, > 0 and strictly increasing, `devs` and `edf`
/// finite and > 0 with one value per tau.
fn validate(adev: &AllanDeviation) -> Result<()> {
    if !matches!(adev.statistic, Statistic::Adev | Statistic::Oadev) {
        return Err(NoiseError::invalid(
            "adev.statistic",
            adev.statistic,
            "must be adev or oadev (the IEEE Std 952 model is that of the Allan variance)",
        ));
    }
    let len = adev.taus.len();
    for (name, v) in [("adev.devs", &adev.devs), ("adev.edf", &adev.edf)] {
        if v.len() != len {
            return Err(NoiseError::invalid(
                name,
                format!("{} values for {len} taus", v.len()),
                "must have one value per tau",
            ));
        }
    }
    for (name, v) in [
        ("adev.taus", &adev.taus),
        ("adev.devs", &adev.devs),
        ("adev.edf", &adev.edf),
    ] {
        finite_data(name, v, 1)?;
        if let Some(i) = v.iter().position(|&x| x <= 0.0) {
            return Err(NoiseError::invalid(
                name,
                format!("{} at index {i}", v[i]),
                "must be > 0",
            ));
        }
    }
    if let Some(i) = adev.taus.windows(2).position(|w| w[1] <= w[0]) {
        return Err(NoiseError::invalid(
            "adev.taus",
            format!(
                "{} after {} at index {}",
                adev.taus[i + 1],
                adev.taus[i],
                i + 1
            ),
            "must be strictly increasing",
        ));
    }
    Ok(())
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
    let design: Vec<[f64; TERMS]> = adev.taus.iter().map(|&t| basis(t)).collect();
    // Work in units of the largest deviation, so that squaring cannot overflow.
    let unit = adev.devs.iter().cloned().fold(0.0, f64::max);
    let measured: Vec<f64> = adev.devs.iter().map(|d| (d / unit).powi(2)).collect();
    let edf = adev.edf.clone();
    let mut reference = measured.clone();
    let mut iterations = 0;
    loop {
        iterations += 1;
        // Standard deviation of each σ̂², √(2/ν) σ².
        let sd: Vec<f64> = reference
            .iter()
            .zip(&edf)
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
            return Ok(Fit {
                model,
                q: est[0],
                n: est[1],
                b: est[2],
                k: est[3],
                r: est[4],
                iterations,
                taus_used: adev.taus.len(),
                chi2,
            });
        }
        reference = model;
    }
}

/// Minimises `Σᵢ ((yᵢ − gᵢ·c)/sdᵢ)²` over `c ≥ 0`; returns `c` and, per coefficient, the
/// standard error `σ_{c_j}` (free ones: with the other free ones; pinned ones: had it been
/// freed too; `∞` when that leaves the problem rank deficient).
fn weighted_nnls(design: &[[f64; TERMS]], y: &[f64], sd: &[f64]) -> ([f64; TERMS], [f64; TERMS]) {
    let mut a: Vec<[f64; TERMS]> = design
        .iter()
        .zip(sd)
        .map(|(g, s)| g.map(|v| v / s))
        .collect();
    let b: Vec<f64> = y.iter().zip(sd).map(|(y, s)| y / s).collect();
    // Unit-norm columns: x_j = scale_j c_j.
    let mut scale = [0.0; TERMS];
    for (j, s) in scale.iter_mut().enumerate() {
        *s = a.iter().map(|row| row[j] * row[j]).sum::<f64>().sqrt();
    }
    for row in &mut a {
        for (v, s) in row.iter_mut().zip(&scale) {
            *v /= s;
        }
    }
    let (x, free) = nnls(&a, &b);
    let free_cols: Vec<usize> = (0..TERMS).filter(|&j| free[j]).collect();
    let mut c = [0.0; TERMS];
    let mut sigma = [f64::INFINITY; TERMS];
    for j in 0..TERMS {
        c[j] = x[j] / scale[j];
        let (cols, at) = if free[j] {
            let at = free_cols.iter().position(|&k| k == j);
            (free_cols.clone(), at)
        } else {
            let mut cols = free_cols.clone();
            cols.push(j);
            (cols, Some(free_cols.len()))
        };
        if let (Some(at), Some((_, var))) = (at, least_squares(&a, &cols, &b)) {
            sigma[j] = var[at].sqrt() / scale[j];
        }
    }
    (c, sigma)
}

/// Lawson & Hanson (1974) ch. 23 algorithm NNLS: minimises `‖A x − b‖` over `x ≥ 0` for
/// the `m × 5` matrix `a` (rows); returns `x` and which components are free (> 0).
fn nnls(a: &[[f64; TERMS]], b: &[f64]) -> ([f64; TERMS], [bool; TERMS]) {
    let mut x = [0.0; TERMS];
    let mut free = [false; TERMS];
    // An index whose entry failed (its sub-problem gave it a value ≤ 0, which only
    // round-off can do) is blocked until x changes, lest it be picked forever.
    let mut blocked = [false; TERMS];
    let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    let tol = 10.0 * f64::EPSILON * (a.len().max(TERMS) as f64) * b_norm;
    // Lawson & Hanson's iteration limit, 3n.
    for _ in 0..3 * TERMS {
        // Gradient of −½‖Ax − b‖²: w = Aᵀ(b − Ax).
        let mut w = [0.0; TERMS];
        for (row, &bi) in a.iter().zip(b) {
            let r = bi - row.iter().zip(&x).map(|(a, x)| a * x).sum::<f64>();
            for (wj, aj) in w.iter_mut().zip(row) {
                *wj += aj * r;
            }
        }
        let Some(t) = (0..TERMS)
            .filter(|&j| !free[j] && !blocked[j] && w[j] > tol)
            .max_by(|&i, &j| w[i].total_cmp(&w[j]))
        else {
            break;
        };
        free[t] = true;
        let mut entering = true;
        loop {
            let cols: Vec<usize> = (0..TERMS).filter(|&j| free[j]).collect();
            // Only round-off lets the entering column fail to improve the fit (its
            // entry ≤ 0) or make the free columns dependent: then leave x as it is.
            let z = least_squares(a, &cols, b)
                .map(|(z, _)| z)
                .filter(|z| !entering || cols.iter().zip(z).all(|(&j, &v)| j != t || v > 0.0));
            let Some(z) = z else {
                free[t] = false;
                blocked[t] = true;
                break;
            };
            entering = false;
            blocked = [false; TERMS];
            // Step from x towards z as far as feasibility allows (z itself when it is
            // feasible); free entries reaching zero are pinned again.
            let step = cols
                .iter()
                .zip(&z)
                .filter(|&(_, &v)| v <= 0.0)
                .map(|(&j, &v)| (x[j] / (x[j] - v), j))
                .min_by(|p, q| p.0.total_cmp(&q.0));
            let Some((alpha, stop)) = step else {
                for (&j, &v) in cols.iter().zip(&z) {
                    x[j] = v;
                }
                break;
            };
            for (&j, &v) in cols.iter().zip(&z) {
                x[j] += alpha * (v - x[j]);
                if j == stop || x[j] <= 0.0 {
                    x[j] = 0.0;
                    free[j] = false;
                }
            }
        }
    }
    (x, free)
}

/// Least squares `min ‖A_S z − b‖` on the columns `cols` of `a` (rows of 5, columns of
/// unit norm) by Householder QR (Golub & Van Loan, *Matrix Computations*, §5.3). Returns
/// `z` (in the order of `cols`) and the diagonal of `(A_Sᵀ A_S)⁻¹ = R⁻¹R⁻ᵀ`, or `None`
/// when the columns are linearly dependent (to [`RANK_TOL`]) or outnumber the rows.
fn least_squares(a: &[[f64; TERMS]], cols: &[usize], b: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    let m = a.len();
    let p = cols.len();
    // Column-major copy of A_S, and b; both overwritten by Qᵀ·.
    let mut q: Vec<Vec<f64>> = cols
        .iter()
        .map(|&j| a.iter().map(|r| r[j]).collect())
        .collect();
    let mut rhs = b.to_vec();
    for k in 0..p {
        if k >= m {
            return None;
        }
        let norm = q[k][k..].iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm <= RANK_TOL {
            return None;
        }
        let alpha = if q[k][k] > 0.0 { -norm } else { norm };
        let mut v = q[k][k..].to_vec();
        v[0] -= alpha;
        let vv: f64 = v.iter().map(|x| x * x).sum();
        let reflect = |col: &mut [f64]| {
            let dot: f64 = v.iter().zip(&col[k..]).map(|(a, b)| a * b).sum();
            let f = 2.0 * dot / vv;
            for (c, vi) in col[k..].iter_mut().zip(&v) {
                *c -= f * vi;
            }
        };
        for col in q.iter_mut().skip(k) {
            reflect(col);
        }
        reflect(&mut rhs);
    }
    // R is q[j][i] for i ≤ j; back substitution solves R u = v.
    let solve = |v: &[f64]| {
        let mut u = vec![0.0; p];
        for i in (0..p).rev() {
            let s: f64 = (i + 1..p).map(|j| q[j][i] * u[j]).sum();
            u[i] = (v[i] - s) / q[i][i];
        }
        u
    };
    let z = solve(&rhs[..p]);
    // diag(R⁻¹R⁻ᵀ)_i = Σ_c (R⁻¹)_ic², column c of R⁻¹ solving R u = e_c.
    let mut var = vec![0.0; p];
    for c in 0..p {
        let mut e = vec![0.0; p];
        e[c] = 1.0;
        for (v, u) in var.iter_mut().zip(solve(&e)) {
            *v += u * u;
        }
    }
    Some((z, var))
}

/// The deviation at `tau` by log-log interpolation between the two taus around it
/// (exact at a tau of the curve); `None` outside the curve.
fn deviation_at(adev: &AllanDeviation, tau: f64) -> Option<f64> {
    let taus = &adev.taus;
    let i = taus.partition_point(|&t| t < tau);
    if i == taus.len() {
        return None;
    }
    if taus[i] == tau {
        return Some(adev.devs[i]);
    }
    if i == 0 {
        return None;
    }
    let (t0, t1) = (taus[i - 1].ln(), taus[i].ln());
    let (d0, d1) = (adev.devs[i - 1].ln(), adev.devs[i].ln());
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
    let devs = &adev.devs;
    let imin = (1..devs.len()).fold(0, |best, i| if devs[i] < devs[best] { i } else { best });
    let interior = imin > 0 && imin + 1 < devs.len();
    Ok(Readoff {
        n: deviation_at(adev, 1.0),
        k: deviation_at(adev, 3.0),
        b: interior.then(|| devs[imin] / (2.0 * LN_2 / PI).sqrt()),
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::{self, Method};
    use rand::RngExt;
    use rand::SeedableRng;
    use rand_distr::StandardNormal;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn rng(seed: u64) -> Xoshiro256PlusPlus {
        Xoshiro256PlusPlus::seed_from_u64(seed)
    }

    /// OADEV at octave taus of `n` samples of `model` at `fs` Hz.
    fn curve(model: &NoiseModel, n: usize, fs: f64, method: Method, seed: u64) -> AllanDeviation {
        let x = batch::model(model, n, fs, method, &mut rng(seed)).unwrap();
        oadev(&x, fs, DataType::Rate, &Taus::Octave).unwrap()
    }

    /// An exact (noise-free) curve of `model` at `taus`, with the given edf.
    fn exact_curve(
        model: &NoiseModel,
        taus: &[f64],
        fs: f64,
        edf: impl Fn(f64) -> f64,
    ) -> AllanDeviation {
        let devs: Vec<f64> = taus
            .iter()
            .map(|&t| model.allan_variance(t, fs).sqrt())
            .collect();
        let k = taus.len();
        AllanDeviation {
            statistic: Statistic::Oadev,
            taus: taus.to_vec(),
            errs: devs.clone(),
            dev_low: devs.clone(),
            dev_high: devs.clone(),
            devs,
            ns: vec![100; k],
            edf: taus.iter().map(|&t| edf(t)).collect(),
            alpha: vec![0; k],
        }
    }

    fn octaves(from: f64, count: usize) -> Vec<f64> {
        (0..count).map(|i| from * 2f64.powi(i as i32)).collect()
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// How tolerances on noisy data are set (every test below on generated noise).
    ///
    /// The fit weights each σ̂²(τ) by `edf/(2σ⁴)`, so the sigma it returns is the error the
    /// Allan estimator's equivalent degrees of freedom imply — if the taus were
    /// independent. Overlapping estimates at neighbouring octave taus share data, which
    /// makes the true scatter larger, by a factor measured over 40–60 seeds per case
    /// (rms error, bias included, over the mean fit sigma): 1.2–2.0 for the terms with
    /// α ≤ 0 (white, pink, red and their mix), 3.2 for quantization (white angle noise: every tau sees the same phase
    /// samples; fully correlated taus would give √17 ≈ 4.1). The tolerance is 5 of those
    /// inflated sigmas, `5 · inflation · σ_fit`, and must itself stay below `max_tol`,
    /// so that an inflated sigma cannot pass the test.
    fn check(what: &str, est: Estimate, truth: f64, inflation: f64, max_tol: f64) {
        let err = rel(est.value, truth);
        let tol = 5.0 * inflation * est.sigma / truth;
        assert!(
            err < tol && tol < max_tol,
            "{what}: {} vs {truth}: relative error {err:.2e}, tolerance {tol:.2e} (max {max_tol})",
            est.value
        );
    }

    const FS: f64 = 100.0;

    #[test]
    fn recovers_white_noise() {
        // 2¹⁸ samples at 100 Hz (44 min): fit sigma of N ≈ 0.14 %, tolerance 1.4 %.
        let n = 1e-3;
        let c = curve(&NoiseModel::white(n), 1 << 18, FS, Method::Spectral, 1);
        let f = fit(&c).unwrap();
        check("N", f.n, n, 2.0, 0.03);
        assert_eq!(f.model.random_walk, f.n.value);
        assert_eq!(f.taus_used, c.taus.len());
    }

    #[test]
    fn recovers_bias_instability() {
        // Pink noise of the batch generator: the plateau (2 ln 2/π) B² sags at the longest
        // taus (no power below fs/M) — a bias of −0.6 % measured, inside the tolerance.
        let b = 1e-5;
        let m = NoiseModel {
            bias_instability: b,
            ..NoiseModel::none()
        };
        let f = fit(&curve(&m, 1 << 18, FS, Method::Spectral, 2)).unwrap();
        check("B", f.b, b, 2.0, 0.05);
    }

    #[test]
    fn recovers_rate_random_walk() {
        // The sampled random walk's OADEV is K²τ/3 + K²T²/(6τ): the fit puts the second
        // part into N, where it belongs.
        let k = 1e-5;
        let m = NoiseModel {
            rate_random_walk: k,
            ..NoiseModel::none()
        };
        let f = fit(&curve(&m, 1 << 18, FS, Method::Spectral, 3)).unwrap();
        check("K", f.k, k, 2.0, 0.06);
    }

    #[test]
    fn recovers_quantization() {
        // Differenced white angle noise (the Kasdin form): OADEV exactly 3Q²/τ² at every
        // tau. (The spectral method's continuous (2πf)² law up to Nyquist, point-sampled,
        // has 2 ln 2 times that variance; see the report.)
        let q = 1e-6;
        let m = NoiseModel {
            quantization: q,
            ..NoiseModel::none()
        };
        let f = fit(&curve(&m, 1 << 18, FS, Method::FractionalDifference, 4)).unwrap();
        check("Q", f.q, q, 4.0, 0.02);
    }

    #[test]
    fn recovers_rate_ramp() {
        // A ramp alone is deterministic: its OADEV is R²τ²/2 to round-off, so the fit is
        // exact.
        let r = 1e-6;
        let m = NoiseModel {
            rate_ramp: r,
            ..NoiseModel::none()
        };
        let f = fit(&curve(&m, 1 << 16, FS, Method::Spectral, 5)).unwrap();
        assert!(rel(f.r.value, r) < 1e-6, "{:?}", f.r);
        // On white noise: the fit weights the ramp-dominated taus as χ² with their edf,
        // but the ramp itself adds no scatter (only its cross term with the noise), so
        // there its sigma is an upper bound (measured scatter 0.27 of it over 60 seeds,
        // bias included): tolerance 2 σ_fit.
        let m = NoiseModel {
            rate_ramp: r,
            random_walk: 1e-4,
            ..NoiseModel::none()
        };
        let f = fit(&curve(&m, 1 << 18, FS, Method::Spectral, 6)).unwrap();
        let (err, tol) = (rel(f.r.value, r), 2.0 * f.r.sigma / r);
        assert!(
            err < tol && tol < 0.2,
            "R: error {err:.2e} tolerance {tol:.2e}"
        );
        check("N under the ramp", f.n, 1e-4, 2.0, 0.03);
    }

    #[test]
    fn recovers_the_common_gyro_mix() {
        // N + B + K with the curve's floor between τ = 2 s (N meets B) and 40 s (B meets
        // K); 2²⁰ samples at 10 Hz (29 h) so that the K-dominated taus (80 s …) have
        // edf in the hundreds.
        let (n, b) = (1e-4, 1e-4 / (2.0 * 2.0 * LN_2 / PI).sqrt());
        let k = b * (3.0 * 2.0 * LN_2 / PI / 40.0).sqrt();
        let m = NoiseModel {
            random_walk: n,
            bias_instability: b,
            rate_random_walk: k,
            ..NoiseModel::none()
        };
        let f = fit(&curve(&m, 1 << 20, 10.0, Method::Spectral, 7)).unwrap();
        check("N", f.n, n, 2.0, 0.03);
        check("B", f.b, b, 2.0, 0.08);
        check("K", f.k, k, 2.0, 0.25);
        // Same mix from the streaming generators, through from_rate_data.
        let mut r = rng(8);
        let mut s = crate::stream::NoiseStream::new(&m, 10.0, &mut r).unwrap();
        let mut x = vec![0.0; 1 << 20];
        s.fill(&mut x, &mut r);
        let f = from_rate_data(&x, 10.0).unwrap();
        check("N (stream)", f.n, n, 2.0, 0.03);
        check("B (stream)", f.b, b, 2.0, 0.08);
        check("K (stream)", f.k, k, 2.0, 0.25);
    }

    #[test]
    fn exact_curve_gives_all_five_coefficients() {
        // Each term dominates somewhere: crossovers at 0.1 s (Q|N), 10 s (N|B),
        // 100 s (B|K), 1000 s (K|R); taus 0.01 s … 10⁴ s; the basis is checked against
        // NoiseModel::allan_variance at the same time.
        let nn: f64 = 1e-3;
        let q = (nn * nn * 0.1 / 3.0).sqrt();
        let b = nn / (10.0 * 2.0 * LN_2 / PI).sqrt();
        let k = (3.0 * 2.0 * LN_2 / PI * b * b / 100.0).sqrt();
        let r = (2.0 * k * k / (3.0 * 1000.0)).sqrt();
        let m = NoiseModel {
            quantization: q,
            random_walk: nn,
            bias_instability: b,
            rate_random_walk: k,
            rate_ramp: r,
            ..NoiseModel::none()
        };
        let c = exact_curve(&m, &octaves(0.01, 21), FS, |t| 1e4 / t + 2.0);
        let f = fit(&c).unwrap();
        for (name, est, truth) in [
            ("Q", f.q, q),
            ("N", f.n, nn),
            ("B", f.b, b),
            ("K", f.k, k),
            ("R", f.r, r),
        ] {
            assert!(
                rel(est.value, truth) < 1e-9,
                "{name}: {} vs {truth}",
                est.value
            );
            assert!(
                est.sigma > 0.0 && est.sigma.is_finite(),
                "{name}: {:?}",
                est
            );
        }
        assert!(f.chi2 < 1e-12, "{}", f.chi2);
        assert_eq!(f.iterations, 2);
    }

    #[test]
    fn sigma_of_a_lone_term_is_one_over_sqrt_two_total_edf() {
        // Exact white curve: only N is free, and with weights ν_i/(2σ⁴) the standard
        // error of N² is N² √(2/Σν_i), so σ_N/N = 1/√(2 Σν_i) (delta method).
        let n = 2e-3;
        let taus = octaves(0.01, 12);
        let c = exact_curve(&NoiseModel::white(n), &taus, FS, |t| 50.0 / t);
        let f = fit(&c).unwrap();
        let total: f64 = c.edf.iter().sum();
        assert!(rel(f.n.value, n) < 1e-12);
        assert!(rel(f.n.sigma / n, 1.0 / (2.0 * total).sqrt()) < 1e-9);
        for pinned in [f.q, f.b, f.k, f.r] {
            assert_eq!(pinned.value, 0.0);
            assert!(pinned.sigma > 0.0 && pinned.sigma.is_finite());
        }
        // One tau: any one term reproduces it; the others cannot be freed beside it, so
        // they have no upper bound.
        let c = exact_curve(&NoiseModel::white(n), &[1.0], FS, |_| 10.0);
        let f = fit(&c).unwrap();
        let est = [f.q, f.n, f.b, f.k, f.r];
        assert_eq!(est.iter().filter(|e| e.value > 0.0).count(), 1);
        assert!(rel(f.model.allan_variance(1.0, FS), n * n) < 1e-12);
        for e in est.iter().filter(|e| e.value == 0.0) {
            assert_eq!(e.sigma, f64::INFINITY);
        }
    }

    #[test]
    fn data_can_force_a_coefficient_to_zero() {
        // σ² = N²/τ + K²τ/3 − c: the unconstrained fit is exact with B² = −c/(2 ln 2/π)
        // < 0. NNLS pins B at 0, and the result satisfies the Kuhn–Tucker conditions:
        // zero gradient on the free coefficients, a non-positive one on the pinned.
        let (n, k) = (1e-3, 1e-4);
        let m = NoiseModel {
            random_walk: n,
            rate_random_walk: k,
            ..NoiseModel::none()
        };
        let taus = octaves(0.1, 14);
        let mut c = exact_curve(&m, &taus, FS, |t| 1e3 / t);
        let dip = 0.3 * c.devs.iter().map(|d| d * d).fold(f64::INFINITY, f64::min);
        for d in &mut c.devs {
            *d = (*d * *d - dip).sqrt();
        }
        let f = fit(&c).unwrap();
        assert_eq!(f.b.value, 0.0);
        assert!(f.b.sigma > 0.0 && f.b.sigma.is_finite());
        assert!(f.n.value > 0.0 && f.k.value > 0.0);

        let design: Vec<[f64; TERMS]> = taus.iter().map(|&t| basis(t)).collect();
        let y: Vec<f64> = c.devs.iter().map(|d| d * d).collect();
        let a: Vec<[f64; TERMS]> = design
            .iter()
            .zip(&y)
            .map(|(g, y)| g.map(|v| v / y))
            .collect();
        let b = vec![1.0; taus.len()];
        let (x, free) = nnls(&a, &b);
        assert!(!free[2] && x[2] == 0.0);
        let gradient = kkt_gradient(&a, &b, &x);
        for j in 0..TERMS {
            if free[j] {
                assert!(gradient[j].abs() < 1e-9, "free {j}: {}", gradient[j]);
            } else {
                assert!(gradient[j] < 1e-9, "pinned {j}: {}", gradient[j]);
            }
        }
    }

    /// `Aᵀ(b − Ax)`, normalised by `‖A_j‖ ‖b‖`.
    fn kkt_gradient(a: &[[f64; TERMS]], b: &[f64], x: &[f64; TERMS]) -> [f64; TERMS] {
        let b_norm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut w = [0.0; TERMS];
        for (row, &bi) in a.iter().zip(b) {
            let r = bi - row.iter().zip(x).map(|(a, x)| a * x).sum::<f64>();
            for j in 0..TERMS {
                w[j] += row[j] * r;
            }
        }
        for (j, wj) in w.iter_mut().enumerate() {
            let col = a.iter().map(|r| r[j] * r[j]).sum::<f64>().sqrt();
            *wj /= col * b_norm;
        }
        w
    }

    #[test]
    fn nnls_matches_brute_force_on_random_problems() {
        // The NNLS solution is the best of the unconstrained least-squares solutions on
        // each of the 2⁵ column subsets that come out all positive. Random 8 × 5
        // problems, columns normalised as in the fit.
        let mut r = rng(9);
        for trial in 0..300 {
            let mut a: Vec<[f64; TERMS]> = (0..8)
                .map(|_| std::array::from_fn(|_| r.sample::<f64, _>(StandardNormal)))
                .collect();
            for j in 0..TERMS {
                let norm = a.iter().map(|row| row[j] * row[j]).sum::<f64>().sqrt();
                a.iter_mut().for_each(|row| row[j] /= norm);
            }
            let b: Vec<f64> = (0..8).map(|_| r.sample(StandardNormal)).collect();
            let residual = |x: &[f64; TERMS]| -> f64 {
                a.iter()
                    .zip(&b)
                    .map(|(row, bi)| {
                        (bi - row.iter().zip(x).map(|(a, x)| a * x).sum::<f64>()).powi(2)
                    })
                    .sum()
            };
            let mut best = ([0.0; TERMS], residual(&[0.0; TERMS]));
            for mask in 1u32..32 {
                let cols: Vec<usize> = (0..TERMS).filter(|&j| mask & (1 << j) != 0).collect();
                if let Some((z, _)) = least_squares(&a, &cols, &b)
                    && z.iter().all(|&v| v > 0.0)
                {
                    let mut x = [0.0; TERMS];
                    for (&j, &v) in cols.iter().zip(&z) {
                        x[j] = v;
                    }
                    let res = residual(&x);
                    if res < best.1 {
                        best = (x, res);
                    }
                }
            }
            let (x, _) = nnls(&a, &b);
            for j in 0..TERMS {
                assert!(
                    (x[j] - best.0[j]).abs() < 1e-9,
                    "trial {trial}: {x:?} vs {:?}",
                    best.0
                );
            }
        }
    }

    #[test]
    fn readoff_of_white_noise() {
        // N = σ(1 s), interpolated log-log between 0.64 s and 1.28 s (exact for the
        // −1/2 line); its error is at most that of the poorer of the two, 1/√(2 edf):
        // 5 of those. The curve falls to its end, so there is no floor: B is None.
        let n = 1e-3;
        let c = curve(&NoiseModel::white(n), 1 << 18, FS, Method::Spectral, 10);
        let ro = slope_readoff(&c).unwrap();
        let i = c.taus.partition_point(|&t| t < 1.0);
        let tol = 5.0 / (2.0 * c.edf[i - 1].min(c.edf[i])).sqrt();
        let err = rel(ro.n.unwrap(), n);
        assert!(err < tol, "N read-off: error {err:.2e} tolerance {tol:.2e}");
        assert!(ro.k.is_some());
        assert_eq!(ro.b, None);
    }

    #[test]
    fn readoff_of_red_noise() {
        // K = σ(3 s), between 2.56 s and 5.12 s; same tolerance as for white. The curve
        // rises from its start: B is None.
        let k = 1e-5;
        let m = NoiseModel {
            rate_random_walk: k,
            ..NoiseModel::none()
        };
        let c = curve(&m, 1 << 20, FS, Method::Spectral, 11);
        let ro = slope_readoff(&c).unwrap();
        let i = c.taus.partition_point(|&t| t < 3.0);
        let tol = 5.0 / (2.0 * c.edf[i - 1].min(c.edf[i])).sqrt();
        let err = rel(ro.k.unwrap(), k);
        assert!(err < tol, "K read-off: error {err:.2e} tolerance {tol:.2e}");
        assert_eq!(ro.b, None);
    }

    #[test]
    fn readoff_on_exact_curves() {
        // Pure −1/2 and +1/2 lines: exact at 1 s and 3 s, between taus or on one.
        let taus = octaves(0.3, 6); // 0.3 … 9.6 s
        let c = exact_curve(&NoiseModel::white(2e-3), &taus, FS, |_| 10.0);
        assert!(rel(slope_readoff(&c).unwrap().n.unwrap(), 2e-3) < 1e-12);
        let red = NoiseModel {
            rate_random_walk: 3e-4,
            ..NoiseModel::none()
        };
        let c = exact_curve(&red, &[1.0, 3.0, 9.0], FS, |_| 10.0);
        let ro = slope_readoff(&c).unwrap();
        assert!(rel(ro.k.unwrap(), 3e-4) < 1e-12);
        // Outside the curve: None.
        let c = exact_curve(&red, &[1.5, 2.5], FS, |_| 10.0);
        let ro = slope_readoff(&c).unwrap();
        assert_eq!((ro.n, ro.k, ro.b), (None, None, None));
        // A U-shaped N + B + K curve: B = min σ/0.6643, too high by what N and K add at
        // the minimum, σ²_min = (2 ln 2/π)B² + 2NK/√3 at best.
        let (n, b, k) = (1e-3, 2e-4, 1e-5);
        let m = NoiseModel {
            random_walk: n,
            bias_instability: b,
            rate_random_walk: k,
            ..NoiseModel::none()
        };
        let c = exact_curve(&m, &octaves(0.01, 22), FS, |_| 10.0);
        let rb = slope_readoff(&c).unwrap().b.unwrap();
        let min = c.devs.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(rel(rb, min / 0.664_282_470_267_960_1) < 1e-12);
        let floor = (b * b + 2.0 * n * k / 3f64.sqrt() / (2.0 * LN_2 / PI)).sqrt();
        assert!(rb >= floor && rb < 1.01 * floor, "{rb} vs {floor}");
    }

    #[test]
    fn bad_input_is_an_error() {
        let good = exact_curve(&NoiseModel::white(1e-3), &octaves(0.01, 5), FS, |_| 10.0);
        let msg = |c: &AllanDeviation| {
            let e = fit(c).unwrap_err().to_string();
            assert_eq!(slope_readoff(c).unwrap_err().to_string(), e);
            e
        };
        let mut c = good.clone();
        c.taus.clear();
        c.devs.clear();
        c.edf.clear();
        assert_eq!(msg(&c), "adev.taus has 0 points: at least 1 needed");
        let mut c = good.clone();
        c.devs.pop();
        assert_eq!(
            msg(&c),
            "adev.devs = 4 values for 5 taus: must have one value per tau"
        );
        let mut c = good.clone();
        c.edf.push(1.0);
        assert_eq!(
            msg(&c),
            "adev.edf = 6 values for 5 taus: must have one value per tau"
        );
        let mut c = good.clone();
        c.devs[2] = f64::NAN;
        assert_eq!(msg(&c), "adev.devs[2] = NaN: data must be finite");
        let mut c = good.clone();
        c.taus[0] = f64::INFINITY;
        assert_eq!(msg(&c), "adev.taus[0] = inf: data must be finite");
        let mut c = good.clone();
        c.edf[4] = f64::NAN;
        assert_eq!(msg(&c), "adev.edf[4] = NaN: data must be finite");
        let mut c = good.clone();
        c.devs[1] = 0.0;
        assert_eq!(msg(&c), "adev.devs = 0 at index 1: must be > 0");
        let mut c = good.clone();
        c.edf[3] = -2.0;
        assert_eq!(msg(&c), "adev.edf = -2 at index 3: must be > 0");
        let mut c = good.clone();
        c.taus[3] = c.taus[2];
        assert_eq!(
            msg(&c),
            "adev.taus = 0.04 after 0.04 at index 3: must be strictly increasing"
        );
        let mut c = good.clone();
        c.statistic = Statistic::Mdev;
        assert_eq!(
            msg(&c),
            "adev.statistic = mdev: must be adev or oadev (the IEEE Std 952 model is that of the Allan variance)"
        );
        assert_eq!(
            from_rate_data(&[1.0; 100], 0.0).unwrap_err().to_string(),
            "fs = 0: must be finite and > 0"
        );
        assert!(
            from_rate_data(&[1.0, 2.0], 1.0)
                .unwrap_err()
                .to_string()
                .starts_with("data has 2 points")
        );
        assert_eq!(
            from_rate_data(&[1.0, f64::NAN, 0.0, 1.0], 1.0)
                .unwrap_err()
                .to_string(),
            "data[1] = NaN: data must be finite"
        );
        // Constant data: every deviation is 0, which the fit cannot weight.
        assert!(from_rate_data(&[1.0; 64], 1.0).is_err());
    }
}
