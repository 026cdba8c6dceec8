//! Contract: the Kalman filters (standing and carousel) told the scenario's sensors (`sensors = "scenario"`, the
//! default) reports a final 1-σ within 15 % of the Monte Carlo RMS of its final error in
//! every channel whose RMS exceeds 0.01′ — each of the paper preset's noise cases,
//! `navigation_grade`, and gyro ARW 0.01 °/√h — and is never overconfident below that;
//! told a fixed datasheet instead, it is (the bug this default fixes).

mod common;
use common::kalman_rows;
use gyroalign_align::{Campaign, Scenario, Summary, summarize};

/// Checks every case and channel of `s`: the reported σ over the RMS.
fn check(s: &Summary) {
    for g in &s.groups {
        for ch in &g.channels {
            let rms = ch.final_error.rms.unwrap();
            let ratio = ch.reported_sigma.unwrap() / rms;
            let at = format!(
                "{} {}: reported {ratio:.3} × RMS {rms:.3e}′",
                g.case, ch.channel
            );
            if rms > 0.01 {
                // 300 runs estimate an RMS to 1/√600 = 4.1 % (Gaussian errors): 15 % is
                // 3.6 of those. Measured 0.91–1.09 (pink heading 0.915).
                assert!((0.85..1.15).contains(&ratio), "{at}");
            } else {
                // Below 0.01′ (noiseless, white, blue, violet at the paper's levels) what is
                // left is the filter's prior and model residue: it may be cautious (up to
                // 7×), not overconfident.
                assert!(ratio > 0.85, "{at}");
            }
        }
    }
}

#[test]
fn told_the_paper_cases_it_reports_its_error() {
    check(&kalman_rows("paper", ""));
}

#[test]
fn told_navigation_grade_it_reports_its_error() {
    check(&kalman_rows("navigation_grade", ""));
}

const ARW: &str = "[[noise_cases]]\nname = \"arw\"\ngyro.arw_deg_per_sqrt_h = 0.01";

#[test]
fn told_an_arw_of_0_01_it_reports_its_error_and_a_datasheet_does_not() {
    check(&kalman_rows("paper", ARW));
    // The old default: the datasheet's ARW 0.001 °/√h, a tenth of the truth (measured:
    // heading σ 3.8′ reported against 9.5′).
    let given =
        format!("{ARW}\n[[algorithms]]\nlabel = \"datasheet\"\n[algorithms.kalman.sensors]");
    let text = format!("extends = \"paper\"\nruns = 300\n{given}\n");
    let c = Campaign::new(Scenario::from_toml(&text).unwrap()).unwrap();
    let h = &summarize(&c, &c.run_all()).groups[0].channels[2];
    let ratio = h.reported_sigma.unwrap() / h.final_error.rms.unwrap();
    assert!(
        ratio < 0.5,
        "a datasheet of a tenth the ARW: reported/RMS {ratio}"
    );
}
