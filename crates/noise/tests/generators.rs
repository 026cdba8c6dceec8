//! Every generator, batch and streaming, against its definition: PSD slope, Allan slope,
//! paper eq. 5, streaming ≡ batch over the streaming band, Gauss–Markov invariance to the
//! sample rate, and golden values for fixed seeds.
//!
//! Tolerances are statistical and stated where they are used. All seeds are fixed, so
//! the tests are deterministic; the tolerances are set so that they would also hold for
//! almost every other seed (4σ or more).

use gyroalign_noise::allan::{AllanDeviation, DataType, Taus, oadev};
use gyroalign_noise::batch::{self, Method};
use gyroalign_noise::psd::{Psd, log_bin, welch};
use gyroalign_noise::stream::{NoiseStream, Term};
use gyroalign_noise::{Color, GaussMarkov, NoiseModel, PowerLaw, allan_variance_from_psd};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::f64::consts::PI;

const FS: f64 = 100.0;

fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

fn stream_samples(pl: &PowerLaw, n: usize, seed: u64) -> Vec<f64> {
    let mut r = rng(seed);
    let mut t = Term::power_law(pl, FS, 1e-4, &mut r).unwrap();
    (0..n).map(|_| t.next(&mut r)).collect()
}

/// Least-squares slope and its standard error of `y` on `x`.
fn slope(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let b = sxy / sxx;
    let resid: f64 = x
        .iter()
        .zip(y)
        .map(|(a, c)| (c - my - b * (a - mx)).powi(2))
        .sum();
    (b, (resid / (n - 2.0) / sxx).sqrt())
}

/// Slope of log S against log f of a log-binned Welch PSD over `[f_lo, f_hi]`.
fn psd_slope(x: &[f64], nperseg: usize, f_lo: f64, f_hi: f64) -> f64 {
    let p = log_bin(&welch(x, FS, Some(nperseg)).unwrap(), 10).unwrap();
    let (lf, ls): (Vec<f64>, Vec<f64>) = p
        .freqs
        .iter()
        .zip(&p.psd)
        .filter(|(f, _)| **f >= f_lo && **f <= f_hi)
        .map(|(f, s)| (f.ln(), s.ln()))
        .unzip();
    assert!(lf.len() >= 8, "too few bins in [{f_lo}, {f_hi}]");
    slope(&lf, &ls).0
}

#[test]
fn psd_slopes_of_every_colour_batch_and_streaming() {
    // 2^20 samples, Welch segments of 2^13: 255 segments, so each Welch bin has a
    // relative error ≈ 1/√(255/1.16) ≈ 7 %, and the log-binned slope over 2–3 decades
    // is good to ≈ 0.01. The tolerance ±0.1 is therefore ≥ 10σ of the estimator:
    // a miss is a real error, not chance.
    let n = 1 << 20;
    let nperseg = 1 << 13;
    let f_lo = 8.0 * FS / nperseg as f64; // clear of the window's main lobe at DC
    for (i, color) in Color::ALL.into_iter().enumerate() {
        let alpha = f64::from(color.alpha());
        let pl = PowerLaw::new(color, 1.0).unwrap();
        // Batch spectral: the continuous law up to Nyquist.
        let x = batch::power_law(&pl, n, FS, Method::Spectral, &mut rng(10 + i as u64)).unwrap();
        let s = psd_slope(&x, nperseg, f_lo, 0.45 * FS);
        assert!((s - alpha).abs() < 0.1, "{color} spectral slope {s}");
        // Batch fractional difference and streaming: the discrete law, which follows
        // f^α to 5 % (0.02 in slope) below fs/8 (module docs of `stream`).
        let x = batch::power_law(
            &pl,
            n,
            FS,
            Method::FractionalDifference,
            &mut rng(20 + i as u64),
        )
        .unwrap();
        let s = psd_slope(&x, nperseg, f_lo, FS / 8.0);
        assert!(
            (s - alpha).abs() < 0.1,
            "{color} fractional-difference slope {s}"
        );
        let x = stream_samples(&pl, n, 30 + i as u64);
        let s = psd_slope(&x, nperseg, f_lo, FS / 8.0);
        assert!((s - alpha).abs() < 0.1, "{color} streaming slope {s}");
    }
}

/// Slope of log σ against log τ of an OADEV over `[t_lo, t_hi]`.
fn allan_slope(a: &AllanDeviation, t_lo: f64, t_hi: f64) -> f64 {
    let (lt, ld): (Vec<f64>, Vec<f64>) = a
        .taus
        .iter()
        .zip(&a.devs)
        .filter(|(t, _)| **t >= t_lo && **t <= t_hi)
        .map(|(t, d)| (t.ln(), d.ln()))
        .unzip();
    assert!(lt.len() >= 4, "too few taus in [{t_lo}, {t_hi}]");
    slope(&lt, &ld).0
}

#[test]
fn allan_slopes_of_every_term() {
    // SPEC §2 table: violet −1, blue ≈ −1, white −1/2, pink 0, red +1/2, ramp +1.
    // Fitted over τ ∈ [0.05, 20] s on 2^21 samples (5.8 h): the longest τ has
    // edf > 400 for every noise type, so each σ is good to < 4 % and the slope over
    // 2.6 decades to ≈ 0.02. Tolerance 0.1 (5σ). Blue's local slope is not −1 but
    // −1 + 3/(2(1.038 + 3 ln 2πf_hτ)) (NIST SP 1065 Table 6) ≈ −0.92 here: compared to
    // the model's own slope over the same taus.
    let n = 1 << 21;
    for (i, color) in Color::ALL.into_iter().enumerate() {
        let pl = PowerLaw::new(color, 1.0).unwrap();
        let want = {
            let m = |t: f64| pl.allan_variance(t, FS).sqrt().ln();
            (m(20.0) - m(0.05)) / (20.0f64.ln() - 0.05f64.ln())
        };
        for (method, label) in [(Some(Method::Spectral), "spectral"), (None, "streaming")] {
            let x = match method {
                Some(m) => batch::power_law(&pl, n, FS, m, &mut rng(40 + i as u64)).unwrap(),
                None => stream_samples(&pl, n, 50 + i as u64),
            };
            let a = oadev(&x, FS, DataType::Rate, &Taus::Octave).unwrap();
            let s = allan_slope(&a, 0.05, 20.0);
            assert!(
                (s - want).abs() < 0.1,
                "{color} {label}: Allan slope {s}, model {want} (table {})",
                color.allan_slope()
            );
        }
    }
    // Rate ramp: +1 exactly (deterministic), from the batch model.
    let ramp = NoiseModel {
        rate_ramp: 1e-3,
        ..NoiseModel::none()
    };
    let x = batch::model(&ramp, 100_000, FS, Method::Spectral, &mut rng(60)).unwrap();
    let a = oadev(&x, FS, DataType::Rate, &Taus::Octave).unwrap();
    let s = allan_slope(&a, 0.05, 100.0);
    assert!((s - 1.0).abs() < 1e-6, "ramp slope {s}");
}

#[test]
fn paper_eq5_allan_variance_of_generated_data_equals_the_integral_of_its_psd() {
    // Spectral batch data have PSD S₁ = h f^α exactly on [fs/M, fs/2] and nothing below:
    // eq. 5 (with the kernel of sampled data, see `allan_variance_from_psd`) over that
    // band must equal the OADEV of the data. Four realisations are averaged; tolerance
    // 5 × √(2/Σedf) relative in the variance (the estimates of one realisation at one τ
    // have relative std √(2/edf)).
    let n = 1 << 18;
    let m_fft = batch::fast_len(2 * n) as f64;
    for (i, color) in Color::ALL.into_iter().enumerate() {
        let pl = PowerLaw::new(color, 1.0).unwrap();
        let taus = Taus::List(vec![0.02, 0.1, 1.0, 10.0]);
        let mut sum = [0.0; 4];
        let mut edf = [0.0; 4];
        for k in 0..4 {
            let x = batch::power_law(
                &pl,
                n,
                FS,
                Method::Spectral,
                &mut rng(70 + 10 * i as u64 + k),
            )
            .unwrap();
            let a = oadev(&x, FS, DataType::Rate, &taus).unwrap();
            for j in 0..4 {
                sum[j] += a.devs[j].powi(2) / 4.0;
                edf[j] += a.edf[j];
            }
        }
        for (j, tau) in [0.02, 0.1, 1.0, 10.0].into_iter().enumerate() {
            let model = allan_variance_from_psd(
                |f| pl.psd_two_sided(f),
                tau,
                FS / m_fft,
                FS / 2.0,
                Some(1.0 / FS),
            )
            .unwrap();
            let tol = 5.0 * (2.0 / edf[j]).sqrt();
            let rel = sum[j] / model - 1.0;
            assert!(
                rel.abs() < tol,
                "{color} tau {tau}: data {} eq5 {model} rel {rel} tol {tol}",
                sum[j]
            );
        }
    }
}

/// Mean of the log-binned PSD ratio a/b over `[f_lo, f_hi]`, and the number of Welch
/// bins it averages.
fn psd_ratio(a: &Psd, b: &Psd, f_lo: f64, f_hi: f64) -> (f64, usize) {
    let mut s = 0.0;
    let mut k = 0;
    for ((f, x), y) in a.freqs.iter().zip(&a.psd).zip(&b.psd) {
        if *f >= f_lo && *f <= f_hi {
            s += x / y;
            k += 1;
        }
    }
    (s / k as f64, k)
}

#[test]
fn streaming_and_batch_agree_in_psd_over_the_streaming_band() {
    // The streaming form and the batch fractional-difference form realise the same
    // discrete law: their Welch PSDs must agree everywhere above 5 f_low; against the
    // continuous spectral batch they agree below fs/8 to the sinc factor (≤ 5 %).
    // Compared per octave: each octave averages ≥ 50 Welch bins of 255 segments each,
    // relative std of the ratio ≤ √2 · 7 %/√50 ≈ 1.4 %; tolerance 6 % (4σ), plus the
    // sinc^α bias where it applies.
    let n = 1 << 20;
    let nperseg = 1 << 13;
    for (i, color) in Color::ALL.into_iter().enumerate() {
        let pl = PowerLaw::new(color, 1.0).unwrap();
        let st = welch(&stream_samples(&pl, n, 80 + i as u64), FS, Some(nperseg)).unwrap();
        let fd = welch(
            &batch::power_law(
                &pl,
                n,
                FS,
                Method::FractionalDifference,
                &mut rng(90 + i as u64),
            )
            .unwrap(),
            FS,
            Some(nperseg),
        )
        .unwrap();
        let sp = welch(
            &batch::power_law(&pl, n, FS, Method::Spectral, &mut rng(100 + i as u64)).unwrap(),
            FS,
            Some(nperseg),
        )
        .unwrap();
        let mut f = 50.0 * FS / nperseg as f64;
        while 2.0 * f <= FS / 2.0 {
            let (r, k) = psd_ratio(&st, &fd, f, 2.0 * f);
            assert!(k >= 50);
            assert!(
                (r - 1.0).abs() < 0.06,
                "{color} stream/fracdiff [{f}, {}] Hz: {r}",
                2.0 * f
            );
            if 2.0 * f <= FS / 8.0 {
                let (r, _) = psd_ratio(&st, &sp, f, 2.0 * f);
                let sinc = ((PI * 2.0 * f / FS).sin() / (PI * 2.0 * f / FS)).powi(color.alpha());
                let bias = (sinc - 1.0).abs();
                assert!(
                    (r - 1.0).abs() < 0.06 + bias,
                    "{color} stream/spectral [{f}, {}] Hz: {r}",
                    2.0 * f
                );
            }
            f *= 2.0;
        }
    }
}

#[test]
fn gauss_markov_statistics_do_not_depend_on_the_sample_rate() {
    // σ = 1, T_c = 0.5 s over 20 000 s at 10 Hz, 100 Hz and 1 kHz. The sample variance of
    // an exponentially correlated process over a span S has relative std ≈ √(2T_c/S)
    // = 0.7 %, the lag-τ autocorrelation estimate a similar std: tolerance 3 % (> 4σ).
    // A naive Euler discretisation (q = σ√(2T/T_c)) would be 10 % off at 10 Hz.
    let gm = GaussMarkov {
        sigma: 1.0,
        correlation_time: 0.5,
    };
    let span = 20_000.0;
    for (i, fs) in [10.0, 100.0, 1000.0].into_iter().enumerate() {
        let n = (span * fs) as usize;
        let mut r = rng(110 + i as u64);
        let mut t = Term::gauss_markov(&gm, fs, &mut r).unwrap();
        let x: Vec<f64> = (0..n).map(|_| t.next(&mut r)).collect();
        let mean = x.iter().sum::<f64>() / n as f64;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        assert!((var - 1.0).abs() < 0.03, "fs {fs}: variance {var}");
        let lag = (0.5 * fs) as usize; // τ = T_c: ρ = e^{−1}
        let acf = x
            .iter()
            .zip(&x[lag..])
            .map(|(a, b)| (a - mean) * (b - mean))
            .sum::<f64>()
            / (n - lag) as f64
            / var;
        assert!(
            (acf - (-1.0f64).exp()).abs() < 0.03,
            "fs {fs}: acf(T_c) {acf}"
        );
        // And its Allan deviation matches the closed form at τ = T_c, 10 T_c.
        let a = oadev(&x, fs, DataType::Rate, &Taus::List(vec![0.5, 5.0])).unwrap();
        for (j, tau) in [0.5, 5.0].into_iter().enumerate() {
            let want = gm.allan_variance(tau).sqrt();
            let tol = 5.0 / (2.0 * a.edf[j]).sqrt();
            assert!(
                (a.devs[j] / want - 1.0).abs() < tol,
                "fs {fs} tau {tau}: {} vs {want}",
                a.devs[j]
            );
        }
    }
}

#[test]
fn golden_values_pin_the_generators() {
    // A silent change in a generator, in the order of draws or in rand/rand_distr shows
    // here. Values printed once by this test from seed 2024 (run it with
    // GYROALIGN_PRINT_GOLDEN=1 to see them); relative 1e-12 allows an ulp of libm's
    // exp/powf and rustfft's run-time choice of SIMD kernels across machines, nothing more.
    let model = NoiseModel {
        quantization: 1e-6,
        random_walk: 1e-5,
        bias_instability: 1e-6,
        rate_random_walk: 1e-7,
        rate_ramp: 1e-8,
        flicker_angle: 1e-12,
        gauss_markov: vec![GaussMarkov {
            sigma: 1e-6,
            correlation_time: 10.0,
        }],
        ..NoiseModel::none()
    };
    let mut r = rng(2024);
    let mut s = NoiseStream::new(&model, FS, &mut r).unwrap();
    let got: Vec<f64> = (0..4).map(|_| s.next(&mut r)).collect();
    let spectral = batch::model(&model, 8, FS, Method::Spectral, &mut rng(2024)).unwrap();
    let fracdiff =
        batch::model(&model, 8, FS, Method::FractionalDifference, &mut rng(2024)).unwrap();
    let golden_stream: [f64; 4] = GOLDEN_STREAM;
    let golden_spectral: [f64; 3] = GOLDEN_SPECTRAL;
    let golden_fracdiff: [f64; 3] = GOLDEN_FRACDIFF;
    let check = |name: &str, got: &[f64], want: &[f64]| {
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                ((g - w) / w).abs() < 1e-12,
                "{name}[{k}] = {g:e}, pinned {w:e}"
            );
        }
    };
    if std::env::var_os("GYROALIGN_PRINT_GOLDEN").is_some() {
        eprintln!("stream {got:?}\nspectral {spectral:?}\nfracdiff {fracdiff:?}");
    }
    check("stream", &got, &golden_stream);
    check("spectral", &spectral, &golden_spectral);
    check("fracdiff", &fracdiff, &golden_fracdiff);
}

const GOLDEN_STREAM: [f64; 4] = [
    -0.00014879391021046666,
    0.00017398604199126832,
    -0.00016340081234603938,
    6.326122235564928e-5,
];
const GOLDEN_SPECTRAL: [f64; 3] = [
    0.00029476407448303366,
    -0.00012797976275213306,
    -0.0001157617568102152,
];
const GOLDEN_FRACDIFF: [f64; 3] = [
    -9.94137285022997e-5,
    9.110208155146428e-5,
    6.767005657447824e-5,
];
