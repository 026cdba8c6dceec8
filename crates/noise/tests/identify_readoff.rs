//! Contract: the IEEE Std 952 slope read-off gives N = σ(1 s), K = σ(3 s) and
//! B = min σ/0.6643 as defined, log-log interpolated, and None where the curve does not
//! reach them; of a curve given as arrays, the same read-off as of the curve.

mod common;

use common::{FS, curve, exact_curve, octaves, rel};
use gyroalign_noise::NoiseModel;
use gyroalign_noise::batch::Method;
use gyroalign_noise::identify::{slope_readoff, slope_readoff_curve};
use std::f64::consts::{LN_2, PI};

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
fn readoff_of_arrays_is_that_of_the_curve() {
    // The same taus and devs, as an AllanDeviation and as arrays: the same three values,
    // bit for bit (the same arithmetic on the same numbers).
    let m = NoiseModel {
        random_walk: 1e-3,
        bias_instability: 2e-4,
        rate_random_walk: 1e-5,
        ..NoiseModel::none()
    };
    let c = exact_curve(&m, &octaves(0.01, 22), FS, |_| 10.0);
    let a = slope_readoff(&c).unwrap();
    let b = slope_readoff_curve(&c.taus, &c.devs).unwrap();
    assert_eq!((a.n, a.k, a.b), (b.n, b.k, b.b));
    assert!(a.n.is_some() && a.k.is_some() && a.b.is_some());
    // Bad arrays are refused by name, as fit_curve refuses them.
    let e = slope_readoff_curve(&[1.0, 1.0], &[1.0, 1.0]).unwrap_err();
    assert!(
        e.to_string().starts_with("taus = 1 after 1 at index 1"),
        "{e}"
    );
    let e = slope_readoff_curve(&[1.0, 2.0], &[1.0]).unwrap_err();
    assert!(
        e.to_string().starts_with("devs = 1 values for 2 taus"),
        "{e}"
    );
}
