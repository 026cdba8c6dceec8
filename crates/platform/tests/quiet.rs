//! Contract: `Plant::step_idle` takes a step only where `Plant::step_with` would change
//! nothing but the time and the servo's rates — a servo that keeps its angles on a static
//! base, at rest or cycling in its rates' last bits — and then leaves the plant bit for
//! bit as `step_with` does: a plant that idles whenever it can and one always stepped
//! fully agree at every step through caging, rest, a turn, rest again and freeing; a
//! swaying base never idles.

mod common;

use common::rng;
use gyroalign_platform::frames::same_bits;
use gyroalign_platform::{Command, Plant, PlantConfig};
use nalgebra::Vector3;

fn noisy() -> PlantConfig {
    let mut cfg = PlantConfig::default();
    cfg.gyro.noise.arw_deg_per_sqrt_h = 1e-3;
    cfg.gyro.noise.bias_instability_deg_per_h = 1e-3;
    cfg.accel.noise.vrw_m_per_s_per_sqrt_h = 1e-4;
    cfg.gimbal.angle_sensor.noise_arcsec = 1.0;
    cfg
}

/// The command at step `k` of 12 000 (120 s): stabilized, caged where it stands, turned
/// by 1° on every axis at 40 s, freed at 100 s.
fn command(cfg: &PlantConfig, start: Vector3<f64>, k: usize) -> Command {
    match k {
        0..1000 => Command::Stabilized {
            rate: cfg.site.earth_rate_n(),
        },
        1000..4000 => Command::Servo { gimbal: start },
        4000..10_000 => Command::Servo {
            gimbal: start.add_scalar(1f64.to_radians()),
        },
        _ => Command::Stabilized {
            rate: cfg.site.earth_rate_n(),
        },
    }
}

/// Steps a plant that idles when it can beside one always stepped fully; returns the
/// idle steps by the command's phase.
fn compare(cfg: &PlantConfig) -> [usize; 4] {
    let mut r = rng(11);
    let mut full = Plant::new(cfg, &mut r).unwrap();
    let mut idling = full.clone();
    let (mut ra, mut rb) = (r.clone(), r);
    // Caged where the angle sensors say it stands after 10 s.
    let mut start = Vector3::zeros();
    let mut idle = [0; 4];
    for k in 0..12_000 {
        let cmd = command(cfg, start, k);
        let d = full.draw(&mut ra);
        let d2 = idling.draw(&mut rb);
        let m = full.step_with(&cmd, &d).unwrap();
        match idling.step_idle(&cmd) {
            Some(t) => {
                assert_eq!(t.to_bits(), m.t.to_bits(), "step {k}");
                idle[[1000, 4000, 10_000, 12_000]
                    .iter()
                    .position(|&e| k < e)
                    .unwrap()] += 1;
            }
            None => {
                let m2 = idling.step_with(&cmd, &d2).unwrap();
                assert_eq!(format!("{m:?}"), format!("{m2:?}"), "step {k}");
            }
        }
        if k == 999 {
            start = m.gimbal();
        }
        assert!(
            same_bits(&full.truth().attitude, &idling.truth().attitude),
            "step {k}"
        );
        assert_eq!(format!("{full:?}"), format!("{idling:?}"), "step {k}");
    }
    idle
}

#[test]
fn an_idling_plant_is_the_plant_stepped_fully() {
    let idle = compare(&noisy());
    // Stabilized: never; freed: never. After the turn the servo settles to a fixed point
    // within seconds and idles from then on (the ~6000 steps, bar its settling). Caged
    // at the noisy reading, 1″ off, it settles into a cycle of its rates' last bits with
    // its angles still, and idles too (the 3000 steps bar ~300 settling: 2697), each idle
    // step stepping the servo's rates as the full step does.
    assert_eq!(idle[0], 0);
    assert!(idle[1] > 2500, "{idle:?}");
    assert!(idle[2] > 4000, "{idle:?}");
    assert_eq!(idle[3], 0);
}

#[test]
fn a_swaying_base_never_idles() {
    let mut cfg = noisy();
    cfg.base.sway.amplitude_deg = [0.1, 0.0, 0.0];
    cfg.base.sway.frequency_hz = [0.2, 0.0, 0.0];
    assert_eq!(compare(&cfg), [0; 4]);
}
