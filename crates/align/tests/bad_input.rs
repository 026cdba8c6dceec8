//! Bad parameters and impossible sites are errors naming the field, never panics.

use gyroalign_align::{AlgorithmConfig, Datasheet, MAX_GYROCOMPASS_LATITUDE_DEG, Site};
use gyroalign_platform::PlantConfig;

#[test]
fn latitudes_too_close_to_a_pole_are_rejected_by_every_algorithm() {
    for lat in [85.0, -80.5, 90.0] {
        let mut pc = PlantConfig::default();
        pc.site.latitude_deg = lat;
        let site = Site::from_plant(&pc);
        for cfg in AlgorithmConfig::defaults() {
            let e = cfg
                .build(&site, &Datasheet::of(&pc, 600.0))
                .err()
                .unwrap_or_else(|| panic!("{} accepted {lat}°", cfg.name()))
                .to_string();
            assert!(e.starts_with(&format!("site.latitude_deg = {lat}")), "{e}");
            assert!(
                e.contains(&format!("<= {MAX_GYROCOMPASS_LATITUDE_DEG}°")),
                "{e}"
            );
            assert!(e.contains(cfg.name()), "{e}");
        }
    }
    // The limit itself is allowed.
    let mut pc = PlantConfig::default();
    pc.site.latitude_deg = MAX_GYROCOMPASS_LATITUDE_DEG;
    for cfg in AlgorithmConfig::defaults() {
        assert!(
            cfg.build(&Site::from_plant(&pc), &Datasheet::of(&pc, 600.0))
                .is_ok()
        );
    }
}

#[test]
fn bad_parameters_name_the_field() {
    let site = Site::from_plant(&PlantConfig::default());
    let mut cases: Vec<(AlgorithmConfig, &str)> = Vec::new();
    let [mut ts, mut op, mut an, mut ka] = AlgorithmConfig::defaults();
    if let AlgorithmConfig::TwoStage(c) = &mut ts {
        c.gyrocompass.k_heading_per_s = 0.5;
    }
    cases.push((
        ts,
        "two_stage.gyrocompass.k_heading_per_s = 0.5: must be < gyrocompass.k1_per_s",
    ));
    if let AlgorithmConfig::Optimization(c) = &mut op {
        c.window_s = f64::NAN;
    }
    cases.push((op, "optimization.window_s = NaN: must be finite and > 0"));
    if let AlgorithmConfig::Analytic(c) = &mut an {
        c.settle_s = -1.0;
    }
    cases.push((an, "analytic.settle_s = -1: must be finite and >= 0"));
    if let AlgorithmConfig::Kalman(c) = &mut ka {
        c.update_s = 0.015;
    }
    cases.push((
        ka,
        "kalman.update_s = 0.015: must be a whole number of plant steps",
    ));
    for (cfg, want) in cases {
        let e = cfg
            .build(&site, &Datasheet::perfect(100.0))
            .err()
            .unwrap()
            .to_string();
        assert!(e.starts_with(want), "{e}");
    }
}

#[test]
fn a_kalman_sensor_source_other_than_scenario_or_a_table_is_refused_by_name() {
    for (value, want) in [
        (
            "\"truth\"",
            "invalid value: string \"truth\", expected \"scenario\" or a table",
        ),
        (
            "3",
            "invalid type: integer `3`, expected \"scenario\" or a table",
        ),
        ("{ arww = 1.0 }", "unknown field `arww`"),
    ] {
        let text = format!("[[algorithms]]\n[algorithms.kalman]\nsensors = {value}\n");
        let e = gyroalign_align::Scenario::from_toml(&text)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("algorithms[0].kalman.sensors") && e.contains(want),
            "{e}"
        );
    }
    // Both forms read back as written.
    for value in ["\"scenario\"", "{ arw_deg_per_sqrt_h = 0.5 }"] {
        let text = format!("[[algorithms]]\n[algorithms.kalman]\nsensors = {value}\n");
        let s = gyroalign_align::Scenario::from_toml(&text).unwrap();
        assert_eq!(
            gyroalign_align::Scenario::from_toml(&s.to_toml()).unwrap(),
            s
        );
    }
}

#[test]
fn a_carousel_rate_out_of_range_or_with_two_positions_is_refused_by_name() {
    use gyroalign_align::KalmanConfig;
    let k = KalmanConfig::default();
    for (cfg, want) in [
        (
            KalmanConfig {
                carousel_rate_deg_per_s: -1.0,
                ..k
            },
            "kalman.carousel_rate_deg_per_s = -1: must be within [0, 90] deg/s",
        ),
        (
            KalmanConfig {
                carousel_rate_deg_per_s: f64::NAN,
                ..k
            },
            "kalman.carousel_rate_deg_per_s = NaN: must be within [0, 90] deg/s",
        ),
        (
            KalmanConfig {
                carousel_rate_deg_per_s: 91.0,
                ..k
            },
            "kalman.carousel_rate_deg_per_s = 91: must be within [0, 90] deg/s",
        ),
        (
            KalmanConfig {
                carousel_rate_deg_per_s: 6.0,
                two_position: true,
                ..k
            },
            "kalman.carousel_rate_deg_per_s = 6: must be 0 with two_position = true",
        ),
        (
            KalmanConfig {
                restart_at_s: -0.5,
                ..k
            },
            "kalman.restart_at_s = -0.5: must be finite and >= 0",
        ),
    ] {
        let e = AlgorithmConfig::Kalman(cfg)
            .validate(0.01)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(want), "{e}");
    }
}

#[test]
fn a_filter_interval_whose_model_overflows_is_refused_not_run_forever() {
    // 1e20 s is a whole number of 0.01 s steps; exp(F·T) of it would never end.
    let cfg = AlgorithmConfig::Kalman(gyroalign_align::KalmanConfig {
        update_s: 1e20,
        ..Default::default()
    });
    let pc = PlantConfig::default();
    let e = cfg
        .build(&Site::from_plant(&pc), &Datasheet::of(&pc, 600.0))
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.starts_with("kalman.update_s = 100000000000000000000: times the site's gravity"),
        "{e}"
    );
}
