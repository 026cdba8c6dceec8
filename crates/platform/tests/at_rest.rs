//! Contract: with perfect sensors and the platform at rest in n, the gyros read `C_n^p Ω^n`
//! and the accelerometers `C_n^p g^n` to round-off, at any attitude and in both modes.

mod common;

use common::{perfect, plant};
use gyroalign_platform::{Command, PlantConfig};
use nalgebra::Vector3;
use proptest::prelude::*;

/// Relative round-off allowed on each output: tens of ulps — in servo mode the attitude is
/// rebuilt from the gimbal angles (atan2, sin/cos, three quaternion products), which moves
/// it by ~1e-15 rad from the initial one (measured worst 2e-15). Any model error would be
/// ≥ 1e-9 relative.
const REL: f64 = 1e-14;

fn config(phi: [f64; 3], base: [f64; 3]) -> PlantConfig {
    let mut cfg = perfect(phi[0], phi[1], phi[2]);
    cfg.base.heading_deg = base[0];
    cfg.base.pitch_deg = base[1];
    cfg.base.roll_deg = base[2];
    cfg
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn held_in_servo_mode(
        phi in prop::array::uniform3(-100.0..100.0f64),
        base in prop::array::uniform3(-60.0..60.0f64),
    ) {
        let cfg = config(phi, base);
        let Ok(p) = gyroalign_platform::Plant::new(&cfg, &mut common::rng(1)) else {
            // Gimbal lock at this attitude: nothing to test.
            return Ok(());
        };
        let (mut p, mut rng) = (p, common::rng(2));
        let omega = cfg.site.earth_rate_n();
        let g = Vector3::new(0.0, 0.0, cfg.site.gravity());
        let hold = Command::Servo { gimbal: p.truth().gimbal };
        for _ in 0..3 {
            let m = p.step(&hold, &mut rng).unwrap();
            let c = p.truth().attitude;
            let want_gyro = c.inverse_transform_vector(&omega);
            let want_accel = c.inverse_transform_vector(&g);
            prop_assert!((m.gyro - want_gyro).norm() <= REL * omega.norm(), "gyro {}", (m.gyro - want_gyro).norm());
            prop_assert!((m.accel - want_accel).norm() <= REL * g.norm(), "accel {}", (m.accel - want_accel).norm());
        }
    }

    #[test]
    fn held_in_stabilized_mode(
        phi in prop::array::uniform3(-100.0..100.0f64),
        base in prop::array::uniform3(-60.0..60.0f64),
    ) {
        let cfg = config(phi, base);
        let Ok(mut p) = gyroalign_platform::Plant::new(&cfg, &mut common::rng(1)) else {
            return Ok(());
        };
        let mut rng = common::rng(2);
        let omega = cfg.site.earth_rate_n();
        let g = Vector3::new(0.0, 0.0, cfg.site.gravity());
        for _ in 0..3 {
            // The command that holds the platform: the Earth rate in its own axes (truth).
            let rate = p.truth().attitude.inverse_transform_vector(&omega);
            let m = p.step(&Command::Stabilized { rate }, &mut rng).unwrap();
            let c = p.truth().attitude;
            prop_assert!((m.gyro - c.inverse_transform_vector(&omega)).norm() <= REL * omega.norm());
            prop_assert!((m.accel - c.inverse_transform_vector(&g)).norm() <= REL * g.norm());
        }
    }
}

#[test]
fn level_aligned_platform_reads_the_textbook_values() {
    let cfg = perfect(0.0, 0.0, 0.0);
    let (mut p, mut rng) = plant(&cfg, 1);
    let m = p
        .step(
            &Command::Servo {
                gimbal: Vector3::zeros(),
            },
            &mut rng,
        )
        .unwrap();
    let l = 52f64.to_radians();
    let want = Vector3::new(0.0, 7.292_115e-5 * l.cos(), 7.292_115e-5 * l.sin());
    assert!((m.gyro - want).norm() < 1e-19, "{:?}", m.gyro - want);
    assert!((m.accel - Vector3::new(0.0, 0.0, cfg.site.gravity())).norm() < 1e-15);
}
