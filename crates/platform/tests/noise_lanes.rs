//! Contract: the draws of four plants of one config made together (`NoiseLanes`) are, lane
//! by lane and bit for bit, what each plant's `Plant::draw` draws from its own RNG (the
//! four RNGs in columns, `Xoshiro4`, as the engine draws), for every kind of sensor noise
//! (none, white, colored, several terms; angle-sensor noise on or off), and leave each
//! RNG where the plant alone leaves it; a swaying base is refused.

mod common;

use common::rng;
use gyroalign_noise::xoshiro4::Xoshiro4;
use gyroalign_platform::sensor::{AccelNoiseConfig, GyroGaussMarkov, GyroNoiseConfig};
use gyroalign_platform::{DrawLanes, Draws, LANES, NoiseLanes, Plant, PlantConfig};
use rand::Rng;

/// Gyros of every colored term at once, accelerometers white (two triad kinds in one
/// plant), angle sensors noisy.
fn colored() -> PlantConfig {
    let mut cfg = PlantConfig::default();
    cfg.gyro.noise = GyroNoiseConfig {
        angle_quantization_arcsec: 0.1,
        arw_deg_per_sqrt_h: 1e-3,
        bias_instability_deg_per_h: 1e-3,
        rrw_deg_per_h_per_sqrt_h: 1e-2,
        rate_ramp_deg_per_h2: 1e-3,
        flicker_angle_deg_per_h_per_hz: 1e-4,
        gauss_markov: vec![GyroGaussMarkov {
            sigma_deg_per_h: 1e-3,
            correlation_time_s: 30.0,
        }],
        ..GyroNoiseConfig::default()
    };
    cfg.accel.noise = AccelNoiseConfig {
        vrw_m_per_s_per_sqrt_h: 1e-4,
        ..AccelNoiseConfig::default()
    };
    cfg.gimbal.angle_sensor.noise_arcsec = 1.0;
    cfg
}

/// The paper's pink case: one flicker term per channel, on both triads.
fn pink() -> PlantConfig {
    let mut cfg = PlantConfig::default();
    cfg.gyro.noise.bias_instability_deg_per_h = 1.5e-4;
    cfg.accel.noise.bias_instability_ug = 0.15;
    cfg
}

fn white() -> PlantConfig {
    let mut cfg = PlantConfig::default();
    cfg.gyro.noise.arw_deg_per_sqrt_h = 1e-3;
    cfg.accel.noise.vrw_m_per_s_per_sqrt_h = 1e-4;
    cfg
}

fn compare(cfg: &PlantConfig, steps: usize) {
    let mut rngs: [_; LANES] = std::array::from_fn(|l| rng(60 + l as u64));
    let mut plants: [Plant; LANES] =
        std::array::from_fn(|l| Plant::new(cfg, &mut rngs[l]).unwrap());
    let mut lanes = NoiseLanes::new(&plants).expect("a static base's noise goes in columns");
    let mut alone = rngs.clone();
    let mut columns = Xoshiro4::new(&rngs);
    // Debug prints each f64 as its shortest round trip (and −0 as such): equal strings
    // are equal bits (the fields are private).
    for k in 0..steps {
        let drawn = lanes.draw(&mut columns);
        let by_lane: [Draws; LANES] = std::array::from_fn(|l| drawn.lane(l));
        let want: [Draws; LANES] = std::array::from_fn(|l| plants[l].draw(&mut alone[l]));
        assert_eq!(format!("{by_lane:?}"), format!("{want:?}"), "step {k}");
        assert_eq!(
            format!("{drawn:?}"),
            format!("{:?}", DrawLanes::of(&want)),
            "step {k}"
        );
    }
    let mut rngs = columns.lanes();
    for l in 0..LANES {
        assert_eq!(rngs[l].next_u64(), alone[l].next_u64(), "RNG of lane {l}");
    }
}

#[test]
fn perfect_sensors_draw_nothing() {
    compare(&PlantConfig::default(), 20);
}

#[test]
fn white_noise_is_each_plant_alone() {
    compare(&white(), 500);
}

#[test]
fn pink_noise_is_each_plant_alone() {
    compare(&pink(), 500);
}

#[test]
fn every_colored_term_is_each_plant_alone() {
    compare(&colored(), 500);
}

#[test]
fn a_swaying_base_is_refused() {
    let mut cfg = white();
    cfg.base.sway.amplitude_deg = [0.1, 0.0, 0.0];
    cfg.base.sway.frequency_hz = [0.2, 0.0, 0.0];
    let mut r = rng(1);
    let plants: [Plant; LANES] = std::array::from_fn(|_| Plant::new(&cfg, &mut r).unwrap());
    assert!(NoiseLanes::new(&plants).is_none());
}
