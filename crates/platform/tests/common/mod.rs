//! Helpers shared by the integration tests.
#![allow(dead_code)]

use gyroalign_platform::frames::{PitchRollHeading, rotation_vector};
use gyroalign_platform::sensor::{AccelNoiseConfig, GyroNoiseConfig};
use gyroalign_platform::{Plant, PlantConfig};
use nalgebra::UnitQuaternion;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

pub fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// Angle of `a⁻¹ b` [rad] by the precise log map.
pub fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    rotation_vector(&(a.inverse() * b)).norm()
}

/// The default config (perfect sensors) with a given initial misalignment [deg].
pub fn perfect(pitch: f64, roll: f64, heading: f64) -> PlantConfig {
    PlantConfig {
        initial_misalignment_deg: PitchRollHeading {
            pitch,
            roll,
            heading,
        },
        ..PlantConfig::default()
    }
}

pub fn plant(cfg: &PlantConfig, seed: u64) -> (Plant, Xoshiro256PlusPlus) {
    let mut r = rng(seed);
    let p = Plant::new(cfg, &mut r).expect("valid config");
    (p, r)
}

/// Noise, per-run sigmas and angle-sensor noise: every input of the lockstep kernels
/// differs by lane (white noise only: every kernel covers it).
pub fn lanes_config() -> PlantConfig {
    let mut cfg = PlantConfig::default();
    cfg.gyro.turn_on_bias_sigma_deg_per_h = 0.01;
    cfg.gyro.scale_factor_sigma_ppm = 20.0;
    cfg.gyro.noise = GyroNoiseConfig {
        arw_deg_per_sqrt_h: 1e-3,
        ..GyroNoiseConfig::default()
    };
    cfg.accel.turn_on_bias_sigma_ug = 10.0;
    cfg.accel.scale_factor_sigma_ppm = 30.0;
    cfg.accel.noise = AccelNoiseConfig {
        vrw_m_per_s_per_sqrt_h: 1e-4,
        ..AccelNoiseConfig::default()
    };
    cfg.gimbal.angle_sensor.noise_arcsec = 1.0;
    cfg
}
