//! Contract: the triads apply paper eqs. 1–2 exactly — scale factor, the six angles of eq. 2
//! with its printed signs, bias, turn-on bias, random scale factor, noise — and quantise.

mod common;

use common::rng;
use gyroalign_platform::sensor::{
    AccelConfig, AccelNoiseConfig, GyroConfig, GyroNoiseConfig, NonOrthogonality,
};
use gyroalign_platform::units::{ARCSEC, DEG_PER_H, PPM, UG};
use nalgebra::Vector3;

const X: Vector3<f64> = Vector3::new(1.0, 2.0, 3.0);
const ZERO: Vector3<f64> = Vector3::new(0.0, 0.0, 0.0);

fn close(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64) -> bool {
    (a - b).amax() <= tol
}

#[test]
fn scale_factor_error_multiplies_each_axis() {
    let cfg = GyroConfig {
        scale_factor_ppm: [100.0, -200.0, 300.0],
        ..GyroConfig::default()
    };
    let t = cfg.build(100.0, &mut rng(1)).unwrap();
    let want = Vector3::new(1.0001, 2.0 * 0.9998, 3.0 * 1.0003);
    assert!(close(&t.output(&X, &ZERO), &want, 1e-15));
}

#[test]
fn non_orthogonality_uses_eq_2_signs_as_printed() {
    let a = [10.0, 20.0, 30.0, 40.0, 50.0, 60.0]; // xy, xz, yx, yz, zy, zx [arcsec]
    let cfg = GyroConfig {
        misalignment_arcsec: NonOrthogonality {
            xy: a[0],
            xz: a[1],
            yx: a[2],
            yz: a[3],
            zy: a[4],
            zx: a[5],
        },
        ..GyroConfig::default()
    };
    let t = cfg.build(100.0, &mut rng(1)).unwrap();
    let [xy, xz, yx, yz, zy, zx] = a.map(|v| v * ARCSEC);
    // M = [[1, Δxz, −Δxy], [−Δyz, 1, Δyx], [Δzy, Δzx, 1]], x = (1, 2, 3).
    let want = Vector3::new(
        1.0 + 2.0 * xz - 3.0 * xy,
        -yz + 2.0 + 3.0 * yx,
        zy + 2.0 * zx + 3.0,
    );
    assert!(close(&t.output(&X, &ZERO), &want, 1e-15));
}

#[test]
fn scale_factor_applies_after_the_angles() {
    // K = diag(1 + ΔS) · M: row i of M scaled by (1 + ΔS_i).
    let cfg = AccelConfig {
        scale_factor_ppm: [0.0, 1000.0, 0.0],
        misalignment_arcsec: NonOrthogonality {
            yz: 100.0,
            ..NonOrthogonality::default()
        },
        ..AccelConfig::default()
    };
    let t = cfg.build(100.0, &mut rng(1)).unwrap();
    let want_y = 1.001 * (-100.0 * ARCSEC + 2.0);
    assert!((t.output(&X, &ZERO).y - want_y).abs() < 1e-15);
}

#[test]
fn bias_is_added_in_its_unit() {
    let g = GyroConfig {
        bias_deg_per_h: [1.0, -2.0, 0.5],
        ..GyroConfig::default()
    }
    .build(100.0, &mut rng(1))
    .unwrap();
    let want = Vector3::new(1.0, -2.0, 0.5) * DEG_PER_H;
    assert!(close(&g.output(&ZERO, &ZERO), &want, 1e-20));
    let a = AccelConfig {
        bias_ug: [50.0, 0.0, -20.0],
        ..AccelConfig::default()
    }
    .build(100.0, &mut rng(1))
    .unwrap();
    let want = Vector3::new(50.0, 0.0, -20.0) * 9.806_65e-6;
    assert!(close(&a.output(&X, &ZERO), &(X + want), 1e-15));
}

#[test]
fn turn_on_bias_and_random_scale_factor_are_drawn_per_run() {
    let cfg = GyroConfig {
        bias_deg_per_h: [1.0, 0.0, 0.0],
        turn_on_bias_sigma_deg_per_h: 0.1,
        scale_factor_sigma_ppm: 50.0,
        ..GyroConfig::default()
    };
    let n = 4000;
    let (mut sum_b, mut sum_b2, mut sum_s2) = (0.0, 0.0, 0.0);
    let mut r = rng(3);
    for _ in 0..n {
        let t = cfg.build(100.0, &mut r).unwrap();
        let b = t.bias().x / DEG_PER_H;
        sum_b += b;
        sum_b2 += (b - 1.0) * (b - 1.0);
        let ds = t.scale_and_misalignment()[(1, 1)] - 1.0;
        sum_s2 += (ds / PPM).powi(2);
        // The random scale factor stays a diagonal: no cross-coupling appears.
        assert_eq!(t.scale_and_misalignment()[(0, 1)], 0.0);
    }
    let n = n as f64;
    // Mean within 4σ/√n, standard deviation within 4·(1/√(2n)) relative.
    assert!((sum_b / n - 1.0).abs() < 4.0 * 0.1 / n.sqrt());
    assert!(((sum_b2 / n).sqrt() / 0.1 - 1.0).abs() < 4.0 / (2.0 * n).sqrt());
    assert!(((sum_s2 / n).sqrt() / 50.0 - 1.0).abs() < 4.0 / (2.0 * n).sqrt());
}

#[test]
fn quantisation_rounds_to_the_nearest_lsb() {
    let a = AccelConfig {
        lsb_ug: 0.1,
        ..AccelConfig::default()
    }
    .build(100.0, &mut rng(1))
    .unwrap();
    let x = Vector3::new(0.26, -0.24, 1.04) * UG;
    let want = Vector3::new(0.3, -0.2, 1.0) * UG;
    assert!(close(&a.output(&x, &ZERO), &want, 1e-21));
    let g = GyroConfig {
        lsb_deg_per_h: 0.01,
        ..GyroConfig::default()
    }
    .build(100.0, &mut rng(1))
    .unwrap();
    let m = g.output(&(Vector3::new(15.0443, 0.0, -3.0) * DEG_PER_H), &ZERO) / DEG_PER_H;
    assert!((m.x - 15.04).abs() < 1e-12 && m.y == 0.0 && (m.z + 3.0).abs() < 1e-12);
}

#[test]
fn input_inverts_the_unquantised_output() {
    let cfg = GyroConfig {
        scale_factor_ppm: [300.0, -100.0, 50.0],
        misalignment_arcsec: NonOrthogonality {
            xy: 20.0,
            zx: -30.0,
            ..NonOrthogonality::default()
        },
        bias_deg_per_h: [0.1, 0.2, 0.3],
        ..GyroConfig::default()
    };
    let t = cfg.build(100.0, &mut rng(1)).unwrap();
    let n = Vector3::new(1e-7, -2e-7, 3e-7);
    let x = t.input(&X, &n);
    assert!(close(&t.output(&x, &n), &X, 1e-15));
}

#[test]
fn white_noise_has_its_random_walk_level() {
    // N [°/√h] → per-sample σ = N·√fs in rad/s.
    let fs = 100.0;
    let g = GyroConfig {
        noise: GyroNoiseConfig {
            arw_deg_per_sqrt_h: 0.01,
            ..GyroNoiseConfig::default()
        },
        ..GyroConfig::default()
    };
    let mut r = rng(5);
    let mut t = g.build(fs, &mut r).unwrap();
    let n = 100_000;
    let var: f64 = (0..n)
        .map(|_| t.measure(&ZERO, &mut r).norm_squared())
        .sum::<f64>()
        / (3 * n) as f64;
    let sigma = 0.01 * gyroalign_platform::units::DEG_PER_SQRT_H * fs.sqrt();
    assert!((var.sqrt() / sigma - 1.0).abs() < 4.0 / (6.0 * n as f64).sqrt());
    // The accelerometer's VRW likewise, m/s/√h.
    let a = AccelConfig {
        noise: AccelNoiseConfig {
            vrw_m_per_s_per_sqrt_h: 0.06,
            ..AccelNoiseConfig::default()
        },
        ..AccelConfig::default()
    };
    let mut t = a.build(fs, &mut r).unwrap();
    let var: f64 = (0..n)
        .map(|_| t.measure(&ZERO, &mut r).norm_squared())
        .sum::<f64>()
        / (3 * n) as f64;
    let sigma = 0.06 / 60.0 * fs.sqrt();
    assert!((var.sqrt() / sigma - 1.0).abs() < 4.0 / (6.0 * n as f64).sqrt());
}
