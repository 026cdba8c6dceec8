//! Contract: gimbal angles round-trip with the attitude, the rate axes are the derivative of
//! the attitude, and gimbal lock is reported as an error, never as a wrong angle.

mod common;

use common::{angle_between, perfect, plant};
use gyroalign_platform::frames::exp_rotation_vector;
use gyroalign_platform::units::DEG;
use gyroalign_platform::{Command, PlatformError, gimbal};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::f64::consts::PI;

const MARGIN: f64 = 5.0 * DEG;

fn wrapped_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * PI);
    d.min(2.0 * PI - d)
}

proptest! {
    #[test]
    fn angles_round_trip(a in -PI..PI, b in -84.0..84.0f64, c in -PI..PI) {
        let angles = Vector3::new(a, b * DEG, c);
        let back = gimbal::angles(&gimbal::attitude(&angles), MARGIN).unwrap();
        for i in 0..3 {
            prop_assert!(wrapped_diff(back[i], angles[i]) < 1e-13, "{i}: {} vs {}", back[i], angles[i]);
        }
    }

    #[test]
    fn attitude_round_trips(r in prop::array::uniform3(-1.8..1.8f64)) {
        let q = exp_rotation_vector(&Vector3::from(r));
        match gimbal::angles(&q, MARGIN) {
            Ok(angles) => prop_assert!(angle_between(&gimbal::attitude(&angles), &q) < 1e-14),
            Err(PlatformError::GimbalLock { middle_deg, .. }) => prop_assert!(middle_deg.abs() > 85.0),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn rate_axes_are_the_derivative(a in -PI..PI, b in -80.0..80.0f64, c in -PI..PI, d in prop::array::uniform3(-1.0..1.0f64)) {
        let angles = Vector3::new(a, b * DEG, c);
        let h = 1e-7;
        let da = Vector3::from(d) * h;
        let rel = gimbal::attitude(&angles).inverse() * gimbal::attitude(&(angles + da));
        let rot = gyroalign_platform::frames::rotation_vector(&rel);
        // First order: the neglected term is ½ (J₀Δ₀ × J₁Δ₁) ≤ |Δ|², plus ~1e-16 round-off.
        prop_assert!((rot - gimbal::rate_axes(&angles) * da).norm() < da.norm_squared() + 1e-15);
    }
}

#[test]
fn lock_is_an_error_from_the_conversion() {
    let q = gimbal::attitude(&Vector3::new(0.3, 88.0 * DEG, -0.2));
    match gimbal::angles(&q, MARGIN) {
        Err(PlatformError::GimbalLock {
            middle_deg,
            limit_deg,
        }) => {
            assert!((middle_deg - 88.0).abs() < 1e-9);
            assert!((limit_deg - 85.0).abs() < 1e-12);
        }
        other => panic!("expected gimbal lock, got {other:?}"),
    }
}

#[test]
fn lock_is_an_error_from_the_plant_in_both_modes() {
    let cfg = perfect(0.0, 0.0, 0.0);
    // Servo mode: drive the middle gimbal towards 88°.
    let (mut p, mut rng) = plant(&cfg, 1);
    let cmd = Command::Servo {
        gimbal: Vector3::new(0.0, 88.0 * DEG, 0.0),
    };
    let err = (0..2000)
        .find_map(|_| p.step(&cmd, &mut rng).err())
        .expect("lock reported");
    assert!(matches!(err, PlatformError::GimbalLock { .. }), "{err}");
    assert!(
        err.to_string()
            .contains("gimbal lock: middle gimbal angle = 85.0"),
        "{err}"
    );
    // Stabilized mode: torque the platform about its y axis (the middle axis here).
    let (mut p, mut rng) = plant(&cfg, 1);
    let cmd = Command::Stabilized {
        rate: Vector3::new(0.0, 10.0 * DEG, 0.0),
    };
    let mut ok_steps = 0;
    let err = loop {
        match p.step(&cmd, &mut rng) {
            Ok(m) => {
                assert!(m.gimbal().y.abs() <= 85.0 * DEG);
                ok_steps += 1;
            }
            Err(e) => break e,
        }
    };
    assert!(matches!(err, PlatformError::GimbalLock { .. }), "{err}");
    // 85° at 10 °/s: 8.5 s = 850 steps.
    assert!((ok_steps - 850i32).abs() <= 1, "{ok_steps}");
}

#[test]
fn plant_gimbal_angles_match_the_conversion() {
    // In stabilized mode the plant forms the readings from its attitude when they are read:
    // they are the exact conversion of its attitude relative to the base, while the
    // platform turns.
    let mut cfg = perfect(3.0, -2.0, 40.0);
    cfg.base.heading_deg = 20.0;
    cfg.base.pitch_deg = 5.0;
    let (mut p, mut rng) = plant(&cfg, 1);
    let cmd = Command::Stabilized {
        rate: Vector3::new(0.02, -0.01, 0.05),
    };
    for _ in 0..5000 {
        let m = p.step(&cmd, &mut rng).unwrap();
        let t = p.truth();
        let exact = gimbal::angles(&(t.base_attitude.inverse() * t.attitude), MARGIN).unwrap();
        assert_eq!(m.gimbal(), exact);
    }
}
