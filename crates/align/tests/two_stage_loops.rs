//! The two-stage algorithm's loops against their closed forms: the leveling loop's
//! second-order response, and the gyrocompass floors (heading −ε_E/(Ω cos L), tilt from
//! the accelerometer biases).

mod common;
use common::*;
use gyroalign_align::{ARCMIN_PER_RAD, Trace};
use gyroalign_align::{EARTH_RADIUS, Site};
use gyroalign_align::{TwoStage, TwoStageConfig};
use gyroalign_platform::PlantConfig;
use gyroalign_platform::frames::PitchRollHeading;

/// φ(t)/φ₀ of `φ̈ + k1 φ̇ + ω0² φ = 0`, φ(0) = φ₀, φ̇(0) = 0 (the leveling loop started
/// from rest: V(0) = 0).
fn second_order(k1: f64, w0sq: f64, t: f64) -> f64 {
    let a = k1 / 2.0;
    let disc = a * a - w0sq;
    if disc < 0.0 {
        let wd = (-disc).sqrt();
        (-a * t).exp() * ((wd * t).cos() + a / wd * (wd * t).sin())
    } else {
        let r = disc.sqrt();
        let (s1, s2) = (-a + r, -a - r);
        (s2 * (s1 * t).exp() - s1 * (s2 * t).exp()) / (s2 - s1)
    }
}

#[test]
fn leveling_loop_matches_the_closed_form_second_order_response() {
    // One channel tilted at a time, no heading error, perfect sensors, the coarse loop
    // only (its exit threshold set unreachably low). The loop s² + k1 s + k2 g/R is exact
    // for the linearised plant; what differs is the Euler step of V̇ (k1·dt = 1.5e-3), the
    // Earth-rate cross-coupling Ω×φ (7e-5 rad/s against the loop's 0.08 rad/s) and the
    // sin/angle difference of 2° — all far below the 1 % of φ₀ required.
    for (k1, k2) in [(0.15, 4500.0), (0.1, 4000.0), (0.2, 5000.0), (0.04, 300.0)] {
        for (pitch, roll, ch) in [(2.0, 0.0, 0), (0.0, 2.0, 1)] {
            let pc = PlantConfig {
                initial_misalignment_deg: PitchRollHeading {
                    pitch,
                    roll,
                    heading: 0.0,
                },
                ..PlantConfig::default()
            };
            let site = Site::from_plant(&pc);
            let mut cfg = TwoStageConfig::default();
            cfg.coarse.k1_per_s = k1;
            cfg.coarse.k2 = k2;
            cfg.coarse_exit_tilt_arcmin = 1e-12;
            let mut alg = TwoStage::new(&site, &cfg).unwrap();
            let mut tr = Trace::every(1);
            run_once(&pc, &mut alg, 30_000, 1, Some(&mut tr));
            let w0sq = k2 * site.gravity / EARTH_RADIUS;
            let phi0 = 2.0 * 60.0;
            let worst = tr
                .t()
                .iter()
                .zip(&tr.error_arcmin())
                .map(|(t, e)| (e[ch] - phi0 * second_order(k1, w0sq, *t)).abs() / phi0)
                .fold(0.0, f64::max);
            assert!(
                worst < 0.01,
                "k1 {k1} k2 {k2} channel {ch}: worst deviation {worst} of φ0"
            );
        }
    }
}

#[test]
fn gyrocompass_heading_floor_is_minus_east_gyro_bias_over_omega_cos_l() {
    // Steady state of the third-order loop with an east gyro bias ε: φ_U = −ε/(Ω cos L)
    // (module docs of two_stage). 1500 s is > 20 time constants of its slowest mode.
    for eps in [0.01, -0.02] {
        let mut pc = PlantConfig::default();
        pc.gyro.bias_deg_per_h = [eps, 0.0, 0.0];
        let site = Site::from_plant(&pc);
        let mut alg = TwoStage::new(&site, &TwoStageConfig::default()).unwrap();
        let out = run_once(&pc, &mut alg, 150_000, 1, None);
        let floor = -(eps.to_radians() / 3600.0) / site.omega_north() * ARCMIN_PER_RAD;
        let got = out.metrics.channels[2].final_error;
        assert!(
            (got / floor - 1.0).abs() < 0.02,
            "ε {eps} °/h: heading {got}′, floor {floor}′"
        );
    }
}

#[test]
fn tilt_floors_are_the_accelerometer_biases_over_g() {
    // f_y = g φ_E + ∇_N = 0 → φ_E = −∇_N/g; f_x = −g φ_N + ∇_E = 0 → φ_N = +∇_E/g.
    let mut pc = PlantConfig::default();
    pc.accel.bias_ug = [80.0, -50.0, 0.0];
    let site = Site::from_plant(&pc);
    let mut alg = TwoStage::new(&site, &TwoStageConfig::default()).unwrap();
    let out = run_once(&pc, &mut alg, 150_000, 1, None);
    let ug = 9.80665e-6 / site.gravity * ARCMIN_PER_RAD;
    let want = [50.0 * ug, 80.0 * ug];
    for (ch, w) in want.iter().enumerate() {
        let got = out.metrics.channels[ch].final_error;
        assert!((got / w - 1.0).abs() < 0.02, "channel {ch}: {got}′ vs {w}′");
    }
}
