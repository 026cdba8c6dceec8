//! Contract: the five-term IEEE Std 952 fit recovers each term alone, and the common
//! N + B + K gyro mix from the batch and the streaming generators, within 5 of its
//! sigmas inflated for the correlation of neighbouring taus.

mod common;

use common::{FS, check, curve, rel, rng};
use gyroalign_noise::NoiseModel;
use gyroalign_noise::batch::Method;
use gyroalign_noise::identify::{fit, from_rate_data};
use std::f64::consts::{LN_2, PI};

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
    let mut s = gyroalign_noise::stream::NoiseStream::new(&m, 10.0, &mut r).unwrap();
    let mut x = vec![0.0; 1 << 20];
    s.fill(&mut x, &mut r);
    let f = from_rate_data(&x, 10.0).unwrap();
    check("N (stream)", f.n, n, 2.0, 0.03);
    check("B (stream)", f.b, b, 2.0, 0.08);
    check("K (stream)", f.k, k, 2.0, 0.25);
}
