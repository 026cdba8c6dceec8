//! Contract: `identify_log` gives back the noise a log was made with — each present term
//! of each triad within 3 of its reported σ of the truth, and kept — and drops the terms
//! within 2σ of zero, saying which (a pure-white log keeps N alone).
//!
//! Tolerances. The triads' σ are the fit's σ propagated through the quadratic mean and
//! scaled for the correlation of neighbouring octave taus (`TriadFit`), so that they are
//! meant as 1-σ errors: 3σ is a two-sided normal false alarm of 0.3 % per coefficient.
//! Measured over 20 seeds (`SEED=k`): the worst of the four present terms was at 2.0σ
//! (accelerometer B; gyro K runs low by 0.6σ on average, as the five-term fit trades
//! some K for B, and N by 0.5σ, traded for Q), and the pure-white logs kept a chance B
//! in 1 of 40 triads (seed 13: a 2σ rule keeps an absent term a few % of the time; the
//! default seed keeps none).

mod imu_common;

use gyroalign_align::montecarlo::imu_log::TriadFit;
use gyroalign_align::{GyroUnit, LogUnits, identify_log};
use gyroalign_noise::NoiseModel;
use gyroalign_platform::units::{DEG_PER_H_PER_SQRT_H, DEG_PER_SQRT_H, M_PER_S_PER_SQRT_H, UG};
use imu_common::SyntheticLog;

const UNITS: LogUnits = LogUnits {
    rate_hz: None,
    time: gyroalign_align::TimeUnit::S,
    gyro: GyroUnit::DegPerH,
    accel: gyroalign_align::AccelUnit::MPerS2,
};

fn seed() -> u64 {
    std::env::var("SEED").map_or(1, |s| s.parse().unwrap())
}

/// The coefficient `symbol` of `t` is within 3σ of `truth` and kept.
fn within_3_sigma(t: &TriadFit, symbol: &str, truth: f64) {
    let c = t.coefficients.iter().find(|c| c.symbol == symbol).unwrap();
    let z = (c.estimate.value - truth) / c.estimate.sigma;
    assert!(
        z.abs() <= 3.0,
        "{} {c}: truth {truth:e} SI, z = {z:.2}",
        t.triad
    );
    assert!(!c.dropped, "{} {c} dropped", t.triad);
}

#[test]
fn a_synthetic_log_gives_back_its_terms_within_three_sigma() {
    // 2²⁰ samples (2.9 h at 100 Hz). Gyro: ARW 0.01 °/√h and RRW 0.5 °/h/√h, crossing at
    // τ = √3 N/K ≈ 125 s, so that K rules the last four octaves. Accelerometer: VRW
    // 0.02 m/s/√h and a bias instability of 20 µg, whose floor spans τ ≈ 10 s … 1000 s.
    let gyro = NoiseModel {
        random_walk: 0.01 * DEG_PER_SQRT_H,
        rate_random_walk: 0.5 * DEG_PER_H_PER_SQRT_H,
        ..NoiseModel::none()
    };
    let accel = NoiseModel {
        random_walk: 0.02 * M_PER_S_PER_SQRT_H,
        bias_instability: 20.0 * UG,
        ..NoiseModel::none()
    };
    let id = identify_log(SyntheticLog::new(&gyro, &accel, 1 << 20, seed()), &UNITS).unwrap();
    assert_eq!(id.samples, 1 << 20);
    within_3_sigma(&id.gyro_fit, "N", gyro.random_walk);
    within_3_sigma(&id.gyro_fit, "K", gyro.rate_random_walk);
    within_3_sigma(&id.accel_fit, "N", accel.random_walk);
    within_3_sigma(&id.accel_fit, "B", accel.bias_instability);
    // The configs hold the kept values, in the scenario's units.
    let n = id.gyro_fit.coefficients[1];
    assert!((id.gyro.arw_deg_per_sqrt_h - n.value()).abs() <= 1e-12 * n.value());
    assert_eq!(n.unit, "°/√h");
}

#[test]
fn a_pure_white_log_drops_every_other_term_and_says_so() {
    let gyro = NoiseModel::white(0.01 * DEG_PER_SQRT_H);
    let accel = NoiseModel::white(0.02 * M_PER_S_PER_SQRT_H);
    let id = identify_log(SyntheticLog::new(&gyro, &accel, 1 << 18, seed()), &UNITS).unwrap();
    for (t, truth) in [
        (&id.gyro_fit, gyro.random_walk),
        (&id.accel_fit, accel.random_walk),
    ] {
        within_3_sigma(t, "N", truth);
        let dropped: Vec<&str> = t.dropped().map(|c| c.symbol).collect();
        for s in ["B", "K", "R"] {
            assert!(dropped.contains(&s), "{}: dropped {dropped:?}", t.triad);
        }
        // A dropped term is within 2σ of zero, and is 0 in the model.
        for c in t.dropped() {
            assert!(c.estimate.value < 2.0 * c.estimate.sigma, "{c}");
            assert!(c.to_string().contains(" ± "), "{c}");
        }
        let m = t.model();
        assert_eq!(
            (m.bias_instability, m.rate_random_walk, m.rate_ramp),
            (0.0, 0.0, 0.0)
        );
    }
    assert_eq!(id.gyro.bias_instability_deg_per_h, 0.0);
    assert_eq!(id.accel.accel_random_walk_ug_per_sqrt_h, 0.0);
}
