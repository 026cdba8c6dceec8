//! The Kalman alignment: its own 1-σ agrees with the Monte Carlo RMS of its error
//! (consistency), the single-position heading sits at the east-gyro-bias floor, and the
//! two-position schedule removes that floor.

mod common;
use common::*;
use gyroalign_align::{ARCMIN_PER_RAD, error_arcmin, run};
use gyroalign_align::{Algorithm, Site};
use gyroalign_align::{Datasheet, Kalman, KalmanConfig, KalmanSensors, SensorSource};
use gyroalign_platform::{Plant, PlantConfig};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// Sensors whose truth is exactly what the filter is told: random turn-on biases of the
/// filter's prior σ, white noise of its ARW and VRW.
fn matched(pc: &mut PlantConfig) -> KalmanSensors {
    let s = KalmanSensors {
        arw_deg_per_sqrt_h: 0.002,
        vrw_m_per_s_per_sqrt_h: 0.002,
        gyro_bias_sigma_deg_per_h: 0.005,
        accel_bias_sigma_ug: 30.0,
        ..KalmanSensors::default()
    };
    pc.gyro.noise.arw_deg_per_sqrt_h = s.arw_deg_per_sqrt_h;
    pc.gyro.turn_on_bias_sigma_deg_per_h = s.gyro_bias_sigma_deg_per_h;
    pc.accel.noise.vrw_m_per_s_per_sqrt_h = s.vrw_m_per_s_per_sqrt_h;
    pc.accel.turn_on_bias_sigma_ug = s.accel_bias_sigma_ug;
    s
}

#[test]
fn reported_sigma_agrees_with_the_monte_carlo_rms() {
    // 300 runs estimate an RMS to 1/√600 = 4 %; the 15 % is > 3.5 of those.
    // The error compared is the filter's own: true misalignment minus its estimate.
    for two_position in [false, true] {
        let mut pc = PlantConfig::default();
        let sensors = matched(&mut pc);
        let site = Site::from_plant(&pc);
        // The filter is told the scenario's sensors (the default), which are its model.
        let sheet = Datasheet::of(&pc, 400.0);
        let told = KalmanSensors::told(&sheet);
        for (a, b) in [
            (told.arw_deg_per_sqrt_h, sensors.arw_deg_per_sqrt_h),
            (told.vrw_m_per_s_per_sqrt_h, sensors.vrw_m_per_s_per_sqrt_h),
            (
                told.gyro_bias_sigma_deg_per_h,
                sensors.gyro_bias_sigma_deg_per_h,
            ),
            (told.accel_bias_sigma_ug, sensors.accel_bias_sigma_ug),
        ] {
            assert!((a / b - 1.0).abs() < 1e-12, "told {a}, truth {b}");
        }
        let cfg = KalmanConfig {
            two_position,
            turn_at_s: 200.0,
            ..KalmanConfig::default()
        };
        let steps = 40_000;
        let runs = 300;
        let mut err = vec![Vec::new(); 3];
        let mut sigma = [0.0; 3];
        for seed in 0..runs {
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut plant = Plant::new(&pc, &mut rng).unwrap();
            let mut k = Kalman::new(&site, &cfg, &sheet).unwrap();
            run(&mut plant, &mut k, steps, 3.0, &mut rng, None).unwrap();
            let truth = error_arcmin(&plant, k.reference_azimuth());
            let est = k.estimate() * ARCMIN_PER_RAD;
            for ch in 0..3 {
                err[ch].push(truth[ch] - est[ch]);
            }
            let s = k.estimation_sigma() * ARCMIN_PER_RAD;
            sigma = [s.x, s.y, s.z];
        }
        for ch in 0..3 {
            let r = rms(&err[ch]);
            assert!(
                (r / sigma[ch] - 1.0).abs() < 0.15,
                "two_position {two_position} channel {ch}: MC RMS {r}′, reported σ {}′",
                sigma[ch]
            );
        }
    }
}

#[test]
fn two_position_removes_the_east_gyro_bias_floor() {
    let eps = 0.01; // °/h, east gyro
    let mut pc = PlantConfig::default();
    pc.gyro.bias_deg_per_h = [eps, 0.0, 0.0];
    let site = Site::from_plant(&pc);
    let floor = -(eps.to_radians() / 3600.0) / site.omega_north() * ARCMIN_PER_RAD;
    // The filter is given a datasheet (bias prior 0.01 °/h), whatever the sensors.
    let one = KalmanConfig {
        sensors: SensorSource::Given(KalmanSensors::default()),
        ..KalmanConfig::default()
    };
    let heading = |pc: &PlantConfig, cfg: &KalmanConfig| {
        let mut alg = Kalman::new(&site, cfg, &Datasheet::perfect(100.0)).unwrap();
        run_once(pc, &mut alg, STEPS_600S, 1, None).metrics.channels[2].final_error
    };
    // Without the bias, 600 s leave a residual of the initial 60′ heading error (the
    // filter weighs its data against its 2° prior); the bias moves the final heading by
    // the floor on top of that. The filter splits Ω cos L·φ_U + ε_E by its priors (heading
    // 2°, bias 0.01 °/h): all but 0.1 % goes to the heading.
    let h0 = heading(&PlantConfig::default(), &one);
    let h1 = heading(&pc, &one);
    assert!(
        ((h1 - h0) / floor - 1.0).abs() < 0.02,
        "single position: {h1}′ − {h0}′, floor {floor}′"
    );
    let two = KalmanConfig {
        two_position: true,
        ..one
    };
    let h2 = heading(&pc, &two);
    assert!(h2.abs() < 0.5, "two positions: {h2}′ (floor {floor}′)");
}
