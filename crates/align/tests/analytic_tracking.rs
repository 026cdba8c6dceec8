//! Contract: the analytic algorithm, tracking once aligned (the default: a growing window
//! whose sums turn with the platform, solved again each time its averaging time grows by
//! 15 %), reaches the white-noise bound of the whole run — its 600 s heading RMS within
//! 1.2× N/(Ω cos L √T) for T = 600 s — where holding after the 20 s refinement is ×5.5
//! (√(600/20)); it declares itself aligned at the same moment either way.

use gyroalign_align::{Campaign, Scenario, summarize};

const BOTH: &str = r#"
extends = "paper"
runs = 300
[[noise_cases]]
name = "white"
gyro = { arw_deg_per_sqrt_h = 0.005 }
accel = { vrw_m_per_s_per_sqrt_h = 0.005 }
[[algorithms]]
[algorithms.analytic]
[[algorithms]]
label = "analytic_hold"
[algorithms.analytic]
track = false
"#;

#[test]
fn tracking_reaches_the_bound_of_the_whole_run() {
    let c = Campaign::new(Scenario::from_toml(BOTH).unwrap()).unwrap();
    let recs = c.run_all();
    let s = summarize(&c, &recs);
    let ratio = |g: usize, ch: usize| s.groups[g].channels[ch].rms_over_bound.unwrap();
    // 300 runs estimate an RMS to 1/√600 = 4.1 %: below 1.2 by far more than 3σ when the
    // ratio is 1.0 (measured 1.004); a ratio under 0.88 (3σ below 1) would beat the bound.
    let heading = ratio(0, 2);
    assert!(
        (0.88..1.2).contains(&heading),
        "tracking heading RMS / bound = {heading}"
    );
    for ch in 0..2 {
        let tilt = ratio(0, ch);
        assert!(
            (0.88..1.2).contains(&tilt),
            "tracking channel {ch}: RMS / bound = {tilt}"
        );
    }
    // Holding keeps the 20 s window's error: √(600/20) = 5.48 times the bound, ± 3σ.
    let hold = ratio(1, 2);
    assert!(
        (5.48 * 0.88..5.48 * 1.12).contains(&hold),
        "holding heading RMS / bound = {hold}"
    );
    // Tracking starts once aligned: the declared alignment time is the same.
    for (t, h) in recs.iter().step_by(2).zip(recs.iter().skip(1).step_by(2)) {
        assert_eq!(t.aligned_at, h.aligned_at);
    }
}
