//! Contract: base sway is passed to the platform in servo mode and isolated in stabilized
//! mode (there only the gimbal angles move).

mod common;

use common::{angle_between, perfect, plant};
use gyroalign_platform::sway::SwayConfig;
use gyroalign_platform::units::DEG;
use gyroalign_platform::{Command, PlantConfig, gimbal};

fn swaying() -> PlantConfig {
    let mut cfg = perfect(1.0, -1.0, 2.0);
    cfg.base.sway = SwayConfig {
        amplitude_deg: [0.1, 0.05, 0.02],
        frequency_hz: [0.5, 0.3, 0.2],
        phase_deg: [0.0, 30.0, 60.0],
        random_sigma_deg: [0.01, 0.0, 0.0],
        random_correlation_time_s: [2.0, 1.0, 1.0],
    };
    cfg
}

#[test]
fn servo_mode_platform_follows_the_base() {
    let cfg = swaying();
    let (mut p, mut rng) = plant(&cfg, 1);
    let hold = Command::Servo {
        gimbal: p.truth().gimbal,
    };
    let start = p.truth().attitude;
    let mut max_motion: f64 = 0.0;
    let mut max_rate: f64 = 0.0;
    for _ in 0..1000 {
        let m = p.step(&hold, &mut rng).unwrap();
        let t = p.truth();
        // Caged: the platform is the base turned by the (constant) gimbal angles.
        let want = t.base_attitude * gimbal::attitude(&t.gimbal);
        assert!(angle_between(&want, &t.attitude) < 1e-14);
        max_motion = max_motion.max(angle_between(&start, &t.attitude));
        max_rate = max_rate.max(m.gyro.norm());
    }
    // The platform swings by about the sway amplitude and the gyros see the sway rate
    // (0.1° at 0.5 Hz: 0.31 °/s peak), far above the Earth rate.
    assert!(max_motion > 0.05 * DEG, "{}", max_motion / DEG);
    assert!(max_rate > 0.2 * DEG, "{}", max_rate / DEG);
}

#[test]
fn servo_gyros_integrate_to_the_swaying_attitude() {
    // Composing the gyro increments reproduces the platform's inertial rotation.
    let cfg = swaying();
    let (mut p, mut rng) = plant(&cfg, 2);
    let hold = Command::Servo {
        gimbal: p.truth().gimbal,
    };
    let dt = cfg.dt_s;
    let omega = cfg.site.earth_rate_n();
    let start = p.truth().attitude;
    let mut inertial = nalgebra::UnitQuaternion::identity();
    let n = 2000;
    for _ in 0..n {
        let m = p.step(&hold, &mut rng).unwrap();
        inertial *= gyroalign_platform::frames::exp_rotation_vector(&(m.gyro * dt));
    }
    // C_p^n(t) = exp(−[Ω×]t) C_p^n(0) · (inertial rotation).
    let t = n as f64 * dt;
    let predicted =
        gyroalign_platform::frames::exp_rotation_vector(&(-omega * t)) * start * inertial;
    assert!(angle_between(&predicted, &p.truth().attitude) < 1e-12);
}

#[test]
fn stabilized_mode_isolates_the_platform() {
    let cfg = swaying();
    let (mut p, mut rng) = plant(&cfg, 1);
    let omega = cfg.site.earth_rate_n();
    let start = p.truth();
    let mut max_gimbal: f64 = 0.0;
    for _ in 0..1000 {
        let rate = p.truth().attitude.inverse_transform_vector(&omega);
        let m = p.step(&Command::Stabilized { rate }, &mut rng).unwrap();
        max_gimbal = max_gimbal.max((m.gimbal() - start.gimbal).amax());
        // The gyros read the command, not the sway.
        assert!((m.gyro - rate).norm() < 1e-18);
    }
    assert!(angle_between(&start.attitude, &p.truth().attitude) < 1e-12);
    // Only the gimbal angles move with the base.
    assert!(max_gimbal > 0.05 * DEG, "{}", max_gimbal / DEG);
}
