//! Contract: WGS-84 normal gravity (Somigliana) and the Earth rate match published values,
//! and the plant's accelerometers see the gravity model chosen in the config.

mod common;

use common::{perfect, plant};
use gyroalign_platform::Command;
use gyroalign_platform::earth::{EARTH_RATE, GravityModel, earth_rate_n, normal_gravity};
use gyroalign_platform::units::{DEG, DEG_PER_H};
use nalgebra::Vector3;

#[test]
fn somigliana_against_published_values() {
    // NIMA TR8350.2 table 3.4 (γ_e, γ_p).
    assert!((normal_gravity(0.0, 0.0) - 9.780_325_335_9).abs() < 1e-10);
    assert!((normal_gravity(90.0 * DEG, 0.0) - 9.832_184_937_9).abs() < 1e-10);
    assert!((normal_gravity(-90.0 * DEG, 0.0) - 9.832_184_937_9).abs() < 1e-10);
    // At 45° the closed form gives 9.806 197 77 m/s². The often quoted 9.806 199 comes from
    // the 1980 series formula 9.780327(1 + 0.0053024 sin²L − 0.0000058 sin²2L) (GRS80,
    // rounded γ_e), 1.2e-6 away: that value is checked to 2e-6, ours to 1e-8.
    let g45 = normal_gravity(45.0 * DEG, 0.0);
    assert!((g45 - 9.806_199).abs() < 2e-6, "{g45}");
    assert!((g45 - 9.806_197_77).abs() < 1e-8, "{g45}");
    // Height: about −3.086e-6 m/s² per metre, i.e. 9.7772 at the equator at 1 km.
    let g1 = normal_gravity(0.0, 1000.0);
    assert!((g1 - (9.780_325_335_9 - 3.0877e-3)).abs() < 2e-5, "{g1}");
}

#[test]
fn earth_rate_is_the_wgs84_value() {
    assert_eq!(EARTH_RATE, 7.292_115e-5);
    assert!((EARTH_RATE / DEG_PER_H - 15.041).abs() < 1e-3);
    let l = 52.0 * DEG;
    let w = earth_rate_n(l);
    assert!((w - Vector3::new(0.0, EARTH_RATE * l.cos(), EARTH_RATE * l.sin())).norm() < 1e-20);
}

#[test]
fn accelerometers_see_the_configured_gravity() {
    for (model, g) in [
        (GravityModel::Wgs84, normal_gravity(52.0 * DEG, 150.0)),
        (GravityModel::Fixed(9.81), 9.81),
    ] {
        let mut cfg = perfect(0.0, 0.0, 0.0);
        cfg.site.height_m = 150.0;
        cfg.site.gravity = model;
        let (mut p, mut rng) = plant(&cfg, 1);
        let m = p
            .step(
                &Command::Servo {
                    gimbal: Vector3::zeros(),
                },
                &mut rng,
            )
            .unwrap();
        assert!((m.accel.z - g).abs() < 1e-14, "{model:?}: {}", m.accel.z);
    }
}
