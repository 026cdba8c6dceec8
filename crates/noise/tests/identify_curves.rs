//! Contract: `fit_curve` fits a curve given as numbers as `fit` fits an `AllanDeviation`:
//! the same result for the same edf, `errs` weigh as `ν = σ̂²/(2 s²)`, and without
//! weights an exact curve comes back exactly with sigmas from the residuals.

mod common;

use common::{FS, exact_curve, octaves, rel};
use gyroalign_noise::identify::{Weights, fit, fit_curve};
use gyroalign_noise::{NoiseError, NoiseModel};

fn model() -> NoiseModel {
    NoiseModel {
        random_walk: 1e-3,
        bias_instability: 2e-4,
        rate_random_walk: 1e-5,
        ..NoiseModel::none()
    }
}

#[test]
fn edf_and_errs_weights_are_those_of_fit() {
    let c = exact_curve(&model(), &octaves(0.01, 20), FS, |t| 1e4 / t + 2.0);
    // Perturb the points so the weights matter (±3 %, alternating).
    let devs: Vec<f64> = c
        .devs
        .iter()
        .enumerate()
        .map(|(i, d)| d * (1.0 + 0.03 * (-1f64).powi(i as i32)))
        .collect();
    let mut noisy = c.clone();
    noisy.devs = devs.clone();
    let by_fit = fit(&noisy).unwrap();
    let by_edf = fit_curve(&c.taus, &devs, Weights::Edf(&c.edf)).unwrap();
    assert_eq!(by_fit, by_edf);
    // errs = σ̂/√(2ν) is the same weighting, to the rounding of ν's round trip.
    let errs: Vec<f64> = devs
        .iter()
        .zip(&c.edf)
        .map(|(d, nu)| d / (2.0 * nu).sqrt())
        .collect();
    let by_errs = fit_curve(&c.taus, &devs, Weights::Errors(&errs)).unwrap();
    for (a, b) in [
        (by_errs.n, by_edf.n),
        (by_errs.b, by_edf.b),
        (by_errs.k, by_edf.k),
    ] {
        assert!(rel(a.value, b.value) < 1e-9 && rel(a.sigma, b.sigma) < 1e-9);
    }
}

#[test]
fn unknown_weights_recover_an_exact_curve_with_vanishing_sigmas() {
    let m = model();
    let c = exact_curve(&m, &octaves(0.01, 20), FS, |_| 1.0);
    let f = fit_curve(&c.taus, &c.devs, Weights::Unknown).unwrap();
    // Exact data: the fit's own model, to its re-weighting tolerance and rounding.
    assert!(rel(f.n.value, m.random_walk) < 1e-6);
    assert!(rel(f.b.value, m.bias_instability) < 1e-6);
    assert!(rel(f.k.value, m.rate_random_walk) < 1e-6);
    // No scatter about the fit: the sigmas of the free terms are ~0.
    for e in [f.n, f.b, f.k] {
        assert!(e.sigma < 1e-6 * e.value, "{e:?}");
    }
    // Scaled data scale the sigmas as the residuals do: 3 % alternating errors give
    // sigmas of order 1 % of the values, far from 0 and from the values.
    let devs: Vec<f64> = c
        .devs
        .iter()
        .enumerate()
        .map(|(i, d)| d * (1.0 + 0.03 * (-1f64).powi(i as i32)))
        .collect();
    let g = fit_curve(&c.taus, &devs, Weights::Unknown).unwrap();
    for (e, truth) in [
        (g.n, m.random_walk),
        (g.b, m.bias_instability),
        (g.k, m.rate_random_walk),
    ] {
        assert!(e.sigma > 1e-3 * e.value && e.sigma < 0.2 * e.value, "{e:?}");
        assert!((e.value - truth).abs() < 5.0 * e.sigma, "{e:?} vs {truth}");
    }
    // One tau: one free term, no degrees of freedom left, every sigma unknown (inf).
    let h = fit_curve(&c.taus[..1], &c.devs[..1], Weights::Unknown).unwrap();
    let all = [h.q, h.n, h.b, h.k, h.r];
    assert_eq!(all.iter().filter(|e| e.value > 0.0).count(), 1);
    assert!(all.iter().all(|e| e.sigma.is_infinite()), "{all:?}");
}

#[test]
fn bad_curves_are_errors_naming_the_array() {
    let t = [1.0, 2.0, 4.0];
    let name = |r: Result<_, NoiseError>| match r.unwrap_err() {
        NoiseError::InvalidParameter { name, .. } | NoiseError::NonFinite { name, .. } => name,
        NoiseError::TooShort { name, .. } => name,
        e => panic!("{e}"),
    };
    assert_eq!(name(fit_curve(&t, &[1.0, 1.0], Weights::Unknown)), "devs");
    assert_eq!(name(fit_curve(&[], &[], Weights::Unknown)), "taus");
    assert_eq!(
        name(fit_curve(&[1.0, 1.0, 4.0], &t, Weights::Unknown)),
        "taus"
    );
    assert_eq!(
        name(fit_curve(&t, &t, Weights::Edf(&[1.0, 0.0, 1.0]))),
        "edf"
    );
    assert_eq!(
        name(fit_curve(&t, &t, Weights::Errors(&[1.0, f64::NAN, 1.0]))),
        "errs"
    );
    // An error so small that ν overflows.
    assert_eq!(
        name(fit_curve(&t, &[1e300; 3], Weights::Errors(&[1e-300; 3]))),
        "errs"
    );
}
