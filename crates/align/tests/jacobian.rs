//! The Jacobian of paper eq. 20 (the six readings against a rotation of the platform)
//! against central finite differences, over random attitudes.

use gyroalign_align::algorithms::optimization::jacobian;
use gyroalign_platform::frames::exp_rotation_vector;
use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;

/// Readings `[f; ω]` of a platform at `C_p^n = q`: `C_n^p g^n`, `C_n^p Ω^n`.
fn readings(q: &UnitQuaternion<f64>) -> [Vector3<f64>; 2] {
    let g = Vector3::new(0.0, 0.0, 9.8);
    let om = 7.292115e-5 * Vector3::new(0.0, 52f64.to_radians().cos(), 52f64.to_radians().sin());
    [
        q.inverse_transform_vector(&g),
        q.inverse_transform_vector(&om),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn jacobian_matches_central_differences(
        ax in -1.2f64..1.2, ay in -1.2f64..1.2, az in -3.1f64..3.1,
    ) {
        let q = exp_rotation_vector(&Vector3::new(ax, ay, az));
        let [f, w] = readings(&q);
        let j = jacobian(&f, &w);
        let h = 1e-6;
        for k in 0..3 {
            let mut d = Vector3::zeros();
            d[k] = h;
            let [fp, wp] = readings(&(q * exp_rotation_vector(&d)));
            let [fm, wm] = readings(&(q * exp_rotation_vector(&-d)));
            let df = (fp - fm) / (2.0 * h);
            let dw = (wp - wm) / (2.0 * h);
            // Central differences are exact to O(h²|f|) = 1e-11 g; round-off 1e-16/h ≈ 1e-10
            // relative: tolerances 1e-8 of each vector's magnitude.
            for i in 0..3 {
                prop_assert!((j[(i, k)] - df[i]).abs() < 1e-8 * 9.8, "A{i} ∂δ{k}: {} vs {}", j[(i, k)], df[i]);
                prop_assert!((j[(3 + i, k)] - dw[i]).abs() < 1e-8 * 7.3e-5, "G{i} ∂δ{k}: {} vs {}", j[(3 + i, k)], dw[i]);
            }
        }
    }
}
