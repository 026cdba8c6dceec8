//! The total deviations (TOTDEV, MTOTDEV, TTOTDEV, HTOTDEV) and Theo1, as AllanTools
//! computes them: no bias correction, AllanTools' taus, `n` and `errs`. Formulas in
//! [`TotalStatistic`]; the derivations, the bias corrections of the published tables and
//! the costs in docs/allan.md ("Total and Theo1 deviations").

use super::sums::{deviation_at, sum_sq, sum_sq_second_differences};
use super::{
    DataType, Deviations, Statistic, Taus, averaging_factors, frequency_to_phase, to_phase,
    validate,
};
use crate::error::{NoiseError, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;

/// The total deviations and Theo1, NIST SP 1065 (W. J. Riley, 2008) §5.2.11–5.2.14.
///
/// On `N` phase points `x` (HTOTDEV: `M` rate samples `y`), `τ = m τ₀`:
///
/// | statistic | variance | NIST SP 1065 |
/// |---|---|---|
/// | [`Totdev`](TotalStatistic::Totdev) | `Σ_{i=1}^{N−2} (x*_{i−m} − 2x*_i + x*_{i+m})² / (2 τ² (N−2))`, `x*` reflected at both ends | eq. (25) |
/// | [`Mtotdev`](TotalStatistic::Mtotdev) | `Σ_{n=0}^{N−3m} [Σ_{j<6m} (z̄_{j+2m} − 2z̄_{j+m} + z̄_j)² / (6m)] / (2 τ² (N−3m+1))` | eq. (27) |
/// | [`Ttotdev`](TotalStatistic::Ttotdev) | `τ² σ²_MTOTDEV / 3` | eq. (28) |
/// | [`Htotdev`](TotalStatistic::Htotdev) | `Σ_{n=0}^{M−3m} [Σ_{j<6m} (z̄_{j+2m} − 2z̄_{j+m} + z̄_j)² / (6m)] / (6 (M−3m+1))`; OHDEV at `m = 1` | eq. (29) |
/// | [`Theo1`](TotalStatistic::Theo1) | `Σ_{i=0}^{N−m−1} Σ_{δ=0}^{m/2−1} (x_i − x_{i−δ+m/2} + x_{i+m} − x_{i+δ+m/2})² / (m/2 − δ) / (0.75 τ² (N−m))`, `m` even | eq. (30) |
///
/// `z̄_j` is the mean of `m` points from `j` of the `9m`-point sequence made from each
/// `3m`-point window (phase for MTOTDEV, rate for HTOTDEV): its linear trend removed (the
/// slope between the means of its two halves), then reflected, uninverted, at both ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TotalStatistic {
    /// Total deviation: OADEV with better confidence at long τ, `m ≤ N − 1`.
    Totdev,
    /// Modified total deviation (MDEV's counterpart), `m ≤ (N − 1)/3`.
    Mtotdev,
    /// Time total deviation `τ·MTOTDEV/√3`, in unit·s.
    Ttotdev,
    /// Hadamard total deviation (OHDEV's counterpart), `m ≤ (M − 1)/3`.
    Htotdev,
    /// Theo1 at even `m ≤ N − 1`, reported at `τ = m τ₀` as AllanTools does (NIST SP 1065
    /// calls `0.75 m τ₀` its effective τ).
    Theo1,
}

impl TotalStatistic {
    /// All five, in the order of the enum.
    pub const ALL: [TotalStatistic; 5] = [
        TotalStatistic::Totdev,
        TotalStatistic::Mtotdev,
        TotalStatistic::Ttotdev,
        TotalStatistic::Htotdev,
        TotalStatistic::Theo1,
    ];

    /// Lower-case name, as AllanTools' function ("totdev", …).
    pub fn name(self) -> &'static str {
        match self {
            TotalStatistic::Totdev => "totdev",
            TotalStatistic::Mtotdev => "mtotdev",
            TotalStatistic::Ttotdev => "ttotdev",
            TotalStatistic::Htotdev => "htotdev",
            TotalStatistic::Theo1 => "theo1",
        }
    }

    /// Fewest phase points that give one averaging factor with `n ≥ 2`.
    fn min_phase_points(self) -> usize {
        match self {
            TotalStatistic::Htotdev => 5,
            _ => 4,
        }
    }
}

impl std::fmt::Display for TotalStatistic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// `(dev, err, n)` at one averaging factor.
type Point = (f64, f64, usize);

/// Computes one total deviation or Theo1 of `data` at `taus`: exactly AllanTools'
/// `(taus, devs, errs, ns)` (`errs = dev/√n`; Theo1: `dev/√(N − m)` with
/// `n = (N − m)·m/2`, as AllanTools).
///
/// Arguments and errors as [`deviations`](super::deviations), with at least 4 phase
/// points (3 rate samples), 5 (4) for HTOTDEV. The taus follow [`Taus`] with each
/// statistic's largest `m` ([`TotalStatistic`]); HTOTDEV's are generated, like
/// AllanTools', from the `M` rate samples; Theo1 keeps the even `m` only, of a list too
/// (as AllanTools; [`NoiseError::InvalidParameter`] naming `taus` if none is left).
///
/// Cost per tau: TOTDEV O(N) (on a `3N`-point reflected copy), MTOTDEV, TTOTDEV, HTOTDEV
/// and Theo1 O(N·m). The taus run in parallel with rayon, and so do the windows
/// (MTOTDEV, HTOTDEV) or the `δ` (Theo1) of one tau, in blocks fixed by `m` alone:
/// the result does not depend on the number of threads.
pub fn total_deviations<'a>(
    stat: TotalStatistic,
    data: impl Into<Cow<'a, [f64]>>,
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<Deviations<TotalStatistic>> {
    let data = data.into();
    validate(stat.name(), stat.min_phase_points(), &data, rate, data_type)?;
    let n_data = data.len();
    let (ms, points) = if stat == TotalStatistic::Htotdev {
        htotdev_points(data, rate, data_type, taus)?
    } else {
        let x = to_phase(data, rate, data_type);
        let n = x.len();
        let max_m = match stat {
            TotalStatistic::Mtotdev | TotalStatistic::Ttotdev => (n - 1) / 3,
            _ => n - 1,
        };
        let mut ms = averaging_factors(n, max_m, n_data, rate, taus)?;
        if stat == TotalStatistic::Theo1 {
            ms = even_factors(ms, rate, taus)?;
        }
        let points = match stat {
            TotalStatistic::Totdev => totdev_points(&x, rate, &ms),
            _ => ms
                .par_iter()
                .map(|&m| match stat {
                    TotalStatistic::Theo1 => theo1_at(&x, rate, m),
                    _ => mtotdev_at(stat, &x, rate, m),
                })
                .collect(),
        };
        (ms, points)
    };
    Ok(Deviations {
        statistic: stat,
        taus: ms.iter().map(|&m| m as f64 / rate).collect(),
        devs: points.iter().map(|p| p.0).collect(),
        errs: points.iter().map(|p| p.1).collect(),
        ns: points.iter().map(|p| p.2).collect(),
    })
}

/// Theo1's factors: the even ones (AllanTools' `tau_generator(even=True)`, which drops
/// the odd ones of an explicit list too); an error naming `taus` when none is left.
fn even_factors(ms: Vec<usize>, rate: f64, taus: &Taus) -> Result<Vec<usize>> {
    let even: Vec<usize> = ms.iter().copied().filter(|m| m % 2 == 0).collect();
    if even.is_empty() {
        let tau = match taus {
            Taus::List(list) => list.iter().copied().fold(0.0, f64::max),
            _ => ms.last().map_or(0.0, |&m| m as f64 / rate),
        };
        return Err(NoiseError::invalid(
            "taus",
            tau,
            "theo1 needs an even averaging factor round(tau * rate) >= 2 in range, and none is",
        ));
    }
    Ok(even)
}

/// TOTDEV, NIST SP 1065 eq. (25), on `x* = [2x₀ − x_{N−2}, …, 2x₀ − x₁, x, 2x_{N−1} −
/// x_{N−2}, …, 2x_{N−1} − x₁]` (`3N − 4` points; AllanTools' construction).
fn totdev_points(x: &[f64], rate: f64, ms: &[usize]) -> Vec<Point> {
    let n = x.len();
    let inner = &x[1..n - 1];
    let (first, last) = (x[0], x[n - 1]);
    let mut star = Vec::with_capacity(3 * n - 4);
    star.extend(inner.iter().rev().map(|&v| 2.0 * first - v));
    star.extend_from_slice(x);
    star.extend(inner.iter().rev().map(|&v| 2.0 * last - v));
    // x*_{i−m} − 2x*_i + x*_{i+m} for the original points i = 1 … N−2: the second
    // differences at stride 1 from `mid + 1 − m`, `mid` = N − 2 reflected points.
    let terms = n - 2;
    ms.par_iter()
        .map(|&m| {
            let s = sum_sq_second_differences(&star[n - 1 - m..], m, 1, terms);
            let tau = m as f64 / rate;
            let dev = (s / (2.0 * tau * tau * terms as f64)).sqrt();
            (dev, dev / (terms as f64).sqrt(), terms)
        })
        .collect()
}

/// MTOTDEV (eq. 27) or TTOTDEV (eq. 28) of phase `x` at `m`.
fn mtotdev_at(stat: TotalStatistic, x: &[f64], rate: f64, m: usize) -> Point {
    let n = x.len() + 1 - 3 * m;
    let mf = m as f64;
    let tau = mf / rate;
    // The window sums are of m-point sums: divide by m² for the means.
    let var = reflected_window_sum(x, m) / (mf * mf) / (6.0 * mf) / (2.0 * tau * tau * n as f64);
    let mut dev = var.sqrt();
    if stat == TotalStatistic::Ttotdev {
        dev *= tau / 3f64.sqrt();
    }
    (dev, dev / (n as f64).sqrt(), n)
}

/// HTOTDEV (eq. 29) from the rate samples `y`: the input itself (rate data) or
/// `rate·Δx` (phase data), AllanTools' `phase2frequency`; at `m = 1` OHDEV of the phase,
/// as AllanTools and Riley ("for best consistency").
fn htotdev_points(
    data: Cow<'_, [f64]>,
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<(Vec<usize>, Vec<Point>)> {
    let n_data = data.len();
    let (x, y): (Cow<'_, [f64]>, Cow<'_, [f64]>) = match data_type {
        DataType::Phase => {
            let y = data.windows(2).map(|w| rate * (w[1] - w[0])).collect();
            (data, Cow::Owned(y))
        }
        DataType::Rate => (Cow::Owned(frequency_to_phase(&data, rate)), data),
    };
    let big_m = y.len();
    let ms = averaging_factors(big_m, (big_m - 1) / 3, n_data, rate, taus)?;
    let points = ms
        .par_iter()
        .map(|&m| {
            if m == 1 {
                let n = x.len() - 3;
                let dev = deviation_at(Statistic::Ohdev, &x, rate, 1, n);
                return (dev, dev / (n as f64).sqrt(), n);
            }
            let n = big_m + 1 - 3 * m;
            let mf = m as f64;
            let var = reflected_window_sum(&y, m) / (mf * mf) / (36.0 * mf) / n as f64;
            let dev = var.sqrt();
            (dev, dev / (n as f64).sqrt(), n)
        })
        .collect();
    Ok((ms, points))
}

/// `Σ_windows Σ_{j<6m} (B_j − 2B_{j+m} + B_{j+2m})²` over the `len − 3m + 1` windows of
/// `3m` points of `series`, `B_j` the `m`-point sums of the window's detrended, reflected
/// `9m`-point sequence. Windows run in parallel in blocks of about 4096/m (fixed by `m`,
/// summed in order: deterministic).
fn reflected_window_sum(series: &[f64], m: usize) -> f64 {
    let len = 3 * m;
    let windows = series.len() + 1 - len;
    let half = (len / 2) as f64;
    // R_k = Σ_{t<k} (t − ⌊3m/2⌋): prefix sums of the trend's abscissa about the middle.
    let ramp: Vec<f64> = (0..=len)
        .map(|k| {
            let k = k as f64;
            k * (k - 1.0) / 2.0 - half * k
        })
        .collect();
    let block = (4096 / m).max(1);
    let partial: Vec<f64> = (0..windows.div_ceil(block))
        .into_par_iter()
        .map(|b| {
            let (start, end) = (b * block, ((b + 1) * block).min(windows));
            let mut prefix = vec![0.0; len + 1];
            let mut z = vec![0.0; len + 1];
            let mut sums = vec![0.0; 8 * m];
            (start..end)
                .map(|i| {
                    if (i - start) % RESUM == 0 {
                        prefix_sums(&series[i..i + len], &mut prefix);
                    } else {
                        slide(&mut prefix, series[i - 1], series[i + len - 1]);
                    }
                    window_sum(&prefix, &ramp, m, &mut z, &mut sums)
                })
                .sum::<f64>()
        })
        .collect();
    partial.iter().sum()
}

/// Windows between two exact prefix sums (the others slide, see [`slide`]): the rounding
/// of sliding grows as √steps, so at most ~8 ulps of a prefix sum.
const RESUM: usize = 64;

/// `prefix[k] = Σ_{t<k} w[t]`, `k = 0 … w.len()`.
fn prefix_sums(w: &[f64], prefix: &mut [f64]) {
    let mut s = 0.0;
    prefix[0] = 0.0;
    for (p, &v) in prefix[1..].iter_mut().zip(w) {
        s += v;
        *p = s;
    }
}

/// The window's prefix sums moved on by one point: `out` leaves, `inn` enters.
fn slide(prefix: &mut [f64], out: f64, inn: f64) {
    let len = prefix.len() - 1;
    let last = prefix[len] - out + inn;
    prefix.copy_within(1.., 0);
    for p in &mut prefix[..len] {
        *p -= out;
    }
    prefix[len] = last;
}

/// One window's `Σ_{j<6m} (B_j − 2B_{j+m} + B_{j+2m})²` (see [`reflected_window_sum`])
/// from its prefix sums `c` and the `ramp`; `z` (the detrended prefix sums) and `sums`
/// are scratch.
///
/// The trend is AllanTools': the slope between the means of the first `⌊3m/2⌋` and the
/// last `⌊3m/2⌋` points, whose centres are `⌊3m/2⌋` apart (`+ 1` for odd `3m`). It is
/// removed about the window's middle (AllanTools: about its start for MTOTDEV); the
/// constant this changes cancels in every second difference of `m`-point sums. The sums
/// `B_j` over the reflected sequence `[rev z, z, rev z]` are differences of the detrended
/// prefix sums `Z` (AllanTools and Stable32's MTC.c run one `m`-point sum over the `9m`
/// points: the same sums, rounded differently).
fn window_sum(c: &[f64], ramp: &[f64], m: usize, z: &mut [f64], sums: &mut [f64]) -> f64 {
    let len = c.len() - 1;
    let half = len / 2;
    let mean1 = (c[half] - c[0]) / half as f64;
    let mean2 = (c[len] - c[len - half]) / half as f64;
    let dist = if len % 2 == 1 { half + 1 } else { half };
    let slope = (mean2 - mean1) / dist as f64;
    for ((v, &p), r) in z.iter_mut().zip(c).zip(ramp) {
        *v = p - slope * r;
    }
    // B_j = Σ of the reflected sequence over [j, j + m): its point t is z_{L−1−t} for
    // t < L = 3m, z_{t−L} for t < 2L, z_{3L−1−t} after. Five stretches of j, as
    // branch-free loops: inside one third, across the first joint, inside the middle,
    // across the second joint, inside the last third.
    let (z0, zl) = (z[0], z[len]);
    for ((b, &hi), &lo) in sums[..=2 * m]
        .iter_mut()
        .zip(z[m..].iter().rev())
        .zip(z[..=2 * m].iter().rev())
    {
        *b = hi - lo;
    }
    for j in 2 * m + 1..len {
        sums[j] = (z[len - j] - z0) + (z[j + m - len] - z0);
    }
    for ((b, &hi), &lo) in sums[len..=5 * m].iter_mut().zip(&z[m..]).zip(&z[..=2 * m]) {
        *b = hi - lo;
    }
    for j in 5 * m + 1..2 * len {
        sums[j] = (zl - z[j - len]) + (zl - z[3 * len - j - m]);
    }
    for ((b, &hi), &lo) in sums[2 * len..]
        .iter_mut()
        .zip(z[m + 1..].iter().rev())
        .zip(z[1..=2 * m].iter().rev())
    {
        *b = hi - lo;
    }
    let (b0, b1, b2) = (&sums[..6 * m], &sums[m..7 * m], &sums[2 * m..]);
    sum_sq(6 * m, |j| b0[j] - 2.0 * b1[j] + b2[j])
}

/// Theo1 (eq. 30) of phase `x` at even `m`; the `δ` run in parallel, summed in order.
fn theo1_at(x: &[f64], rate: f64, m: usize) -> Point {
    let h = m / 2;
    let len = x.len() - m;
    let parts: Vec<f64> = (0..h)
        .into_par_iter()
        .map(|d| {
            let (a, b, c, e) = (
                &x[..len],
                &x[h - d..h - d + len],
                &x[m..m + len],
                &x[h + d..h + d + len],
            );
            sum_sq(len, |i| a[i] - b[i] + c[i] - e[i]) / (h - d) as f64
        })
        .collect();
    let tau = m as f64 / rate;
    let s: f64 = parts.iter().sum();
    let dev = (s / (0.75 * len as f64 * tau * tau)).sqrt();
    (dev, dev / (len as f64).sqrt(), len * h)
}

/// TOTDEV, NIST SP 1065 eq. (25); see [`total_deviations`].
pub fn totdev(
    data: &[f64],
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<Deviations<TotalStatistic>> {
    total_deviations(TotalStatistic::Totdev, data, rate, data_type, taus)
}

/// MTOTDEV, NIST SP 1065 eq. (27); see [`total_deviations`].
pub fn mtotdev(
    data: &[f64],
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<Deviations<TotalStatistic>> {
    total_deviations(TotalStatistic::Mtotdev, data, rate, data_type, taus)
}

/// TTOTDEV `τ·MTOTDEV/√3` (unit·s), NIST SP 1065 eq. (28); see [`total_deviations`].
pub fn ttotdev(
    data: &[f64],
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<Deviations<TotalStatistic>> {
    total_deviations(TotalStatistic::Ttotdev, data, rate, data_type, taus)
}

/// HTOTDEV, NIST SP 1065 eq. (29), OHDEV at `m = 1`; see [`total_deviations`].
pub fn htotdev(
    data: &[f64],
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<Deviations<TotalStatistic>> {
    total_deviations(TotalStatistic::Htotdev, data, rate, data_type, taus)
}

/// Theo1, NIST SP 1065 eq. (30), at even `m`; see [`total_deviations`].
pub fn theo1(
    data: &[f64],
    rate: f64,
    data_type: DataType,
    taus: &Taus,
) -> Result<Deviations<TotalStatistic>> {
    total_deviations(TotalStatistic::Theo1, data, rate, data_type, taus)
}
