//! Batch noise generators: N samples at once, through a real FFT.
//!
//! Two methods for the power laws ([`Method`]):
//!
//! * [`Method::Spectral`] (default) — Timmer & König 1995 (A&A 300, 707): Gaussian Fourier
//!   coefficients of variance `S₁(f_k) Δf` on `f_k = k fs/M`, inverse real FFT, the first
//!   `N` of `M ≥ 2N` samples: the **continuous** law `h f^α` exactly at every grid
//!   frequency up to `fs/2`, no power below `f_min = fs/M ≤ fs/(2N)`, not periodic.
//! * [`Method::FractionalDifference`] — Kasdin & Walter 1992 (IEEE FCS): white noise
//!   convolved with the impulse response of `(1 − z⁻¹)^{−α/2}`: the **discrete** law
//!   `h (sin(πfT)/(πT))^α` of [`crate::stream`], started from rest at `k = 0`.
//!
//! The two agree for `f ≪ fs`; at Nyquist they differ by up to `(π/2)^α`. To simulate a
//! sensor from its IEEE Std 952 coefficients use the fractional difference (exactly
//! `σ²(τ) = 3Q²/τ²` for quantization; spectral violet data give `2 ln 2` times that), for
//! an exact continuous `h f^α` (PyPI `colorednoise`'s) the spectral method.
//!
//! Gauss–Markov terms use their exact recursion started stationary, the ramp is `±R·kT`.
//! A seed pins the output whatever the thread count (blocks of 2¹⁶ draws, each from its
//! own Xoshiro256++ seeded from the caller's RNG); FFT plans are kept per length.
//! [`powerlaw_psd_gaussian`] is PyPI `colorednoise`'s call: unit-variance `S ∝ f^−β`,
//! periodic, with its grid, `fmin` rule and normalisation.
//!
//! Methods, the choice between them, and the seeding in full: `docs/noise_generators.md`.

use crate::error::{NoiseError, Result, at_least, positive};
use crate::gauss::gauss;
use crate::model::NoiseModel;
use crate::powerlaw::{Color, PowerLaw};
use crate::stream::Term;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use realfft::RealFftPlanner;
use realfft::num_complex::Complex;
use std::f64::consts::PI;
use std::sync::{Mutex, OnceLock};

/// How a batch power law is synthesised (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Timmer & König: exact continuous power law on the FFT grid.
    #[default]
    Spectral,
    /// Kasdin & Walter: exact discrete power law, from rest.
    FractionalDifference,
}

/// Smallest `2^a 3^b 5^c ≥ n` (FFT sizes rustfft handles fastest).
pub fn fast_len(n: usize) -> usize {
    let mut best = usize::MAX;
    let mut p5 = 1usize;
    while p5 < best {
        let mut p35 = p5;
        while p35 < best {
            let mut m = p35;
            while m < n {
                m *= 2;
            }
            best = best.min(m);
            p35 = match p35.checked_mul(3) {
                Some(v) => v,
                None => break,
            };
        }
        p5 = match p5.checked_mul(5) {
            Some(v) => v,
            None => break,
        };
    }
    best
}

/// Block length of the parallel Gaussian draws.
const BLOCK: usize = 1 << 16;

/// `n` standard normals, drawn in parallel blocks seeded in order from `rng` (module docs).
fn gauss_vec<R: Rng + ?Sized>(n: usize, rng: &mut R) -> Vec<f64> {
    let seeds: Vec<u64> = (0..n.div_ceil(BLOCK)).map(|_| rng.next_u64()).collect();
    let mut out = vec![0.0; n];
    out.par_chunks_mut(BLOCK)
        .zip(seeds)
        .for_each(|(block, seed)| {
            let mut r = Xoshiro256PlusPlus::seed_from_u64(seed);
            for v in block {
                *v = gauss(&mut r);
            }
        });
    out
}

/// The process-wide real FFT planner: plans are made once per length.
fn planner() -> std::sync::MutexGuard<'static, RealFftPlanner<f64>> {
    static PLANNER: OnceLock<Mutex<RealFftPlanner<f64>>> = OnceLock::new();
    PLANNER
        .get_or_init(|| Mutex::new(RealFftPlanner::new()))
        .lock()
        // A panic elsewhere cannot leave a planner half-updated in a way that matters:
        // it only caches plans.
        .unwrap_or_else(|e| e.into_inner())
}

/// `n` samples of power law `pl` at sample rate `fs` (Hz) by `method`.
///
/// Units: `pl` is one-sided (`S₁(f) = h f^α`, unit²/Hz); the output is in unit.
///
/// ```
/// use gyroalign_noise::{PowerLaw, batch::{power_law, Method}};
/// use rand::SeedableRng;
/// let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(1);
/// let pink = PowerLaw::bias_instability(1e-5).unwrap();
/// let x = power_law(&pink, 4096, 100.0, Method::Spectral, &mut rng).unwrap();
/// assert_eq!(x.len(), 4096);
/// ```
pub fn power_law<R: Rng + ?Sized>(
    pl: &PowerLaw,
    n: usize,
    fs: f64,
    method: Method,
    rng: &mut R,
) -> Result<Vec<f64>> {
    at_least("n", n, 1)?;
    let fs = positive("fs", fs)?;
    if pl.h() == 0.0 {
        return Ok(vec![0.0; n]);
    }
    Ok(match method {
        Method::Spectral => spectral(pl, n, fs, rng),
        Method::FractionalDifference => fractional_difference(pl, n, fs, rng),
    })
}

fn spectral<R: Rng + ?Sized>(pl: &PowerLaw, n: usize, fs: f64, rng: &mut R) -> Vec<f64> {
    let m = fast_len(2 * n).max(2);
    let df = fs / m as f64;
    let half = m / 2;
    // x_t = Σ_k X_k e^{2πikt/M} (unnormalised inverse): a bin 0 < k < M/2 adds variance
    // 4 s_k² when Re, Im ~ N(0, s_k²); want S₁(f_k) Δf. The Nyquist bin (even M) is real
    // and alone: variance S₁ Δf / 2.
    let w = gauss_vec(2 * half, rng);
    let nyquist = m.is_multiple_of(2);
    let mut spec: Vec<Complex<f64>> = vec![Complex::new(0.0, 0.0); half + 1];
    spec[1..].par_iter_mut().enumerate().for_each(|(i, c)| {
        let k = i + 1;
        let var = pl.psd_one_sided(k as f64 * df) * df;
        *c = if k == half && nyquist {
            Complex::new(w[2 * i] * (var / 2.0).sqrt(), 0.0)
        } else {
            let s = var.sqrt() / 2.0;
            Complex::new(w[2 * i] * s, w[2 * i + 1] * s)
        };
    });
    let ifft = planner().plan_fft_inverse(m);
    let mut out = ifft.make_output_vec();
    ifft.process(&mut spec, &mut out)
        .expect("spectrum built with the plan's length and real DC/Nyquist bins");
    out.truncate(n);
    out
}

/// `rows` independent series of `n` samples each (row after row) with PSD `S(f) ∝ f^−β`
/// (`β = exponent`; 1 is pink), `f` in cycles per sample: PyPI `colorednoise` 2's
/// `powerlaw_psd_gaussian` (Timmer & König 1995) in distribution.
///
/// Its rules: Fourier amplitudes `f_k^{−β/2}` on `f_k = k/n`, `k = 0..=n/2` (periodic), the
/// ones below `max(fmin, 1/n)` set to that of the first grid frequency at or above it (a
/// flat PSD below `fmin`), real DC and (even `n`) Nyquist coefficients of doubled
/// variance, the output divided by colorednoise's theoretical standard deviation
/// `σ = 2 √(Σ_{k≥1} w_k²)/n` (`w_k` the amplitudes, the Nyquist one halved for even `n`).
/// One difference: when no grid frequency reaches `fmin` (`fmin = 0.5`, odd `n`) the
/// output is white, as its docs say, where colorednoise returns infinities.
/// `n ≥ 2`, `rows ≥ 1`, `exponent` finite, `fmin` in `[0, 0.5]`. Derivation:
/// `docs/noise_generators.md`.
pub fn powerlaw_psd_gaussian<R: Rng + ?Sized>(
    exponent: f64,
    rows: usize,
    n: usize,
    fmin: f64,
    rng: &mut R,
) -> Result<Vec<f64>> {
    if !exponent.is_finite() {
        return Err(NoiseError::invalid("exponent", exponent, "must be finite"));
    }
    if !(0.0..=0.5).contains(&fmin) {
        return Err(NoiseError::invalid("fmin", fmin, "must be in [0, 0.5]"));
    }
    at_least("size", n, 2)?;
    at_least("rows", rows, 1)?;
    let scale = unit_amplitudes(exponent, n, fmin);
    let bins = scale.len();
    let w = gauss_vec(rows * 2 * bins, rng);
    let ifft = planner().plan_fft_inverse(n);
    let mut out = vec![0.0; rows * n];
    out.par_chunks_mut(n)
        .zip(w.par_chunks(2 * bins))
        .for_each(|(row, w)| {
            let mut spec: Vec<Complex<f64>> = scale
                .iter()
                .enumerate()
                .map(|(k, s)| Complex::new(w[2 * k] * s, w[2 * k + 1] * s))
                .collect();
            // colorednoise: real DC (and even-n Nyquist) coefficients, their real part × √2.
            let real_bins: &[usize] = if n.is_multiple_of(2) {
                &[0, bins - 1]
            } else {
                &[0]
            };
            for &k in real_bins {
                spec[k] = Complex::new(w[2 * k] * scale[k] * std::f64::consts::SQRT_2, 0.0);
            }
            ifft.process(&mut spec, row)
                .expect("spectrum built with the plan's length and real DC/Nyquist bins");
        });
    Ok(out)
}

/// The amplitudes `f_k^{−β/2}` of [`powerlaw_psd_gaussian`] (clamped below `fmin`) times
/// `1/(n σ)`, so that the unnormalised inverse FFT gives colorednoise's unit scale.
fn unit_amplitudes(exponent: f64, n: usize, fmin: f64) -> Vec<f64> {
    let bins = n / 2 + 1;
    let fmin = fmin.max(1.0 / n as f64);
    // The first grid frequency at or above fmin (the last one when none reaches it).
    let first = (0..bins)
        .find(|&k| k as f64 / n as f64 >= fmin)
        .unwrap_or(bins - 1);
    let f_floor = first as f64 / n as f64;
    // In logarithms, shifted to a largest amplitude of 1: σ scales out, so any finite
    // exponent works without overflow.
    let log_amp: Vec<f64> = (0..bins)
        .map(|k| -exponent / 2.0 * (k as f64 / n as f64).max(f_floor).ln())
        .collect();
    let top = log_amp.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut amp: Vec<f64> = log_amp.iter().map(|l| (l - top).exp()).collect();
    let nyquist_weight = if n.is_multiple_of(2) { 0.5 } else { 1.0 };
    let sum_w2: f64 = amp[1..bins - 1].iter().map(|a| a * a).sum::<f64>()
        + (amp[bins - 1] * nyquist_weight).powi(2);
    // y = irfft(s)/σ with numpy's irfft = (1/n)·(unnormalised inverse), σ = 2√(Σw²)/n.
    let k = 1.0 / (2.0 * sum_w2.sqrt());
    amp.iter_mut().for_each(|a| *a *= k);
    amp
}

fn fractional_difference<R: Rng + ?Sized>(
    pl: &PowerLaw,
    n: usize,
    fs: f64,
    rng: &mut R,
) -> Vec<f64> {
    let alpha = f64::from(pl.alpha());
    // Same scale as the streaming form: c² = h fs^{α+1}/(2 (2π)^α).
    let c = (pl.h() * fs.powf(alpha + 1.0) / (2.0 * (2.0 * PI).powf(alpha))).sqrt();
    let w = gauss_vec(n, rng);
    match pl.color() {
        // The three exact integer cases need no FFT.
        Color::White => w.into_iter().map(|v| c * v).collect(),
        Color::Red => {
            let mut acc = 0.0;
            w.into_iter()
                .map(|v| {
                    acc += c * v;
                    acc
                })
                .collect()
        }
        Color::Violet => {
            let mut prev = 0.0;
            w.into_iter()
                .map(|v| {
                    let y = c * (v - prev);
                    prev = v;
                    y
                })
                .collect()
        }
        Color::Pink | Color::Blue => {
            let mut h = vec![0.0; n];
            h[0] = 1.0;
            for k in 1..n {
                h[k] = h[k - 1] * (k as f64 - 1.0 - alpha / 2.0) / k as f64;
            }
            convolve_prefix(&w, &h).into_iter().map(|v| c * v).collect()
        }
    }
}

/// The first `a.len()` samples of the linear convolution of `a` and `b` (same length).
fn convolve_prefix(a: &[f64], b: &[f64]) -> Vec<f64> {
    let n = a.len();
    let m = fast_len(2 * n);
    let (fwd, inv) = {
        let mut p = planner();
        (p.plan_fft_forward(m), p.plan_fft_inverse(m))
    };
    let spectrum = |x: &[f64]| {
        let mut buf = vec![0.0; m];
        buf[..n].copy_from_slice(x);
        let mut s = fwd.make_output_vec();
        fwd.process(&mut buf, &mut s)
            .expect("buffers sized by the plan");
        s
    };
    let sa = spectrum(a);
    let sb = spectrum(b);
    let mut prod: Vec<Complex<f64>> = sa.iter().zip(&sb).map(|(x, y)| x * y / m as f64).collect();
    // Round-off leaves tiny imaginary parts in the DC and Nyquist bins; they must be 0.
    prod[0].im = 0.0;
    if let Some(last) = prod.last_mut() {
        last.im = 0.0;
    }
    let mut out = inv.make_output_vec();
    inv.process(&mut prod, &mut out)
        .expect("buffers sized by the plan");
    out.truncate(n);
    out
}

/// `n` samples of a whole [`NoiseModel`] at `fs` (Hz): the sum of its terms, power laws by
/// `method`, drawn in the order quantization, blue, white, pink, red, ramp, Gauss–Markov.
pub fn model<R: Rng + ?Sized>(
    model: &NoiseModel,
    n: usize,
    fs: f64,
    method: Method,
    rng: &mut R,
) -> Result<Vec<f64>> {
    model.validate()?;
    at_least("n", n, 1)?;
    let fs = positive("fs", fs)?;
    let mut out = vec![0.0; n];
    for pl in model.power_laws(fs) {
        let x = power_law(&pl, n, fs, method, rng)?;
        out.iter_mut().zip(x).for_each(|(o, v)| *o += v);
    }
    let mut add_stream = |mut t: Term, rng: &mut R| {
        for o in out.iter_mut() {
            *o += t.next(rng);
        }
    };
    if model.rate_ramp > 0.0 {
        let t = Term::ramp(model.rate_ramp, fs, rng)?;
        add_stream(t, rng);
    }
    for gm in model.gauss_markov.iter().filter(|g| g.sigma > 0.0) {
        let t = Term::gauss_markov(gm, fs, rng)?;
        add_stream(t, rng);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_xoshiro::Xoshiro256PlusPlus;

    #[test]
    fn fast_len_is_smallest_5_smooth() {
        assert_eq!(fast_len(1), 1);
        assert_eq!(fast_len(7), 8);
        assert_eq!(fast_len(11), 12);
        assert_eq!(fast_len(2_000_000), 2_000_000);
        assert_eq!(fast_len(2_000_001), 2_025_000);
        for n in 1..2000usize {
            let m = fast_len(n);
            let mut r = m;
            for p in [2, 3, 5] {
                while r.is_multiple_of(p) {
                    r /= p;
                }
            }
            assert_eq!(r, 1, "{m} not 5-smooth");
            assert!(
                m >= n
                    && (n..m).all(|k| {
                        let mut r = k;
                        for p in [2, 3, 5] {
                            while r.is_multiple_of(p) {
                                r /= p;
                            }
                        }
                        r != 1
                    })
            );
        }
    }

    #[test]
    fn fractional_difference_is_the_exact_integer_recursions() {
        // The same draws (same seed) give white w, red Σw and violet w_k − w_{k−1}, each
        // at its own scale c² = h fs^{α+1}/(2 (2π)^α) — the streaming recursions.
        let (fs, n) = (100.0, 200_000);
        let draw = |c: Color| {
            let pl = PowerLaw::new(c, 1.0).unwrap();
            let x = power_law(
                &pl,
                n,
                fs,
                Method::FractionalDifference,
                &mut Xoshiro256PlusPlus::seed_from_u64(9),
            )
            .unwrap();
            let alpha = f64::from(c.alpha());
            let scale = (fs.powf(alpha + 1.0) / (2.0 * (2.0 * PI).powf(alpha))).sqrt();
            x.into_iter().map(|v| v / scale).collect::<Vec<f64>>()
        };
        let w = draw(Color::White);
        let red = draw(Color::Red);
        let violet = draw(Color::Violet);
        let mut acc = 0.0;
        for k in 0..n {
            acc += w[k];
            assert!((red[k] - acc).abs() < 1e-9 * (1.0 + acc.abs()), "red {k}");
            let prev = if k == 0 { 0.0 } else { w[k - 1] };
            assert!((violet[k] - (w[k] - prev)).abs() < 1e-12, "violet {k}");
        }
    }

    #[test]
    fn draws_do_not_depend_on_the_thread_count() {
        let pl = PowerLaw::new(Color::Pink, 1.0).unwrap();
        let run = |threads: usize, method: Method| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    power_law(
                        &pl,
                        300_000,
                        100.0,
                        method,
                        &mut Xoshiro256PlusPlus::seed_from_u64(4),
                    )
                    .unwrap()
                })
        };
        for method in [Method::Spectral, Method::FractionalDifference] {
            assert_eq!(run(1, method), run(3, method), "{method:?}");
        }
    }

    #[test]
    fn kasdin_pink_impulse_response_is_the_binomial_series() {
        // (1 − z⁻¹)^{−1/2} = Σ C(2k,k)/4^k z^{−k}: 1, 1/2, 3/8, 5/16, 35/128.
        let a = [1.0, 0.0, 0.0, 0.0, 0.0];
        let mut h = [0.0; 5];
        h[0] = 1.0;
        for k in 1..5 {
            h[k] = h[k - 1] * (k as f64 - 1.0 + 0.5) / k as f64;
        }
        let y = convolve_prefix(&a, &h);
        for (got, want) in y.iter().zip([1.0, 0.5, 0.375, 0.3125, 35.0 / 128.0]) {
            assert!((got - want).abs() < 1e-15);
        }
    }

    #[test]
    fn bad_input_is_named() {
        let pl = PowerLaw::random_walk(1.0).unwrap();
        let mut r = Xoshiro256PlusPlus::seed_from_u64(1);
        let e = power_law(&pl, 0, 100.0, Method::Spectral, &mut r).unwrap_err();
        assert_eq!(e.to_string(), "n has 0 points: at least 1 needed");
        let e = power_law(&pl, 10, -1.0, Method::Spectral, &mut r).unwrap_err();
        assert_eq!(e.to_string(), "fs = -1: must be finite and > 0");
        let m = NoiseModel {
            random_walk: f64::NAN,
            ..NoiseModel::none()
        };
        let e = model(&m, 10, 100.0, Method::Spectral, &mut r).unwrap_err();
        assert_eq!(e.to_string(), "random_walk = NaN: must be finite and >= 0");
    }
}
