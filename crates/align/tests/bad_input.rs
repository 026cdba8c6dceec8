//! Bad parameters and impossible sites are errors naming the field, never panics.

use gyroalign_align::{AlgorithmConfig, MAX_GYROCOMPASS_LATITUDE_DEG, Site};
use gyroalign_platform::PlantConfig;

#[test]
fn latitudes_too_close_to_a_pole_are_rejected_by_every_algorithm() {
    for lat in [85.0, -80.5, 90.0] {
        let mut pc = PlantConfig::default();
        pc.site.latitude_deg = lat;
        let site = Site::from_plant(&pc);
        for cfg in AlgorithmConfig::defaults() {
            let e = cfg
                .build(&site)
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
        assert!(cfg.build(&Site::from_plant(&pc)).is_ok());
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
        let e = cfg.build(&site).err().unwrap().to_string();
        assert!(e.starts_with(want), "{e}");
    }
}
