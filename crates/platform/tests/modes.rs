//! Contract: switching modes during a run cages the platform at its current angles (servo)
//! and frees it at its current attitude (stabilized), without jumps.

mod common;

use common::{angle_between, perfect, plant};
use gyroalign_platform::units::DEG;
use gyroalign_platform::{Command, Mode};
use nalgebra::Vector3;

#[test]
fn turn_in_servo_then_hold_stabilized_then_cage_again() {
    let cfg = perfect(3.0, 2.0, 1.0);
    let omega = cfg.site.earth_rate_n();
    let (mut p, mut rng) = plant(&cfg, 1);
    assert_eq!(p.mode(), Mode::Stabilized);
    // Caging: the first servo command equal to the current angles moves nothing.
    let here = p.truth();
    p.step(
        &Command::Servo {
            gimbal: here.gimbal,
        },
        &mut rng,
    )
    .unwrap();
    assert_eq!(p.mode(), Mode::Servo);
    assert!(angle_between(&here.attitude, &p.truth().attitude) < 1e-14);
    // Turn the inner gimbal (platform azimuth) by −1°: the platform's heading error goes
    // from 1° to about 0° (the base is level and fixed).
    let target = here.gimbal - Vector3::new(0.0, 0.0, 1.0 * DEG);
    for _ in 0..500 {
        p.step(&Command::Servo { gimbal: target }, &mut rng)
            .unwrap();
    }
    let turned = p.truth();
    assert!((turned.gimbal - target).amax() < 1e-9);
    assert!(
        turned.misalignment().z.abs() < 0.01 * DEG,
        "{}",
        turned.misalignment().z / DEG
    );
    // Freeing: hold in stabilized mode; the attitude continues from where it was.
    for _ in 0..1000 {
        let rate = p.truth().attitude.inverse_transform_vector(&omega);
        p.step(&Command::Stabilized { rate }, &mut rng).unwrap();
    }
    assert_eq!(p.mode(), Mode::Stabilized);
    assert!(angle_between(&turned.attitude, &p.truth().attitude) < 1e-9);
    assert!((p.truth().gimbal - turned.gimbal).amax() < 1e-9);
    // Caging again at the current angles: no jump.
    let before = p.truth();
    p.step(
        &Command::Servo {
            gimbal: before.gimbal,
        },
        &mut rng,
    )
    .unwrap();
    assert!(angle_between(&before.attitude, &p.truth().attitude) < 1e-12);
    assert_eq!(p.truth().servo_rate, Some(Vector3::zeros()));
}
