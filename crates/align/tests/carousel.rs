//! Contract: the default job's `carousel` row (the Kalman filter turning the platform at
//! 6 deg/s, its bias random walks from the scenario) goes through red noise — ≥ 95 % of
//! the paper's red runs within ±3′ of heading at 600 s, where standing still gives 23 % —
//! reaches 1.3× the white-noise bound in `navigation_grade` with its rate random walk ×10,
//! and levels at least as well as the standing `kalman` row.

mod common;
use common::kalman_rows;

/// Tilt RMS of the carousel over the kalman row's is at most this. 300 runs estimate an
/// RMS to 4.1 %: "as good" allows 3σ of that ratio (√2 · 4.1 % · 3 = 17 %); measured 0.1.
const AS_GOOD: f64 = 1.17;

#[test]
fn the_carousel_goes_through_red_noise() {
    let s = kalman_rows("paper", "");
    let red = |label: &str| {
        s.groups
            .iter()
            .find(|g| g.case == "red" && g.algorithm == label)
            .unwrap()
    };
    let (k, c) = (red("kalman"), red("carousel"));
    // 95 % of 300: 285 runs; measured 300 (heading RMS 0.48′, predicted 0.40′).
    let within = c.channels[2].within_tolerance;
    assert!(within >= 0.95, "carousel, red: {within} within ±3′");
    assert!(
        k.channels[2].within_tolerance < 0.5,
        "kalman, red: standing still fails"
    );
    for ch in 0..2 {
        let ratio =
            c.channels[ch].final_error.rms.unwrap() / k.channels[ch].final_error.rms.unwrap();
        assert!(
            ratio < AS_GOOD,
            "red, channel {ch}: carousel/kalman tilt RMS {ratio}"
        );
    }
}

const RRW_X10: &str = r#"
[[noise_cases]]
name = "rrw_x10"
gyro = { arw_deg_per_sqrt_h = 0.002, bias_instability_deg_per_h = 0.003, rrw_deg_per_h_per_sqrt_h = 0.01, angle_quantization_arcsec = 0.05 }
accel = { vrw_m_per_s_per_sqrt_h = 0.005, bias_instability_ug = 5.0 }
"#;

#[test]
fn with_ten_times_the_random_walk_the_carousel_is_near_the_bound() {
    let s = kalman_rows("navigation_grade", RRW_X10);
    let (k, c) = (&s.groups[0], &s.groups[1]);
    assert_eq!(
        (k.algorithm.as_str(), c.algorithm.as_str()),
        ("kalman", "carousel")
    );
    // The bound N/(Ω cos L √T) is 1.82′; the RMS is known to 4.1 %, so 1.3 is > 3σ above
    // the measured 1.165. Standing still: 1.84× (the east-gyro bias and its walk).
    let heading = c.channels[2].rms_over_bound.unwrap();
    assert!(heading <= 1.3, "carousel heading RMS / bound = {heading}");
    for ch in 0..2 {
        let ratio =
            c.channels[ch].final_error.rms.unwrap() / k.channels[ch].final_error.rms.unwrap();
        assert!(
            ratio < AS_GOOD,
            "channel {ch}: carousel/kalman tilt RMS {ratio}"
        );
    }
}
