//! Helpers and reference data shared by the integration tests: relative error and
//! published-digit checks, the NBS14 data sets of NIST SP 1065, and Allan curves
//! (generated or exact) for the identification tests.
#![allow(dead_code)]

use gyroalign_noise::NoiseModel;
use gyroalign_noise::allan::{AllanDeviation, DataType, ONE_SIGMA_CI, Statistic, Taus, oadev};
use gyroalign_noise::batch::{self, Method};
use gyroalign_noise::identify::Estimate;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// Relative error of `a` against `b`.
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// One unit of the last digit of a published decimal literal ("91.22945" → 1e-5,
/// "2.922319e-01" → 1e-7).
pub fn last_digit_unit(published: &str) -> f64 {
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
pub fn check_published(got: f64, published: &str, units: f64, what: &str) {
    let p: f64 = published.parse().unwrap();
    let tol = units * last_digit_unit(published) + 1e-13 * p.abs();
    assert!(
        (got - p).abs() <= tol,
        "{what}: computed {got:.10e}, published {published}, |diff| = {:.3e} > {tol:.3e}",
        (got - p).abs()
    );
}

/// Explicit taus, s.
pub fn list(taus: &[f64]) -> Taus {
    Taus::List(taus.to_vec())
}

/// NBS14 10-point frequency data (NIST SP 1065 p. 107), tau0 = 1 s.
pub const NBS14_10_FREQ: [f64; 9] = [
    892.0, 809.0, 823.0, 798.0, 671.0, 644.0, 883.0, 903.0, 677.0,
];

/// The same as published phase (rounded to 5 decimals; 48.55555 is truncated in the
/// publication and used as is, like the AllanTools test).
pub const NBS14_10_PHASE: [f64; 10] = [
    0.00000, 103.11111, 123.22222, 157.33333, 166.44444, 48.55555, -96.33333, -2.22222, 111.88889,
    0.00000,
];

/// The NBS14 1000-point frequency data: Park–Miller "minimal standard" LCG
/// `n[i+1] = 16807 n[i] mod (2³¹ − 1)`, `n[0] = 1234567890`, `y = n/(2³¹ − 1)`.
pub fn nbs14_1000_ints() -> Vec<u64> {
    let mut n = vec![1_234_567_890u64];
    for i in 0..999 {
        n.push(16807 * n[i] % 2_147_483_647);
    }
    n
}

/// The NBS14 1000-point frequency data, `y = n/(2³¹ − 1)`.
pub fn nbs14_1000() -> Vec<f64> {
    nbs14_1000_ints()
        .into_iter()
        .map(|n| n as f64 / 2_147_483_647.0)
        .collect()
}

// ---------------------------------------------------------------- identification

/// Sample rate of the identification tests, Hz.
pub const FS: f64 = 100.0;

pub fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// OADEV at octave taus of `n` samples of `model` at `fs` Hz.
pub fn curve(model: &NoiseModel, n: usize, fs: f64, method: Method, seed: u64) -> AllanDeviation {
    let x = batch::model(model, n, fs, method, &mut rng(seed)).unwrap();
    oadev(&x, fs, DataType::Rate, &Taus::Octave).unwrap()
}

/// An exact (noise-free) curve of `model` at `taus`, with the given edf.
pub fn exact_curve(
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
        ci: ONE_SIGMA_CI,
        dev_low: devs.clone(),
        dev_high: devs.clone(),
        devs,
        ns: vec![100; k],
        edf: taus.iter().map(|&t| edf(t)).collect(),
        alpha: vec![0; k],
    }
}

pub fn octaves(from: f64, count: usize) -> Vec<f64> {
    (0..count).map(|i| from * 2f64.powi(i as i32)).collect()
}

/// How tolerances on noisy data are set (every identification test on generated noise).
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
pub fn check(what: &str, est: Estimate, truth: f64, inflation: f64, max_tol: f64) {
    let err = rel(est.value, truth);
    let tol = 5.0 * inflation * est.sigma / truth;
    assert!(
        err < tol && tol < max_tol,
        "{what}: {} vs {truth}: relative error {err:.2e}, tolerance {tol:.2e} (max {max_tol})",
        est.value
    );
}
