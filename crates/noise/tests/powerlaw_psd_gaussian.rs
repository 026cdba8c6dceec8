//! Contract: `batch::powerlaw_psd_gaussian` has colorednoise's normalisation — the mean
//! square of a row is, in expectation, `(2 s₀² + 4 Σ' s_k² + 2 s_{n/2}²)/(n² σ²)` with σ
//! colorednoise's `2 √(Σ_{k≥1} w_k²)/n` (docs/noise_generators.md) — its rows are
//! independent draws that a seed pins whatever the thread count, and bad input is named.

use gyroalign_noise::batch::powerlaw_psd_gaussian;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The exact mean and standard deviation of one row's mean square (each Fourier term a
/// scaled χ²: 2s²χ²₁ for the real DC / Nyquist bins, s²χ²₂ doubled for the others).
fn mean_square_law(exponent: f64, n: usize) -> (f64, f64) {
    let bins = n / 2 + 1;
    let f = |k: usize| (k.max(1) as f64 / n as f64).powf(-exponent / 2.0);
    let nyquist = n.is_multiple_of(2);
    let mut w2 = 0.0;
    let (mut mean, mut var) = (0.0, 0.0);
    for k in 0..bins {
        let s2 = f(k) * f(k);
        let real = k == 0 || (nyquist && k == bins - 1);
        if k > 0 {
            w2 += if nyquist && k == bins - 1 {
                s2 / 4.0
            } else {
                s2
            };
        }
        mean += if real { 2.0 * s2 } else { 4.0 * s2 };
        var += if real { 8.0 * s2 * s2 } else { 16.0 * s2 * s2 };
    }
    (mean / (4.0 * w2), var.sqrt() / (4.0 * w2))
}

#[test]
fn the_mean_square_is_colorednoises() {
    let rows = 500;
    for n in [1024, 1023] {
        for exponent in [0.0, 1.0, 2.0] {
            let y = powerlaw_psd_gaussian(
                exponent,
                rows,
                n,
                0.0,
                &mut Xoshiro256PlusPlus::seed_from_u64(3),
            )
            .unwrap();
            let got = y
                .chunks(n)
                .map(|r| r.iter().map(|v| v * v).sum::<f64>() / n as f64)
                .sum::<f64>()
                / rows as f64;
            let (mean, sd) = mean_square_law(exponent, n);
            // 5 standard errors of a mean of `rows` independent rows.
            let tol = 5.0 * sd / (rows as f64).sqrt();
            assert!(
                (got - mean).abs() < tol,
                "n {n} exponent {exponent}: {got} vs {mean} ± {tol}"
            );
        }
    }
    // Brown: the DC term σ leaves out adds 2/(4 π²/6) ≈ 0.30 (Σ 1/k² = π²/6).
    let (brown, _) = mean_square_law(2.0, 1 << 16);
    assert!(
        (brown - (1.0 + 3.0 / std::f64::consts::PI.powi(2))).abs() < 1e-3,
        "{brown}"
    );
}

#[test]
fn rows_differ_and_a_seed_pins_them_whatever_the_threads() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                powerlaw_psd_gaussian(
                    1.5,
                    3,
                    70_000,
                    0.01,
                    &mut Xoshiro256PlusPlus::seed_from_u64(5),
                )
                .unwrap()
            })
    };
    let a = run(1);
    assert_eq!(a, run(3));
    assert_eq!(a.len(), 3 * 70_000);
    assert_ne!(a[..70_000], a[70_000..140_000]);
}

#[test]
fn bad_input_is_named() {
    let mut r = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut err = |e: f64, rows: usize, n: usize, fmin: f64| {
        powerlaw_psd_gaussian(e, rows, n, fmin, &mut r)
            .unwrap_err()
            .to_string()
    };
    assert_eq!(err(f64::NAN, 1, 8, 0.0), "exponent = NaN: must be finite");
    assert_eq!(err(1.0, 1, 8, 0.7), "fmin = 0.7: must be in [0, 0.5]");
    assert_eq!(err(1.0, 1, 8, f64::NAN), "fmin = NaN: must be in [0, 0.5]");
    assert_eq!(err(1.0, 1, 1, 0.0), "size has 1 points: at least 2 needed");
    assert_eq!(err(1.0, 0, 8, 0.0), "rows has 0 points: at least 1 needed");
}
