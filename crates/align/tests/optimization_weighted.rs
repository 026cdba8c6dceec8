//! Contract: the optimization algorithm's weighted criterion (each reading over the
//! variance of its window mean) keeps gyro noise out of the tilt — with perfect
//! accelerometers and gyro ARW 0.01 °/√h its pitch and roll RMS at 600 s stay under 1′
//! where the paper's criterion exceeds 5′, and in `navigation_grade` its tilt RMS is within
//! 1.5× the Kalman filter's — while without noise it is the paper's criterion, iteration for
//! iteration (settle times 42.1/42.1/64.1 s, the paper's 45/42/65 s within one iteration),
//! and `criterion = "paper"` (the `paper` preset's) keeps its calibrated settle times.

use gyroalign_align::algorithms::optimization::{Criterion, weights};
use gyroalign_align::{AlgorithmConfig, AlgorithmSpec, Campaign, OptimizationConfig, Scenario};
use gyroalign_align::{Datasheet, Site, Summary, preset, summarize};

/// The weighted criterion's `(ρ, s)` for the first noise case of `sc`.
fn weights_of(sc: &Scenario) -> (f64, f64) {
    let pc = sc.plant_for_case(0);
    let sheet = Datasheet::of(&pc, sc.duration_s);
    weights(
        &Site::from_plant(&pc),
        &OptimizationConfig::default(),
        &sheet,
    )
}

/// The final-error RMS \[arcmin\] of `label` on channel `ch` (0 pitch, 1 roll, 2 heading).
fn rms(s: &Summary, label: &str, ch: usize) -> f64 {
    let g = s.groups.iter().find(|g| g.algorithm == label).unwrap();
    g.channels[ch].final_error.rms.unwrap()
}

fn optimization(label: &str, criterion: Criterion) -> AlgorithmSpec {
    AlgorithmSpec::labelled(
        label,
        AlgorithmConfig::Optimization(OptimizationConfig {
            criterion,
            ..OptimizationConfig::default()
        }),
    )
}

const GYRO_ONLY: &str = r#"
extends = "paper"
runs = 300
[[noise_cases]]
name = "gyro_arw"
gyro = { arw_deg_per_sqrt_h = 0.01 }
[[algorithms]]
label = "weighted"
[algorithms.optimization]
criterion = "weighted"
[[algorithms]]
label = "paper_criterion"
[algorithms.optimization]
criterion = "paper"
"#;

// Tolerances. An RMS estimated from n = 300 runs has a relative standard error of
// 1/√(2n) = 4.1 % (for a near-Gaussian error), so 3σ is 12 %: each bound below sits far
// more than 12 % away from the measured value it guards (the measured numbers are in the
// messages and in docs/optimization.md).

#[test]
fn gyro_noise_does_not_move_the_weighted_tilt() {
    let sc = Scenario::from_toml(GYRO_ONLY).unwrap();
    eprintln!("gyro ARW 0.01: (rho, s) = {:?}", weights_of(&sc));
    let c = Campaign::new(sc).unwrap();
    let s = summarize(&c, &c.run_all());
    let row = |l: &str| [0, 1, 2].map(|ch| rms(&s, l, ch));
    let (w, p) = (row("weighted"), row("paper_criterion"));
    eprintln!("gyro ARW 0.01: weighted RMS {w:?}′, paper {p:?}′");
    // Measured (seed 2022): weighted pitch/roll 0.0052′/0.0055′, 1′ is 180× above; the
    // paper's roll 17.9′, 5′ is 3.6× below — both far outside the 12 % of sampling error.
    assert!(w[0] < 1.0 && w[1] < 1.0, "weighted tilt RMS {w:?}′");
    assert!(p[1] > 5.0, "paper criterion roll RMS {p:?}′");
}

#[test]
fn weighted_tilt_matches_the_kalman_filter_in_navigation_grade() {
    let mut sc = preset("navigation_grade").unwrap();
    sc.runs = 300;
    eprintln!("navigation_grade: (rho, s) = {:?}", weights_of(&sc));
    sc.algorithms
        .push(optimization("paper_criterion", Criterion::Paper));
    let c = Campaign::new(sc).unwrap();
    let s = summarize(&c, &c.run_all());
    let row = |l: &str| [0, 1, 2].map(|ch| rms(&s, l, ch));
    let (w, k, p) = (row("optimization"), row("kalman"), row("paper_criterion"));
    eprintln!("navigation_grade: weighted {w:?}′, kalman {k:?}′, paper {p:?}′");
    // Both tilts are ≈ the accelerometer turn-on bias over g (30 µg ≈ 0.10′). Measured
    // (seed 2022): weighted 0.115′/0.108′, kalman 0.110′/0.107′, a ratio ≤ 1.05; even
    // for independent samples the ratio of two RMS scatters by √2 · 4.1 % = 5.8 %, so
    // 1.5 is > 7σ above it. (The paper's criterion: roll 3.5′.)
    for ch in 0..2 {
        assert!(
            w[ch] < 1.5 * k[ch],
            "channel {ch}: weighted {w:?}′, kalman {k:?}′"
        );
    }
}

/// Without noise the runs are deterministic: settle times are exact to the plant step.
#[test]
fn without_noise_the_weighted_criterion_is_the_papers() {
    let mut sc = preset("paper").unwrap();
    sc.runs = 1;
    sc.noise_cases.truncate(1);
    assert_eq!(sc.noise_cases[0].name, "none");
    let paper = sc.algorithms[1].config.clone();
    assert!(matches!(&paper, AlgorithmConfig::Optimization(o) if o.criterion == Criterion::Paper));
    sc.algorithms = vec![
        AlgorithmSpec::labelled("paper_criterion", paper),
        optimization("weighted", Criterion::Weighted),
    ];
    let c = Campaign::new(sc).unwrap();
    let recs = c.run_all();
    let settle = |i: usize| {
        recs[i]
            .metrics
            .as_ref()
            .unwrap()
            .channels
            .map(|c| c.settle_time.unwrap())
    };
    let (p, w) = (settle(0), settle(1));
    eprintln!("noiseless settle times: paper {p:?} s, weighted {w:?} s");
    // The paper criterion as calibrated (tests/noiseless.rs pins the same, ±5 steps).
    for (g, want) in p.iter().zip([42.09, 42.13, 64.07]) {
        assert!(
            (g - want).abs() < 0.05,
            "paper criterion settle times {p:?}"
        );
    }
    // The weighted one: the paper's Table 4 within one iteration (settle_s + window_s).
    let it = 11.0;
    for (g, table4) in w.iter().zip([45.0, 42.0, 65.0]) {
        assert!((g - table4).abs() <= it, "weighted settle times {w:?}");
    }
    // And in fact the same runs: with no noise the floor makes ρ = w and s = 1 exactly.
    assert_eq!(recs[0].metrics, recs[1].metrics);
    assert_eq!(recs[0].aligned_at, recs[1].aligned_at);
}

#[test]
fn criterion_is_read_from_toml_and_an_unknown_one_is_named() {
    let o: OptimizationConfig = toml::from_str("criterion = \"paper\"").unwrap();
    assert_eq!(o.criterion, Criterion::Paper);
    let d: OptimizationConfig = toml::from_str("").unwrap();
    assert_eq!(d.criterion, Criterion::Weighted);
    let bad = "extends = \"paper\"\n[[algorithms]]\n[algorithms.optimization]\ncriterion = \"ml\"";
    let e = Scenario::from_toml(bad).unwrap_err().to_string();
    assert!(e.contains("optimization.criterion"), "{e}");
    assert!(e.contains("paper") && e.contains("weighted"), "{e}");
}
