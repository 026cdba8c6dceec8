//! Contract: a bad config is an error naming the field, its value and the allowed range,
//! never a panic; configs read from TOML with defaults and reject unknown keys.

mod common;

use gyroalign_platform::{Plant, PlantConfig};

type Edit = Box<dyn FnOnce(&mut PlantConfig)>;

fn error_of(edit: impl FnOnce(&mut PlantConfig)) -> String {
    let mut cfg = PlantConfig::default();
    edit(&mut cfg);
    let e = cfg.validate().expect_err("must be rejected");
    let built = Plant::new(&cfg, &mut common::rng(1)).expect_err("must be rejected");
    assert_eq!(e, built);
    e.to_string()
}

#[test]
fn bad_values_name_their_field() {
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|c| c.dt_s = 0.0),
            "dt_s = 0: must be finite and > 0",
        ),
        (
            Box::new(|c| c.dt_s = -0.01),
            "dt_s = -0.01: must be finite and > 0",
        ),
        (
            Box::new(|c| c.dt_s = f64::NAN),
            "dt_s = NaN: must be finite and > 0",
        ),
        (
            Box::new(|c| c.stabilization_lag_s = -1.0),
            "stabilization_lag_s = -1: must be finite and >= 0",
        ),
        (
            Box::new(|c| c.site.latitude_deg = 90.5),
            "site.latitude_deg = 90.5: must be within [-90, 90] deg",
        ),
        (
            Box::new(|c| c.site.latitude_deg = f64::NAN),
            "site.latitude_deg = NaN: must be within [-90, 90] deg",
        ),
        (
            Box::new(|c| c.gimbal.servo.natural_frequency_hz = -2.0),
            "gimbal.servo.natural_frequency_hz = -2: must be finite and > 0",
        ),
        (
            Box::new(|c| c.gimbal.servo.damping = -0.7),
            "gimbal.servo.damping = -0.7: must be finite and > 0",
        ),
        (
            Box::new(|c| c.gimbal.servo.rate_limit_deg_per_s = f64::NAN),
            "gimbal.servo.rate_limit_deg_per_s = NaN: must be > 0 (inf for no limit)",
        ),
        (
            Box::new(|c| c.gimbal.lock_margin_deg = 90.0),
            "gimbal.lock_margin_deg = 90: must be within (0, 90) deg",
        ),
        (
            Box::new(|c| c.base.sway.frequency_hz[1] = -1.0),
            "base.sway.frequency_hz[1] = -1: must be finite and >= 0",
        ),
        (
            Box::new(|c| c.gyro.noise.arw_deg_per_sqrt_h = f64::NAN),
            "gyro.noise.arw_deg_per_sqrt_h = NaN: must be finite and >= 0, and <= 1e6 in its unit (no inertial sensor comes near; larger values overflow the noise models)",
        ),
        (
            Box::new(|c| c.accel.bias_ug[2] = f64::INFINITY),
            "accel.bias_ug[2] = inf: must be finite",
        ),
        (
            Box::new(|c| c.gyro.misalignment_arcsec.zx = 4000.0),
            "gyro.misalignment_arcsec.zx = 4000: must be within [-3600, 3600] arcsec (a first-order small-angle model)",
        ),
        (
            Box::new(|c| c.initial_misalignment_deg.heading = f64::NAN),
            "initial_misalignment_deg.heading = NaN: must be finite",
        ),
        (
            Box::new(|c| c.site.gravity = gyroalign_platform::earth::GravityModel::Fixed(0.0)),
            "site.gravity.fixed_m_per_s2 = 0: must be > 0 and <= 1000 m/s²",
        ),
        (
            Box::new(|c| c.site.gravity = gyroalign_platform::earth::GravityModel::Fixed(1e308)),
            "site.gravity.fixed_m_per_s2 = 1e308: must be > 0 and <= 1000 m/s²",
        ),
    ];
    for (edit, want) in cases {
        assert_eq!(error_of(edit), want);
    }
}

#[test]
fn ceilings_name_their_field() {
    let cases: Vec<(Edit, &str)> = vec![
        // Noise coefficients have a ceiling (near 1e160 their squares overflowed and the
        // noise vanished), and so does the servo's frequency (1e308 hung the substeps).
        (
            Box::new(|c| c.gyro.noise.arw_deg_per_sqrt_h = 1e160),
            "gyro.noise.arw_deg_per_sqrt_h = 1e160: must be finite and >= 0, and <= 1e6 in its unit (no inertial sensor comes near; larger values overflow the noise models)",
        ),
        (
            Box::new(|c| c.accel.turn_on_bias_sigma_ug = 2e6),
            "accel.turn_on_bias_sigma_ug = 2000000: must be finite and >= 0, and <= 1e6 in its unit (no inertial sensor comes near; larger values overflow the noise models)",
        ),
        (
            Box::new(|c| c.gimbal.servo.natural_frequency_hz = 1e308),
            "gimbal.servo.natural_frequency_hz = 1e308: must be <= 3/dt_s (at most ~950 servo substeps a plant step; 300 Hz at 100 Hz)",
        ),
    ];
    for (edit, want) in cases {
        assert_eq!(error_of(edit), want);
    }
}

#[test]
fn flicker_band_too_high_for_dt_is_named() {
    let mut cfg = PlantConfig {
        dt_s: 0.1, // 10 Hz: flicker_low_hz must be ≤ 0.5 Hz
        ..PlantConfig::default()
    };
    cfg.gyro.noise.flicker_low_hz = 1.0;
    let e = Plant::new(&cfg, &mut common::rng(1))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("gyro.noise.flicker_low_hz = 1: must be <= 1/(20 dt)"),
        "{e}"
    );
}

#[test]
fn initial_gimbal_lock_is_an_error() {
    let mut cfg = PlantConfig::default();
    cfg.initial_misalignment_deg.roll = 88.0;
    let e = Plant::new(&cfg, &mut common::rng(1))
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("gimbal lock: middle gimbal angle = 8"), "{e}");
}

#[test]
fn toml_defaults_and_unknown_keys() {
    let cfg: PlantConfig = toml::from_str("").unwrap();
    assert_eq!(cfg, PlantConfig::default());
    assert_eq!(cfg.dt_s, 0.01);
    let cfg: PlantConfig = toml::from_str(
        r#"
        [site]
        gravity = "wgs84"
        [gyro]
        bias_deg_per_h = [0.01, 0.0, -0.02]
        misalignment_arcsec = { xy = 5.0 }
        [gyro.noise]
        gauss_markov = [{ sigma_deg_per_h = 0.001, correlation_time_s = 100.0 }]
        [base.sway]
        amplitude_deg = [0.01, 0.0, 0.0]
        frequency_hz = [0.7, 0.0, 0.0]
        "#,
    )
    .unwrap();
    assert_eq!(cfg.gyro.misalignment_arcsec.xy, 5.0);
    assert_eq!(cfg.gyro.noise.gauss_markov.len(), 1);
    assert!(cfg.validate().is_ok());
    let e = toml::from_str::<PlantConfig>("[gyro]\nbias_deg_per_hour = [0, 0, 0]\n").unwrap_err();
    assert!(
        e.to_string().contains("unknown field `bias_deg_per_hour`"),
        "{e}"
    );
    let e = toml::from_str::<PlantConfig>("[site]\ngravity = { fixed = 9.81 }\n").unwrap_err();
    assert!(e.to_string().contains("fixed"), "{e}");
    // A per-axis array takes exactly three numbers (serde's reader dropped a fourth).
    for text in [
        "[gyro]\nbias_deg_per_h = [1.0, 2.0, 3.0, 4.0]\n",
        "[base.sway]\nphase_deg = [1.0]\n",
    ] {
        let e = toml::from_str::<PlantConfig>(text).unwrap_err().to_string();
        assert!(
            e.contains("where one per axis (x, y, z), 3, belong"),
            "{text}: {e}"
        );
    }
    // What is written reads back the same.
    let mut cfg = PlantConfig::default();
    cfg.site.gravity = gyroalign_platform::earth::GravityModel::Fixed(9.81);
    cfg.accel.noise.bias_instability_ug = 3.0;
    let text = toml::to_string(&cfg).unwrap();
    assert_eq!(toml::from_str::<PlantConfig>(&text).unwrap(), cfg);
}
