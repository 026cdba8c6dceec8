//! The chain noise → sensors → log → identification, end to end.
//!
//! A plant at rest, caged (servo mode, gimbals held), whose gyros and accelerometers carry
//! the scenario's noise terms (human units, `gyroalign_platform::sensor`), is logged for
//! one hour at 100 Hz as the CSV a user would give `montecarlo --imu-log` (°/h and g
//! columns). `gyroalign_align::identify_log` must give back the noise that went
//! in, per axis and for the triads' configs.
//!
//! Tolerances (statistics of the one-hour record; the spreads were measured over 12–16
//! seeds × 3 axes per triad, and 20 seeds pass):
//! * N (white): the fit pins it with the shortest taus, whose edf is ~10⁵: a relative
//!   σ of ~0.2 % (measured 0.17–0.18 %); 1 % is 5σ.
//! * K of the gyros and B of the accelerometers: they dominate only the taus above a few
//!   seconds, whose edf falls to a few at the longest, and the five-term fit trades some
//!   of one against the others (B against K); measured spread 3–4 % per axis: 20 % is 5σ.
//! * The identified model's Allan deviation at τ = 10 s against the true one: measured
//!   spread 3 % (gyro) and 2 % (accelerometer): 15 % is 5σ of the wider one.
//!
//! The Earth rate and gravity in the outputs are constants (the servo holds the platform
//! fixed on a static base): the Allan deviation does not see them.

use gyroalign_align::{AccelUnit, GyroUnit, LogUnits, identify_log};
use gyroalign_noise::NoiseModel;
use gyroalign_platform::sensor::{AccelNoiseConfig, GyroNoiseConfig};
use gyroalign_platform::units::{
    DEG_PER_H_PER_SQRT_H, DEG_PER_SQRT_H, M_PER_S_PER_SQRT_H, STANDARD_GRAVITY, UG,
};
use gyroalign_platform::{Command, Plant, PlantConfig};
use rand::SeedableRng;
use std::fmt::Write;

/// Gyros: ARW 0.002 °/√h and RRW 5 °/h/√h (the two cross at τ = √3 N/K ≈ 2.5 s, so each
/// rules several octaves of the 1 h curve). Accelerometers: VRW 0.02 m/s/√h and bias
/// instability 20 µg (the floor shows from ~10 s on).
const ARW: f64 = 0.002;
const RRW: f64 = 5.0;
const VRW: f64 = 0.02;
const BIAS_INSTABILITY_UG: f64 = 20.0;

fn log_of_a_caged_plant(seconds: f64, seed: u64) -> String {
    let mut cfg = PlantConfig::default();
    cfg.gyro.noise = GyroNoiseConfig {
        arw_deg_per_sqrt_h: ARW,
        rrw_deg_per_h_per_sqrt_h: RRW,
        ..GyroNoiseConfig::default()
    };
    cfg.accel.noise = AccelNoiseConfig {
        vrw_m_per_s_per_sqrt_h: VRW,
        bias_instability_ug: BIAS_INSTABILITY_UG,
        ..AccelNoiseConfig::default()
    };
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut plant = Plant::new(&cfg, &mut rng).unwrap();
    let hold = Command::Servo {
        gimbal: plant.truth().gimbal,
    };
    let steps = (seconds / cfg.dt_s).round() as usize;
    let mut text = String::from("# t [s], gyro x y z [deg/h], accel x y z [g]\n");
    text.push_str("t,gx,gy,gz,ax,ay,az\n");
    for _ in 0..steps {
        let m = plant.step(&hold, &mut rng).unwrap();
        let g = m.gyro.map(|w| w.to_degrees() * 3600.0);
        let a = m.accel / STANDARD_GRAVITY;
        let _ = writeln!(
            text,
            "{},{:e},{:e},{:e},{:e},{:e},{:e}",
            m.t, g.x, g.y, g.z, a.x, a.y, a.z
        );
    }
    text
}

/// `got` is within `rel` (relative) of `want`.
fn assert_within(what: &str, got: f64, want: f64, rel: f64) {
    assert!(
        (got / want - 1.0).abs() < rel,
        "{what}: {got:.5e} against the true {want:.5e} (allowed ±{:.0} %)",
        100.0 * rel
    );
}

#[test]
fn identification_returns_the_noise_the_plant_sensors_were_given() {
    let seed: u64 = std::env::var("SEED")
        .map(|s| s.parse().unwrap())
        .unwrap_or(7);
    let text = log_of_a_caged_plant(3600.0, seed);
    let id = identify_log(
        text.as_bytes(),
        &LogUnits {
            gyro: GyroUnit::DegPerH,
            accel: AccelUnit::G,
            ..LogUnits::default()
        },
    )
    .unwrap();
    assert!((id.rate_hz - 100.0).abs() < 1e-6, "{}", id.rate_hz);
    assert_eq!(id.samples, 360_000);

    let gyro = NoiseModel {
        random_walk: ARW * DEG_PER_SQRT_H,
        rate_random_walk: RRW * DEG_PER_H_PER_SQRT_H,
        ..NoiseModel::none()
    };
    let accel = NoiseModel {
        random_walk: VRW * M_PER_S_PER_SQRT_H,
        bias_instability: BIAS_INSTABILITY_UG * UG,
        ..NoiseModel::none()
    };
    let fs = id.rate_hz;
    for (axis, f) in id.fits.iter().enumerate() {
        let (name, truth) = if axis < 3 {
            (format!("gyro {axis}"), &gyro)
        } else {
            (format!("accel {}", axis - 3), &accel)
        };
        let m = &f.model;
        assert_within(&format!("{name} N"), m.random_walk, truth.random_walk, 0.01);
        if axis < 3 {
            assert_within(
                &format!("{name} K"),
                m.rate_random_walk,
                truth.rate_random_walk,
                0.2,
            );
        } else {
            assert_within(
                &format!("{name} B"),
                m.bias_instability,
                truth.bias_instability,
                0.2,
            );
        }
        assert_within(
            &format!("{name} Allan deviation at 10 s"),
            m.allan_variance(10.0, fs).sqrt(),
            truth.allan_variance(10.0, fs).sqrt(),
            0.15,
        );
    }

    // The triads' configs in the scenario's human units (quadratic means of the axes).
    assert_within("gyro ARW [°/√h]", id.gyro.arw_deg_per_sqrt_h, ARW, 0.01);
    assert_within(
        "gyro RRW [°/h/√h]",
        id.gyro.rrw_deg_per_h_per_sqrt_h,
        RRW,
        0.2,
    );
    assert_within(
        "accel VRW [m/s/√h]",
        id.accel.vrw_m_per_s_per_sqrt_h,
        VRW,
        0.01,
    );
    assert_within(
        "accel B [µg]",
        id.accel.bias_instability_ug,
        BIAS_INSTABILITY_UG,
        0.2,
    );
}
