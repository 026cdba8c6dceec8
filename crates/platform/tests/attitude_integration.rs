//! Contract: the attitude integration is exact for a constant rate — large rotations
//! included, no small-angle shortcut — and keeps the quaternion unit over 10⁷ steps.

mod common;

use common::{angle_between, perfect, plant};
use gyroalign_platform::Command;
use gyroalign_platform::frames::exp_rotation_vector;
use gyroalign_platform::units::DEG;
use nalgebra::Vector3;

/// 10 °/s about an axis tilted 30° from z_p: the platform's vertical stays within 60° of
/// the base's, so the middle gimbal never nears lock.
fn fast_rate() -> Vector3<f64> {
    let tilt = 30.0 * DEG;
    Vector3::new(tilt.sin() * 0.6, tilt.sin() * 0.8, tilt.cos()) * (10.0 * DEG)
}

#[test]
fn constant_rate_matches_the_closed_form() {
    let cfg = perfect(3.0, 2.0, 1.0);
    let (mut p, mut rng) = plant(&cfg, 1);
    let c0 = p.truth().attitude;
    let w = fast_rate();
    let omega = cfg.site.earth_rate_n();
    let mut worst: f64 = 0.0;
    for k in 1..=60_000 {
        p.step(&Command::Stabilized { rate: w }, &mut rng).unwrap();
        if k % 7 == 0 || k < 20 {
            let t = k as f64 * cfg.dt_s;
            let exact = exp_rotation_vector(&(-omega * t)) * c0 * exp_rotation_vector(&(w * t));
            worst = worst.max(angle_between(&exact, &p.truth().attitude));
        }
    }
    // 600 s at 10 °/s: 6000° of rotation, exact to round-off.
    assert!(worst < 1e-10, "worst {worst} rad");
    // Tens of degrees after a few seconds, and right: 5 s = 50° about w.
    let (mut p, mut rng) = plant(&cfg, 1);
    for _ in 0..500 {
        p.step(&Command::Stabilized { rate: w }, &mut rng).unwrap();
    }
    let exact = exp_rotation_vector(&(-omega * 5.0)) * c0 * exp_rotation_vector(&(w * 5.0));
    assert!(angle_between(&c0, &exact) > 49.0 * DEG);
    assert!(angle_between(&exact, &p.truth().attitude) < 1e-13);
}

#[test]
fn unit_norm_over_ten_million_steps() {
    // At the pole the Earth turns about the vertical, so the 30° cone stays clear of lock
    // for the whole 28 h.
    let mut cfg = perfect(3.0, 2.0, 1.0);
    cfg.site.latitude_deg = 90.0;
    let (mut p, mut rng) = plant(&cfg, 1);
    let c0 = p.truth().attitude;
    let w = fast_rate();
    let cmd = Command::Stabilized { rate: w };
    let mut worst_norm: f64 = 0.0;
    for k in 1..=10_000_000u64 {
        p.step(&cmd, &mut rng).unwrap();
        if k % 1000 == 0 {
            worst_norm = worst_norm.max((p.truth().attitude.quaternion().norm() - 1.0).abs());
        }
    }
    assert!(worst_norm < 1e-12, "| |q| − 1 | = {worst_norm}");
    // 10⁵ s at 10 °/s is 10⁶ degrees; round-off accumulates at most ~ε per step (1e7 ε ≈
    // 2e-9 rad).
    let t = 1e5;
    let exact =
        exp_rotation_vector(&(-cfg.site.earth_rate_n() * t)) * c0 * exp_rotation_vector(&(w * t));
    let err = angle_between(&exact, &p.truth().attitude);
    assert!(err < 2e-9, "after 1e7 steps: {err} rad");
}
