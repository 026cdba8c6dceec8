//! Helpers shared by the integration tests.
#![allow(dead_code)]

use gyroalign_platform::frames::{PitchRollHeading, rotation_vector};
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
