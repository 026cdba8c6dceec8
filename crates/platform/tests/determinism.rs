//! Contract: the same seed gives a bit-identical measurement sequence; different seeds give
//! different per-run draws; nothing leaks from one run into the next.

mod common;

use common::rng;
use gyroalign_platform::sensor::{AccelNoiseConfig, GyroNoiseConfig};
use gyroalign_platform::sway::SwayConfig;
use gyroalign_platform::{Command, Measurement, Plant, PlantConfig};
use nalgebra::Vector3;

fn noisy() -> PlantConfig {
    let mut cfg = PlantConfig::default();
    cfg.gyro.turn_on_bias_sigma_deg_per_h = 0.01;
    cfg.gyro.scale_factor_sigma_ppm = 20.0;
    cfg.gyro.noise = GyroNoiseConfig {
        arw_deg_per_sqrt_h: 1e-3,
        bias_instability_deg_per_h: 1e-3,
        ..GyroNoiseConfig::default()
    };
    cfg.accel.turn_on_bias_sigma_ug = 10.0;
    cfg.accel.noise = AccelNoiseConfig {
        vrw_m_per_s_per_sqrt_h: 1e-4,
        accel_random_walk_ug_per_sqrt_h: 1.0,
        ..AccelNoiseConfig::default()
    };
    cfg.gimbal.angle_sensor.noise_arcsec = 1.0;
    cfg.base.sway = SwayConfig {
        random_sigma_deg: [0.01, 0.01, 0.0],
        ..SwayConfig::default()
    };
    cfg
}

/// A run: 300 stabilized steps, then 300 servo steps, then 300 stabilized again.
fn run(cfg: &PlantConfig, seed: u64) -> Vec<Measurement> {
    let mut r = rng(seed);
    let mut p = Plant::new(cfg, &mut r).unwrap();
    let hold = Command::Stabilized {
        rate: cfg.site.earth_rate_n(),
    };
    let turn = Command::Servo {
        gimbal: Vector3::new(0.01, 0.02, 0.5),
    };
    (0..900)
        .map(|k| {
            let cmd = if (300..600).contains(&k) {
                &turn
            } else {
                &hold
            };
            p.step(cmd, &mut r).unwrap()
        })
        .collect()
}

#[test]
fn same_seed_same_bits() {
    let cfg = noisy();
    let a = run(&cfg, 42);
    let b = run(&cfg, 42);
    for (x, y) in a.iter().zip(&b) {
        for (u, v) in [(x.gyro, y.gyro), (x.accel, y.accel), (x.gimbal, y.gimbal)] {
            for i in 0..3 {
                assert_eq!(u[i].to_bits(), v[i].to_bits());
            }
        }
        assert_eq!(x.t.to_bits(), y.t.to_bits());
    }
}

#[test]
fn different_seeds_different_draws() {
    let cfg = noisy();
    let p1 = Plant::new(&cfg, &mut rng(1)).unwrap();
    let p2 = Plant::new(&cfg, &mut rng(2)).unwrap();
    assert_ne!(p1.gyro_triad().bias(), p2.gyro_triad().bias());
    assert_ne!(p1.accel_triad().bias(), p2.accel_triad().bias());
    assert_ne!(
        p1.gyro_triad().scale_and_misalignment(),
        p2.gyro_triad().scale_and_misalignment()
    );
    assert_ne!(run(&cfg, 1)[0].accel, run(&cfg, 2)[0].accel);
}

#[test]
fn a_run_depends_only_on_its_own_rng() {
    // Building and running other plants in between changes nothing: no hidden state.
    let cfg = noisy();
    let first = run(&cfg, 7);
    let _ = run(&cfg, 8);
    let _ = run(&PlantConfig::default(), 9);
    assert_eq!(first, run(&cfg, 7));
}
