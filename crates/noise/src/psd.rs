//! Power spectral density: Welch's averaged periodogram and log-binned smoothing.
//!
//! All densities here are **one-sided**, `S₁(f)` in unit²/Hz for `0 ≤ f ≤ fs/2`, so that
//! `∫₀^{fs/2} S₁ df` is the variance (see the crate docs). The IEEE Std 952 coefficients
//! are defined on the two-sided `S₂ = S₁/2`: white rate noise of random walk coefficient
//! `N` shows as the flat level `S₁ = 2N²`.
//!
//! [`welch`] reproduces `scipy.signal.welch(x, fs, window='hann', nperseg=L,
//! noverlap=L//2, detrend='constant', scaling='density', average='mean')` bin for bin, so
//! that results can be compared with Python line by line.

use crate::error::{NoiseError, Result, at_least, finite_data, positive};
use realfft::RealFftPlanner;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A one-sided power spectral density sampled at discrete frequencies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Psd {
    /// Frequencies, Hz, strictly increasing.
    pub freqs: Vec<f64>,
    /// One-sided density `S₁(f)` at each frequency, unit²/Hz.
    pub psd: Vec<f64>,
}

/// The segment length [`welch`] uses when none is given, for `n` data points: the
/// largest power of two `≤ n/8`, but at least 16, and never more than `n`.
///
/// Why: inertial-sensor noise lives at low frequencies (bias instability and rate random
/// walk show below 0.1 Hz), so the resolution `fs/L` matters more than in scipy's
/// default `L = 256` (0.4 Hz at 100 Hz), and a long record should buy resolution. With
/// `n/L` between 8 and 16 (for `n ≥ 128`) Welch still averages 15 to 31 half-overlapping
/// segments (`2n/L − 1`), a relative scatter of 26 % to 18 % per bin (see the tests),
/// and [`log_bin`] averages the many bins at high frequency further. Powers of two are
/// the fastest FFT lengths.
pub fn default_nperseg(n: usize) -> usize {
    if n <= 16 {
        n
    } else {
        let eighth = n / 8;
        if eighth < 16 { 16 } else { 1 << eighth.ilog2() }
    }
}

/// One-sided PSD of `data` sampled at `fs` Hz by Welch's method (P. D. Welch, "The use
/// of fast Fourier transform for the estimation of power spectra", IEEE Trans. Audio
/// Electroacoust. 15(2), 1967).
///
/// * Segments of `L = nperseg` points (default [`default_nperseg`]), starting every
///   `L − ⌊L/2⌋` points (50 % overlap); the `K = ⌊(n − ⌊L/2⌋)/(L − ⌊L/2⌋)⌋` segments
///   that fit entirely are used, trailing points are left out (as scipy does).
/// * Each segment has its mean removed, then is multiplied by the periodic Hann window
///   `w_j = ½(1 − cos(2πj/L))` (scipy's `get_window('hann', L)`).
/// * Per segment `P_k = c |Σ_j w_j x_j e^{−2πijk/L}|² / (fs Σ_j w_j²)` for
///   `k = 0 … ⌊L/2⌋`, with `c = 2` except `c = 1` at `k = 0` and, for even `L`, at the
///   Nyquist bin `k = L/2` (scipy's one-sided density scaling); the result is the mean
///   of the `K` segments, at `f_k = k fs/L` (DC included).
///
/// Units: `data` in unit, `fs` in Hz, the result in unit²/Hz; `Σ_k P_k · fs/L` is the
/// window-weighted variance of the segments (Parseval).
///
/// Errors: `data` with fewer than 2 points or a non-finite value, `fs` not finite and
/// `> 0`, `nperseg` outside `[2, data.len()]`.
///
/// ```
/// use gyroalign_noise::psd::welch;
///
/// // A 5 Hz sine of amplitude 1 sampled at 100 Hz: its power ½ sits in the bins near 5 Hz.
/// let x: Vec<f64> = (0..4096)
///     .map(|i| (2.0 * std::f64::consts::PI * 5.0 * i as f64 / 100.0).sin())
///     .collect();
/// let p = welch(&x, 100.0, Some(1000))?;
/// assert_eq!(p.freqs.len(), 501);
/// assert_eq!(p.freqs[50], 5.0);
/// let df = p.freqs[1];
/// let power: f64 = p.psd[48..=52].iter().map(|s| s * df).sum();
/// assert!((power - 0.5).abs() < 1e-9);
/// # Ok::<(), gyroalign_noise::NoiseError>(())
/// ```
pub fn welch(data: &[f64], fs: f64, nperseg: Option<usize>) -> Result<Psd> {
    finite_data("data", data, 2)?;
    let fs = positive("fs", fs)?;
    let n = data.len();
    let len = nperseg.unwrap_or_else(|| default_nperseg(n));
    if len < 2 || len > n {
        return Err(NoiseError::invalid(
            "nperseg",
            format!("{len} (data has {n} points)"),
            "must be >= 2 and <= the number of data points",
        ));
    }
    let step = len - len / 2;
    let segments = (n - len / 2) / step;

    let window: Vec<f64> = (0..len)
        .map(|j| 0.5 * (1.0 - (2.0 * PI * j as f64 / len as f64).cos()))
        .collect();
    let window_power: f64 = window.iter().map(|w| w * w).sum();

    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(len);
    let mut buf = fft.make_input_vec();
    let mut spec = fft.make_output_vec();
    let mut sum = vec![0.0; spec.len()];
    for seg in data.windows(len).step_by(step).take(segments) {
        let mean = seg.iter().sum::<f64>() / len as f64;
        for ((b, &x), &w) in buf.iter_mut().zip(seg).zip(&window) {
            *b = (x - mean) * w;
        }
        fft.process(&mut buf, &mut spec)
            .expect("buffers made by the plan have its lengths");
        for (s, c) in sum.iter_mut().zip(&spec) {
            *s += c.norm_sqr();
        }
    }

    let scale = 1.0 / (fs * window_power * segments as f64);
    let nyquist = len.is_multiple_of(2).then_some(len / 2);
    let psd = sum
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let one_sided = if k == 0 || Some(k) == nyquist {
                1.0
            } else {
                2.0
            };
            one_sided * scale * s
        })
        .collect();
    let freqs = (0..sum.len()).map(|k| k as f64 * fs / len as f64).collect();
    Ok(Psd { freqs, psd })
}

/// Averages a PSD in logarithmically spaced frequency bins, for plotting.
///
/// Bin `j` holds the frequencies `10^{j/b} ≤ f < 10^{(j+1)/b}` Hz with
/// `b = bins_per_decade` (edges anchored on the decades, so that curves of different
/// records share their bins). Each non-empty bin gives one point: the arithmetic mean of
/// its densities (of the values, not of their logarithms, so the mean stays an unbiased
/// PSD estimate) at the geometric mean of its frequencies. `f = 0` is skipped, empty
/// bins give no point. Units are those of the input.
///
/// Errors: `bins_per_decade = 0`; `psd.freqs` and `psd.psd` of different lengths, empty,
/// or holding a non-finite value; frequencies negative or not strictly increasing; no
/// frequency above 0.
pub fn log_bin(psd: &Psd, bins_per_decade: usize) -> Result<Psd> {
    if bins_per_decade == 0 {
        return Err(NoiseError::invalid("bins_per_decade", 0, "must be >= 1"));
    }
    finite_data("psd.freqs", &psd.freqs, 1)?;
    finite_data("psd.psd", &psd.psd, 1)?;
    if psd.psd.len() != psd.freqs.len() {
        return Err(NoiseError::invalid(
            "psd.psd",
            format!(
                "{} values for {} frequencies",
                psd.psd.len(),
                psd.freqs.len()
            ),
            "must have one value per frequency",
        ));
    }
    if psd.freqs[0] < 0.0 {
        return Err(NoiseError::invalid(
            "psd.freqs",
            psd.freqs[0],
            "must be >= 0",
        ));
    }
    if let Some(i) = psd.freqs.windows(2).position(|w| w[1] <= w[0]) {
        return Err(NoiseError::invalid(
            "psd.freqs",
            format!(
                "{} after {} at index {}",
                psd.freqs[i + 1],
                psd.freqs[i],
                i + 1
            ),
            "must be strictly increasing",
        ));
    }
    let start = psd.freqs.partition_point(|&f| f <= 0.0);
    at_least("psd.freqs above 0 Hz", psd.freqs.len() - start, 1)?;

    let b = bins_per_decade as f64;
    let bin = |f: f64| (b * f.log10()).floor();
    let (freqs, values) = (&psd.freqs[start..], &psd.psd[start..]);
    let mut out = Psd {
        freqs: Vec::new(),
        psd: Vec::new(),
    };
    // Frequencies ascend, so each bin is one contiguous run.
    let mut first = 0;
    for run in freqs.chunk_by(|&f, &g| bin(f) == bin(g)) {
        let count = run.len() as f64;
        let ln_mean = run.iter().map(|f| f.ln()).sum::<f64>() / count;
        out.freqs.push(ln_mean.exp());
        out.psd
            .push(values[first..first + run.len()].iter().sum::<f64>() / count);
        first += run.len();
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NoiseModel;
    use crate::batch::{self, Method};
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// The deterministic test sequence of the scipy references.
    fn reference_sequence() -> Vec<f64> {
        (0..40)
            .map(|n| {
                let x = f64::from(n);
                (0.9 * x).sin() + 0.05 * x + f64::from((n * 37) % 11) / 11.0
            })
            .collect()
    }

    #[test]
    fn matches_scipy_welch() {
        // Obtained with scipy 1.17.1 / numpy 2.4.6:
        //   n = np.arange(40); x = np.sin(0.9*n) + 0.05*n + ((n*37) % 11)/11
        //   f, p = scipy.signal.welch(x, fs=10.0, window='hann', nperseg=L,
        //            noverlap=L//2, detrend='constant', scaling='density', average='mean')
        // for L = 16 (4 segments, even: Nyquist bin), 9 (7 segments, odd, the last data
        // point unused) and 40 (one segment).
        let x = reference_sequence();
        let cases: [(usize, &[f64]); 3] = [
            (
                16,
                &[
                    0.00664204712933314,
                    0.0482611015177731,
                    0.494320398703772,
                    0.32920996996519736,
                    0.02969603396877107,
                    0.02697610351190088,
                    0.05421533760331641,
                    0.01373870674613467,
                    0.0027437824762988,
                ],
            ),
            (
                9,
                &[
                    0.07773846730086138,
                    0.3468432005623142,
                    0.17315821329898176,
                    0.03807870600986651,
                    0.02021957415909505,
                ],
            ),
            (
                40,
                &[
                    3.5742717523467546e-05,
                    0.3049773818366,
                    0.012529904132444607,
                    0.022036437254044527,
                    0.003927395085338463,
                    0.606471257904103,
                    1.1569646771813842,
                    0.06552797061968313,
                    0.010177432593790791,
                    1.3898368758507343e-05,
                    0.012853858262032222,
                    0.03586047389689058,
                    0.008593983608602123,
                    0.003315256452926512,
                    0.09319254743598558,
                    0.10661401104802176,
                    0.004888036481751883,
                    0.0011016724349323383,
                    0.013546034551050695,
                    0.005024092806140329,
                    5.614755585037867e-05,
                ],
            ),
        ];
        for (len, want) in cases {
            let p = welch(&x, 10.0, Some(len)).unwrap();
            assert_eq!(p.psd.len(), want.len(), "L = {len}");
            for (k, (&got, &w)) in p.psd.iter().zip(want).enumerate() {
                // Round-off of two different FFTs and sums: well below 1e-12 relative
                // except for the tiny bins, so compare against the largest value too.
                assert!(
                    (got - w).abs() < 1e-12 * w.max(1e-3),
                    "L = {len}, bin {k}: {got} vs scipy {w}"
                );
                assert_eq!(p.freqs[k], k as f64 * 10.0 / len as f64);
            }
        }
    }

    #[test]
    fn white_noise_is_flat_at_two_n_squared() {
        // White rate noise of random walk coefficient N: two-sided N², one-sided 2N².
        // Each Welch bin is a mean of K periodograms, each ∝ χ²₂/2 (relative variance 1);
        // half-overlapping Hann segments are correlated by ρ = [Σ w_j w_{j+L/2}]²/[Σ w²]²
        // = (1/6)² = 1/36, so (Welch 1967, eq. 10) the relative variance is
        // (1 + 2ρ(K−1)/K)/K ≈ 1.056/K (scipy, 200 × 125 bins, measured 1.058/K).
        // Every bin but DC, the first (dented by the mean removal) and Nyquist (not
        // doubled, χ²₁) must be within 5 of those sigmas (over 511 bins a 5σ excursion
        // has probability ~3e-4); their mean within 5 σ of a mean over M bins, whose
        // variance Hann's adjacent-bin correlation (4/9 at lag 1) roughly doubles:
        // 2·1.056/(K M) (measured 1.84/(K M)).
        let (n_coef, fs, n, len) = (2e-3, 100.0, 1 << 17, 1024);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
        let x = batch::model(
            &NoiseModel::white(n_coef),
            n,
            fs,
            Method::Spectral,
            &mut rng,
        )
        .unwrap();
        let p = welch(&x, fs, Some(len)).unwrap();
        let k = ((n - len / 2) / (len / 2)) as f64;
        let level = 2.0 * n_coef * n_coef;
        let bins = &p.psd[2..len / 2];
        let sigma = (1.056 / k).sqrt();
        for (i, &s) in bins.iter().enumerate() {
            assert!(rel(s, level) < 5.0 * sigma, "bin {}: {s} vs {level}", i + 2);
        }
        let mean = bins.iter().sum::<f64>() / bins.len() as f64;
        let sigma_mean = (2.0 * 1.056 / (k * bins.len() as f64)).sqrt();
        assert!(
            rel(mean, level) < 5.0 * sigma_mean,
            "mean {mean} vs {level} (tolerance {})",
            5.0 * sigma_mean
        );
    }

    #[test]
    fn parseval() {
        // One segment: Σ P_k Δf is exactly the window-weighted variance of the
        // mean-removed data, Σ (w_j (x_j − x̄))² / Σ w_j² (round-off only).
        let x = reference_sequence();
        let fs = 10.0;
        let p = welch(&x, fs, Some(x.len())).unwrap();
        let df = fs / x.len() as f64;
        let total: f64 = p.psd.iter().map(|s| s * df).sum();
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let l = x.len() as f64;
        let w = |j: usize| 0.5 * (1.0 - (2.0 * PI * j as f64 / l).cos());
        let num: f64 = x
            .iter()
            .enumerate()
            .map(|(j, v)| (w(j) * (v - mean)).powi(2))
            .sum();
        let den: f64 = (0..x.len()).map(|j| w(j).powi(2)).sum();
        assert!(rel(total, num / den) < 1e-12, "{total} vs {}", num / den);

        // White noise: the integral is Σ_j u_j x_j² (up to the per-segment mean removal),
        // a weighted mean with effective weights u_j = Σ_segments w²/Σ w² (Σ u_j = 1);
        // against the plain sample variance the difference Σ (u_j − 1/n) x_j² has
        // relative variance 2(n Σu² − 1)/n for Gaussian data. Here (n = 2¹⁶, default
        // L = 8192, 15 segments) n Σu² = 1.12 (1.056 where segments overlap, more in the
        // two half-segments at the ends): relative std 0.49/√n; 5 of those. And the
        // sample variance itself is within 5 √(2/n) of N² fs.
        let (n_coef, n) = (1e-3, 1 << 16);
        let fs = 200.0;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        let x = batch::model(
            &NoiseModel::white(n_coef),
            n,
            fs,
            Method::Spectral,
            &mut rng,
        )
        .unwrap();
        let p = welch(&x, fs, None).unwrap();
        let df = p.freqs[1];
        let total: f64 = p.psd.iter().map(|s| s * df).sum();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            rel(total, var) < 5.0 * (0.24 / n as f64).sqrt(),
            "{total} vs {var}"
        );
        assert!(rel(var, n_coef * n_coef * fs) < 5.0 * (2.0 / n as f64).sqrt());
    }

    #[test]
    fn sine_peak_integrates_to_half_the_amplitude_squared() {
        // A sine of amplitude A has power A²/2. Density scaling makes the sum over the
        // main lobe of the window spectrum equal that power: exactly (to round-off) for a
        // frequency on a bin (lobe ±1 bin), and for a frequency between bins up to the
        // Hann side-lobe energy outside ±4 bins, 1.4e-5 of the total (scipy: same value).
        let (a, fs, len) = (3.0, 100.0, 1024);
        for (f0, tol) in [(fs * 100.0 / len as f64, 1e-12), (9.8017578125, 3e-5)] {
            let x: Vec<f64> = (0..8 * len)
                .map(|i| a * (2.0 * PI * f0 * i as f64 / fs + 0.3).sin())
                .collect();
            let p = welch(&x, fs, Some(len)).unwrap();
            let peak = p
                .psd
                .iter()
                .enumerate()
                .max_by(|x, y| x.1.total_cmp(y.1))
                .map(|(k, _)| k)
                .unwrap();
            assert_eq!(peak, 100);
            let df = fs / len as f64;
            let power: f64 = p.psd[peak - 4..=peak + 4].iter().map(|s| s * df).sum();
            assert!(rel(power, a * a / 2.0) < tol, "f0 {f0}: {power}");
        }
    }

    #[test]
    fn default_segment_length() {
        assert_eq!(default_nperseg(2), 2);
        assert_eq!(default_nperseg(16), 16);
        assert_eq!(default_nperseg(17), 16);
        assert_eq!(default_nperseg(255), 16);
        assert_eq!(default_nperseg(256), 32);
        assert_eq!(default_nperseg(360_000), 32_768);
        let x = reference_sequence();
        assert_eq!(welch(&x, 1.0, None).unwrap().freqs.len(), 9);
    }

    #[test]
    fn log_bin_averages_values_at_geometric_mean_frequencies() {
        let p = Psd {
            freqs: vec![0.0, 1.0, 2.0, 3.0, 4.0, 20.0, 30.0, 2000.0],
            psd: vec![100.0, 1.0, 2.0, 3.0, 6.0, 10.0, 30.0, 7.0],
        };
        // One bin per decade: [1, 10) holds 1..4, [10, 100) holds 20, 30; [100, 1000) is
        // empty; [1000, 10000) holds 2000. DC is skipped.
        let b = log_bin(&p, 1).unwrap();
        assert_eq!(b.psd, vec![3.0, 20.0, 7.0]);
        let want_f = [24.0f64.powf(0.25), 600.0f64.sqrt(), 2000.0];
        for (got, want) in b.freqs.iter().zip(want_f) {
            assert!(rel(*got, want) < 1e-15, "{got} vs {want}");
        }
        // Ten per decade separate 1, 2, 3, 4 (edges 10^{j/10}: 1, 1.26, 1.58, 1.995,
        // 2.51, 3.16, 3.98, 5.01, …); 1 sits on an edge, in the upper bin.
        let b = log_bin(&p, 10).unwrap();
        assert_eq!(b.psd, vec![1.0, 2.0, 3.0, 6.0, 10.0, 30.0, 7.0]);

        // A flat Welch PSD stays flat and its noise shrinks at high frequency: the last
        // bin (10^{16/10} = 39.8 Hz to 50 Hz) averages M ≈ 420 Welch bins of K = 15
        // segments; as in `white_noise_is_flat_at_two_n_squared` its relative std is
        // √(2·1.056/(K M)) ≈ 1.8 %; 5 of those.
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        let x = batch::model(
            &NoiseModel::white(1.0),
            1 << 15,
            100.0,
            Method::Spectral,
            &mut rng,
        )
        .unwrap();
        let w = welch(&x, 100.0, None).unwrap();
        let b = log_bin(&w, 10).unwrap();
        assert!(b.freqs.windows(2).all(|f| f[1] > f[0]));
        let m = w.freqs.iter().filter(|&&f| f >= 10f64.powf(1.6)).count() as f64;
        let k = ((x.len() - 2048) / 2048) as f64;
        let last = *b.psd.last().unwrap();
        assert!(
            rel(last, 2.0) < 5.0 * (2.0 * 1.056 / (k * m)).sqrt(),
            "{last}"
        );
    }

    #[test]
    fn bad_input_is_named() {
        let x = reference_sequence();
        let e = welch(&[1.0], 1.0, None).unwrap_err();
        assert_eq!(e.to_string(), "data has 1 points: at least 2 needed");
        let e = welch(&[1.0, f64::NAN, 2.0], 1.0, None).unwrap_err();
        assert_eq!(e.to_string(), "data[1] = NaN: data must be finite");
        let e = welch(&x, 0.0, None).unwrap_err();
        assert_eq!(e.to_string(), "fs = 0: must be finite and > 0");
        let e = welch(&x, f64::INFINITY, None).unwrap_err();
        assert_eq!(e.to_string(), "fs = inf: must be finite and > 0");
        for len in [0, 1, 41] {
            let e = welch(&x, 1.0, Some(len)).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!(
                    "nperseg = {len} (data has 40 points): must be >= 2 and <= the number of data points"
                )
            );
        }
        assert!(welch(&x, 1.0, Some(2)).is_ok());

        let good = Psd {
            freqs: vec![0.0, 1.0, 2.0],
            psd: vec![1.0, 1.0, 1.0],
        };
        let e = log_bin(&good, 0).unwrap_err();
        assert_eq!(e.to_string(), "bins_per_decade = 0: must be >= 1");
        let bad = |freqs: Vec<f64>, psd: Vec<f64>| {
            log_bin(&Psd { freqs, psd }, 10).unwrap_err().to_string()
        };
        assert_eq!(
            bad(vec![], vec![]),
            "psd.freqs has 0 points: at least 1 needed"
        );
        assert_eq!(
            bad(vec![1.0, 2.0], vec![1.0]),
            "psd.psd = 1 values for 2 frequencies: must have one value per frequency"
        );
        assert_eq!(
            bad(vec![1.0, 2.0], vec![1.0, f64::NAN]),
            "psd.psd[1] = NaN: data must be finite"
        );
        assert_eq!(
            bad(vec![-1.0, 2.0], vec![1.0, 1.0]),
            "psd.freqs = -1: must be >= 0"
        );
        assert_eq!(
            bad(vec![1.0, 3.0, 2.0], vec![1.0, 1.0, 1.0]),
            "psd.freqs = 2 after 3 at index 2: must be strictly increasing"
        );
        assert_eq!(
            bad(vec![0.0], vec![1.0]),
            "psd.freqs above 0 Hz has 0 points: at least 1 needed"
        );
    }
}
