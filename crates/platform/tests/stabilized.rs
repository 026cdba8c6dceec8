//! Contract: in stabilized mode the platform's inertial rate is the command minus the gyro
//! error, integrated exactly — it holds its attitude under the right command, matches the
//! closed-form solution with a constant bias, and follows the psi-angle equation.

mod common;

use common::{angle_between, perfect, plant};
use gyroalign_platform::frames::{PitchRollHeading, exp_rotation_vector};
use gyroalign_platform::units::{DEG, DEG_PER_H};
use gyroalign_platform::{Command, PlantConfig};
use nalgebra::{Matrix3, Vector3};

const HOUR_STEPS: usize = 360_000; // one hour at dt = 0.01 s

#[test]
fn perfect_gyros_hold_the_attitude_for_an_hour() {
    let cfg = perfect(30.0, -20.0, 100.0);
    let (mut p, mut rng) = plant(&cfg, 1);
    let start = p.truth().attitude;
    let omega = cfg.site.earth_rate_n();
    for _ in 0..HOUR_STEPS {
        let rate = p.truth().attitude.inverse_transform_vector(&omega);
        p.step(&Command::Stabilized { rate }, &mut rng).unwrap();
    }
    let drift = angle_between(&start, &p.truth().attitude);
    assert!(drift < 1e-9, "drift {drift} rad");
}

/// `C_p^n(t) = exp(−[Ω^n×]t) · C_p^n(0) · exp([ω×]t)`, evaluated directly at t.
fn closed_form(
    cfg: &PlantConfig,
    c0: &nalgebra::UnitQuaternion<f64>,
    w: &Vector3<f64>,
    t: f64,
) -> nalgebra::UnitQuaternion<f64> {
    exp_rotation_vector(&(-cfg.site.earth_rate_n() * t)) * c0 * exp_rotation_vector(&(w * t))
}

#[test]
fn constant_bias_and_command_match_the_closed_form_for_an_hour() {
    let mut cfg = perfect(3.0, 2.0, 1.0);
    let bias = [0.5, -0.3, 1.0];
    cfg.gyro.bias_deg_per_h = bias;
    let (mut p, mut rng) = plant(&cfg, 1);
    let c0 = p.truth().attitude;
    // A torquing command large enough to turn the platform by tens of degrees in an hour.
    let cmd = Vector3::new(20.0, -35.0, 50.0) * DEG_PER_H;
    let w = cmd - Vector3::from(bias) * DEG_PER_H; // ω_ip^p = ω_cmd − ε
    let mut worst: f64 = 0.0;
    for k in 1..=HOUR_STEPS {
        p.step(&Command::Stabilized { rate: cmd }, &mut rng)
            .unwrap();
        if k % 36_000 == 0 {
            let t = k as f64 * cfg.dt_s;
            worst = worst.max(angle_between(
                &closed_form(&cfg, &c0, &w, t),
                &p.truth().attitude,
            ));
        }
    }
    assert!(worst < 1e-9, "worst {worst} rad");
    // The platform did move far: the test is not vacuous.
    assert!(angle_between(&c0, &p.truth().attitude) > 0.5);
}

#[test]
fn small_bias_follows_the_psi_angle_equation() {
    // φ̇ = −Ω×φ − ε (derivation in `frames`): with the aligned platform's command ω_cmd = Ω^n
    // the platform's rate is Ω^n − ε, so ω_np^p = −ε + φ×Ω^n + O(φ²), and φ̇ = ω_np^p to
    // first order.
    //
    // Neglected terms. Exactly, φ̇ = J⁻¹(φ) ω_np^p with J⁻¹ = I + ½[φ×] + O(φ²), and
    // ω_np^p = Ω − ε − exp(−[φ×])Ω = −ε − Ω×φ − ½φ×(φ×Ω) + O(φ³Ω). The second-order rate
    // is at most r₂ = φ_max(ε/2 + Ω φ_max); since −Ω× only rotates the error, the linear
    // solution is off by at most ∫r₂ dt = T·r₂ (plus round-off).
    let mut cfg = perfect(0.0, 0.0, 0.0);
    let eps = Vector3::new(0.02, -0.01, 0.015);
    cfg.gyro.bias_deg_per_h = eps.into();
    let eps = eps * DEG_PER_H;
    cfg.initial_misalignment_deg =
        PitchRollHeading::from_vector(&(Vector3::new(1e-4, -5e-5, 2e-4) / DEG));
    let (mut p, mut rng) = plant(&cfg, 1);
    let phi0 = p.truth().misalignment();
    let omega = cfg.site.earth_rate_n();
    let w = omega.norm();
    let a = (omega / w).cross_matrix();
    // Linear solution: φ(t) = e^{−[Ω×]t}φ₀ − ∫₀ᵗ e^{−[Ω×]s} ds · ε, with
    // e^{−[Ω×]s} = I − sin(ws)A + (1 − cos ws)A², A = [Ω/|Ω| ×].
    let linear = |t: f64| {
        let (s, c) = (w * t).sin_cos();
        let e = Matrix3::identity() - a * s + a * a * (1.0 - c);
        let int = Matrix3::identity() * t - a * ((1.0 - c) / w) + a * a * (t - s / w);
        e * phi0 - int * eps
    };
    let mut phi_max = phi0.norm();
    let mut worst: f64 = 0.0;
    for k in 1..=HOUR_STEPS {
        p.step(&Command::Stabilized { rate: omega }, &mut rng)
            .unwrap();
        if k % 6000 == 0 {
            let t = k as f64 * cfg.dt_s;
            let phi = p.truth().misalignment();
            phi_max = phi_max.max(phi.norm());
            worst = worst.max((phi - linear(t)).norm());
        }
    }
    let t = HOUR_STEPS as f64 * cfg.dt_s;
    let bound = t * phi_max * (eps.norm() / 2.0 + w * phi_max) + 1e-12;
    assert!(worst < bound, "worst {worst}, bound {bound}");
    // First-order motion is far above the bound: the equation is really being tested.
    let moved = (p.truth().misalignment() - phi0).norm();
    assert!(moved > 1000.0 * bound, "moved {moved}, bound {bound}");
}

#[test]
fn stabilization_lag_delays_the_rate_but_not_the_final_turn() {
    // Step the command from the hold rate to a turn about z; with τ = 0.5 s the platform's
    // turn lags the command by τ·ω once the transient is over (first-order lag). At the
    // pole the Earth rate is along z too, so the turn commutes with it and is exact.
    let mut cfg = perfect(0.0, 0.0, 0.0);
    cfg.site.latitude_deg = 90.0;
    cfg.stabilization_lag_s = 0.5;
    let (mut p, mut rng) = plant(&cfg, 1);
    let omega = cfg.site.earth_rate_n();
    let turn = Vector3::new(0.0, 0.0, 0.01); // rad/s
    let steps = 1000; // 10 s = 20 τ
    for _ in 0..steps {
        p.step(&Command::Stabilized { rate: omega + turn }, &mut rng)
            .unwrap();
    }
    let heading = p.truth().misalignment().z;
    let ideal = 0.01 * 10.0;
    let lagged = 0.01 * (10.0 - 0.5 * (1.0 - (-20.0f64).exp()));
    assert!(
        (heading - lagged).abs() < 1e-13,
        "{heading} vs {lagged} (ideal {ideal})"
    );
}
