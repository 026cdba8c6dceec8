//! Contract: an error budget runs every source the scenario has alone (and all, and none),
//! each source off at 10⁻⁹ of itself so every point draws the same numbers; in a linear
//! regime the root-sum-square of the parts is the all-sources RMS up to the sample
//! correlation of independent sources (a few percent at 1,000 runs), and the parts are
//! sorted, their shares summing to one.

use gyroalign_align::Study;

/// The analytic alignment (averages: linear in the sensor errors) with four independent
/// sources of comparable size on each channel.
const LINEAR: &str = r#"
extends = "paper"
runs = 1000
duration_s = 120.0
[plant.gyro]
turn_on_bias_sigma_deg_per_h = 0.01
[plant.accel]
turn_on_bias_sigma_ug = 20.0
[[noise_cases]]
name = "white"
gyro = { arw_deg_per_sqrt_h = 0.00135 }
accel = { vrw_m_per_s_per_sqrt_h = 0.09 }
[[algorithms]]
[algorithms.analytic]

[study]
kind = "budget"
"#;

#[test]
fn in_a_linear_regime_the_parts_add_up_to_the_whole() {
    let s = Study::from_toml(LINEAR).unwrap();
    let r = s.run(&mut |_, _, c| Ok(c.run_all())).unwrap();
    let names: Vec<&str> = r.points.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "all",
            "none",
            "gyro.arw",
            "gyro.turn_on_bias",
            "accel.vrw",
            "accel.turn_on_bias"
        ]
    );
    assert_eq!(
        r.budget.len(),
        3,
        "one row per channel of the one algorithm"
    );
    for row in &r.budget {
        // The ratio's deviation is Σ_{j<k} ρ_jk r_j r_k / Σ r² with sample correlations
        // ρ ~ N(0, 1/n): σ ≤ 1/(2√n) = 1.6 % at n = 1000 for two equal parts; 5 % is 3σ.
        let ratio = row.rss_over_all.unwrap();
        assert!(
            (ratio - 1.0).abs() < 0.05,
            "{} rss/all = {ratio}: {row:?}",
            row.channel
        );
        let shares: f64 = row.parts.iter().map(|p| p.share).sum();
        assert!((shares - 1.0).abs() < 1e-12, "{shares}");
        assert!(
            row.parts.windows(2).all(|w| w[0].rms >= w[1].rms),
            "sorted: {row:?}"
        );
        // Without a source the error is the transient's residue, the same in every run.
        assert!(
            row.deterministic.unwrap().abs() < 1e-3 * row.all_rms,
            "{row:?}"
        );
    }
    // Heading: the two gyro terms (ψ = −ε_E/(Ω cos L): 0.01 °/h → 3.7′ at 52°, and ARW
    // 0.00135 °/√h over the ~74 s the tracking has averaged at its last solve → 3.8′);
    // pitch and roll: the accelerometer's (b/g: 20 µg → 0.069′, VRW 0.09 m/s/√h → 0.066′),
    // each about half the variance.
    for (ch, sensor) in [
        ("pitch", "accel."),
        ("roll", "accel."),
        ("heading", "gyro."),
    ] {
        let row = r.budget.iter().find(|b| b.channel == ch).unwrap();
        for p in &row.parts[..2] {
            assert!(
                p.source.starts_with(sensor) && (0.4..0.6).contains(&p.share),
                "{ch}: {row:?}"
            );
        }
    }
}
