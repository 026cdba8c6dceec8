//! Every algorithm, noiseless, from the paper's initial errors (pitch 3°, roll 2°,
//! heading 1°) settles inside ±3′ on all three channels and stays there; and the two paper
//! algorithms' settle times are the calibrated ones (paper Tables 2 and 4).

mod common;
use common::*;
use gyroalign_align::AlgorithmConfig;
use gyroalign_platform::PlantConfig;

#[test]
fn every_algorithm_settles_and_stays_within_3_arcmin() {
    let pc = PlantConfig::default();
    for cfg in AlgorithmConfig::defaults() {
        let out = run_config(&pc, &cfg, STEPS_600S, 1);
        for (name, c) in ["pitch", "roll", "heading"]
            .iter()
            .zip(out.metrics.channels)
        {
            let t = c
                .settle_time
                .unwrap_or_else(|| panic!("{} {name} never settled", cfg.name()));
            // "Stays": the settle time is the last exit, so the run's last 100 s are all
            // inside the band, and the steady state (after settling) is well inside it.
            assert!(t < 500.0, "{} {name} settled only at {t}", cfg.name());
            let s = c.steady.unwrap();
            assert!(
                s.mean.abs() + 3.0 * s.std < 3.0,
                "{} {name} steady {s:?}",
                cfg.name()
            );
            assert!(
                c.final_error.abs() < 1.0,
                "{} {name} final {}",
                cfg.name(),
                c.final_error
            );
        }
    }
}

/// Settle times are deterministic without noise; pinned to ±0.05 s (five plant steps),
/// they are the values the docs, the README and the paper comparison quote.
#[test]
fn paper_calibration() {
    let pc = PlantConfig::default();
    let cases: [(&str, [f64; 3]); 2] = [
        ("two_stage", [57.94, 163.62, 256.72]),
        ("optimization", [42.09, 42.13, 64.07]),
    ];
    for (cfg, (name, want)) in AlgorithmConfig::defaults().iter().zip(cases) {
        assert_eq!(cfg.name(), name);
        let out = run_config(&pc, cfg, STEPS_600S, 1);
        let got = out.metrics.channels.map(|c| c.settle_time.unwrap());
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).abs() < 0.05,
                "{name}: settle times {got:?}, pinned {want:?}"
            );
        }
    }
}
