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
        for (u, v) in [
            (x.gyro, y.gyro),
            (x.accel, y.accel),
            (x.gimbal(), y.gimbal()),
        ] {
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

/// The bits of a run's measurements.
fn bits(run: &[Measurement]) -> Vec<[u64; 10]> {
    run.iter()
        .map(|m| {
            let v = [
                m.t, m.gyro.x, m.gyro.y, m.gyro.z, m.accel.x, m.accel.y, m.accel.z,
            ];
            let mut b = [0; 10];
            for (i, x) in v.iter().chain(m.gimbal().iter()).enumerate() {
                b[i] = x.to_bits();
            }
            b
        })
        .collect()
}

#[test]
fn a_plant_without_random_sources_is_the_same_for_every_rng() {
    // Deterministic errors only (fixed scale factors, biases, non-orthogonality, LSBs,
    // angle-sensor bias, a sinusoidal sway): every RNG gives the same run, bit for bit.
    let mut cfg = PlantConfig::default();
    cfg.gyro.scale_factor_ppm = [10.0, -20.0, 5.0];
    cfg.gyro.bias_deg_per_h = [0.01, 0.0, -0.02];
    cfg.gyro.misalignment_arcsec.xy = 3.0;
    cfg.accel.bias_ug = [50.0, -30.0, 0.0];
    cfg.accel.lsb_ug = 1.0;
    cfg.gimbal.angle_sensor.bias_arcsec = [2.0, 0.0, -1.0];
    cfg.base.sway.amplitude_deg = [0.01, 0.02, 0.0];
    cfg.base.sway.frequency_hz = [0.5, 0.2, 0.0];
    for cfg in [PlantConfig::default(), cfg] {
        assert!(!Plant::new(&cfg, &mut rng(1)).unwrap().is_random());
        assert_eq!(bits(&run(&cfg, 1)), bits(&run(&cfg, 2)));
    }
}

#[test]
fn every_random_source_makes_the_plant_random() {
    type Switch = fn(&mut PlantConfig);
    let sources: [(&str, Switch); 11] = [
        ("gyro scale-factor sigma", |c| {
            c.gyro.scale_factor_sigma_ppm = 20.0
        }),
        ("gyro turn-on bias", |c| {
            c.gyro.turn_on_bias_sigma_deg_per_h = 0.01
        }),
        ("gyro ARW", |c| c.gyro.noise.arw_deg_per_sqrt_h = 1e-3),
        ("gyro flicker", |c| {
            c.gyro.noise.bias_instability_deg_per_h = 1e-3
        }),
        ("gyro ramp", |c| c.gyro.noise.rate_ramp_deg_per_h2 = 1.0),
        ("accel scale-factor sigma", |c| {
            c.accel.scale_factor_sigma_ppm = 20.0
        }),
        ("accel turn-on bias", |c| {
            c.accel.turn_on_bias_sigma_ug = 10.0
        }),
        ("accel VRW", |c| c.accel.noise.vrw_m_per_s_per_sqrt_h = 1e-4),
        ("accel random walk", |c| {
            c.accel.noise.accel_random_walk_ug_per_sqrt_h = 1.0
        }),
        ("random sway", |c| {
            c.base.sway.random_sigma_deg = [0.0, 0.01, 0.0]
        }),
        ("angle-sensor noise", |c| {
            c.gimbal.angle_sensor.noise_arcsec = 1.0
        }),
    ];
    for (name, switch) in sources {
        let mut cfg = PlantConfig::default();
        switch(&mut cfg);
        assert!(Plant::new(&cfg, &mut rng(1)).unwrap().is_random(), "{name}");
        assert_ne!(bits(&run(&cfg, 1)), bits(&run(&cfg, 2)), "{name}");
    }
}

#[test]
fn plants_built_alike_step_on_one_plants_draws_as_on_their_own() {
    // Two plants from the same RNG state under different commands, stepped with the
    // draws of a third (built alike), are each the plant stepped alone.
    let cfg = noisy();
    let mut r = rng(5);
    let mut source = Plant::new(&cfg, &mut r).unwrap();
    let (mut a, mut b) = (source.clone(), source.clone());
    let (mut ra, mut rb) = (r.clone(), r.clone());
    let (mut a_alone, mut b_alone) = (a.clone(), b.clone());
    let hold = Command::Stabilized {
        rate: cfg.site.earth_rate_n(),
    };
    let turn = Command::Servo {
        gimbal: Vector3::new(0.01, 0.02, 0.5),
    };
    for k in 0..600 {
        let (ca, cb) = if k < 300 {
            (&hold, &turn)
        } else {
            (&turn, &hold)
        };
        let d = source.draw(&mut r);
        let got = [a.step_with(ca, &d).unwrap(), b.step_with(cb, &d).unwrap()];
        let want = [
            a_alone.step(ca, &mut ra).unwrap(),
            b_alone.step(cb, &mut rb).unwrap(),
        ];
        assert_eq!(bits(&got), bits(&want), "step {k}");
    }
}
