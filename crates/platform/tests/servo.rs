//! Contract: in servo mode each gimbal follows its command as the second-order servo does —
//! exactly the linear closed form while no limit is reached, within the rate and
//! acceleration limits when they are.

mod common;

use common::{perfect, plant};
use gyroalign_platform::Command;
use gyroalign_platform::servo::ServoConfig;
use gyroalign_platform::units::DEG;
use nalgebra::Vector3;
use std::f64::consts::{PI, TAU};

#[test]
fn small_step_matches_the_second_order_closed_form() {
    let (fn_hz, zeta) = (0.5, 0.5);
    let mut cfg = perfect(0.0, 0.0, 0.0);
    cfg.gimbal.servo = ServoConfig {
        natural_frequency_hz: fn_hz,
        damping: zeta,
        ..ServoConfig::default()
    };
    let (mut p, mut rng) = plant(&cfg, 1);
    let a0 = p.truth().gimbal;
    // 1 mrad: peak demanded acceleration ω_n²·1e-3 = 0.0099 rad/s², far below 20 °/s².
    let step = 1e-3;
    let cmd = Command::Servo {
        gimbal: a0 + Vector3::new(step, 0.0, 0.0),
    };
    let w = TAU * fn_hz;
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let y = |t: f64| {
        1.0 - (-zeta * w * t).exp()
            * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin())
    };
    let n = 2000; // 20 s
    let mut sim = Vec::with_capacity(n);
    let mut worst: f64 = 0.0;
    for k in 1..=n {
        p.step(&cmd, &mut rng).unwrap();
        let g = p.truth().gimbal;
        let v = (g.x - a0.x) / step;
        sim.push(v);
        worst = worst.max((v - y(k as f64 * cfg.dt_s)).abs());
        assert!((g.y - a0.y).abs() < 1e-15 && (g.z - a0.z).abs() < 1e-15);
    }
    // Exact zero-order-hold discretisation: pointwise equal to round-off.
    assert!(worst < 1e-12, "worst pointwise {worst}");
    // Overshoot: exp(−ζπ/√(1−ζ²)).
    let overshoot = sim.iter().cloned().fold(f64::MIN, f64::max) - 1.0;
    let want = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
    assert!(
        (overshoot / want - 1.0).abs() < 0.01,
        "overshoot {overshoot} vs {want}"
    );
    // 2 % settling time: last exit from the band, simulation vs the closed form on a fine grid.
    let settle_sim = sim
        .iter()
        .rposition(|v| (v - 1.0).abs() > 0.02)
        .map(|k| (k + 1) as f64 * cfg.dt_s)
        .unwrap();
    let fine = 1e-5;
    let settle_exact = (0..(20.0 / fine) as usize)
        .rev()
        .find(|&k| (y(k as f64 * fine) - 1.0).abs() > 0.02)
        .map(|k| k as f64 * fine)
        .unwrap();
    assert!(
        (settle_sim / settle_exact - 1.0).abs() < 0.01,
        "settling {settle_sim} s vs {settle_exact} s"
    );
}

#[test]
fn large_step_respects_the_rate_and_acceleration_limits() {
    let cfg = perfect(0.0, 0.0, 0.0);
    let s = cfg.gimbal.servo;
    let (rate_limit, accel_limit) = (s.rate_limit_deg_per_s * DEG, s.accel_limit_deg_per_s2 * DEG);
    let (mut p, mut rng) = plant(&cfg, 1);
    let target = Vector3::new(30.0, -40.0, 170.0) * DEG;
    let cmd = Command::Servo { gimbal: target };
    let dt = cfg.dt_s;
    let mut prev = Vector3::zeros();
    let (mut max_rate, mut max_accel): (f64, f64) = (0.0, 0.0);
    for _ in 0..4000 {
        p.step(&cmd, &mut rng).unwrap();
        let v = p.truth().servo_rate.unwrap();
        max_rate = max_rate.max(v.amax());
        max_accel = max_accel.max(((v - prev) / dt).amax());
        prev = v;
    }
    assert!(
        max_rate <= rate_limit * (1.0 + 1e-12),
        "rate {max_rate} > {rate_limit}"
    );
    assert!(
        max_accel <= accel_limit * (1.0 + 1e-9),
        "accel {max_accel} > {accel_limit}"
    );
    // The limits were really reached, and the gimbals got there.
    assert!(max_rate > 0.999 * rate_limit && max_accel > 0.999 * accel_limit);
    let g = p.truth().gimbal;
    assert!((g - target).amax() < 1e-9, "{:?}", g - target);
}

#[test]
fn any_dt_works() {
    // Coarse and fine steps reach the same place along the same limited path.
    for dt in [0.001, 0.05, 0.2] {
        let mut cfg = perfect(0.0, 0.0, 0.0);
        cfg.dt_s = dt;
        let (mut p, mut rng) = plant(&cfg, 1);
        let target = Vector3::new(5.0, 0.0, -5.0) * DEG;
        let steps = (20.0 / dt) as usize;
        for _ in 0..steps {
            p.step(&Command::Servo { gimbal: target }, &mut rng)
                .unwrap();
        }
        assert!((p.truth().gimbal - target).amax() < 1e-9, "dt {dt}");
    }
}
