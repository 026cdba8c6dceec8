//! The analytic algorithm reaches the white-noise bound of SPEC §4: with white gyro noise
//! of ARW N only, the heading standard deviation over 1000 seeded runs is
//! N/(Ω cos L·√T) for its (refinement) averaging time T.

mod common;
use common::*;
use gyroalign_align::Site;
use gyroalign_align::white_noise_bound;
use gyroalign_align::{Analytic, AnalyticConfig};
use gyroalign_platform::PlantConfig;

#[test]
fn heading_std_is_the_white_noise_bound() {
    let mut pc = PlantConfig::default();
    pc.gyro.noise.arw_deg_per_sqrt_h = 0.005;
    let site = Site::from_plant(&pc);
    let cfg = AnalyticConfig::default();
    // Both windows and settling waits, and a few seconds of holding.
    let steps =
        ((cfg.window_s + cfg.refine_window_s + 2.0 * cfg.settle_s + 2.0) / pc.dt_s) as usize;
    let runs = 1000;
    let heading: Vec<f64> = (0..runs)
        .map(|seed| {
            let mut alg = Analytic::new(&site, &cfg).unwrap();
            let out = run_once(&pc, &mut alg, steps, seed, None);
            assert!(out.aligned_at.is_some());
            out.metrics.channels[2].final_error
        })
        .collect();
    let arw = 0.005_f64.to_radians() / 60.0;
    let bound = white_noise_bound(
        arw,
        0.0,
        site.omega_north(),
        site.gravity,
        cfg.refine_window_s,
    )[2];
    let s = std(&heading);
    // 1000 runs estimate a standard deviation to 1/√(2·999) = 2.2 %; the issue allows 10 %.
    assert!(
        (s / bound - 1.0).abs() < 0.10,
        "heading std {s}′, bound {bound}′"
    );
    // And no bias: the mean is within 4 standard errors of zero.
    let mean = heading.iter().sum::<f64>() / runs as f64;
    assert!(
        mean.abs() < 4.0 * s / (runs as f64).sqrt(),
        "heading mean {mean}′"
    );
}
