//! Contract: `solve` finds where a Monte Carlo statistic crosses its requirement, and its
//! 95 % interval holds the true boundary — here an analytic one. With only a random
//! turn-on gyro bias of σ per axis, the two-stage gyrocompass's heading error at 600 s is
//! the east-gyro bias over the horizontal Earth rate, ψ = −ε_E / (Ω cos L) (Titterton &
//! Weston, *Strapdown Inertial Navigation Technology*, 2nd ed., §10.3), Gaussian of
//! σ/(Ω cos L); P(|ψ| ≤ 3′) ≥ 0.95 ⇔ σ ≤ 3′·Ω cos L / 1.96.

use gyroalign_align::Study;

/// Earth rate \[rad/s\] (WGS-84, as the plant's).
const OMEGA: f64 = 7.292_115e-5;

fn study(latitude_deg: f64) -> String {
    format!(
        r#"
extends = "paper"
runs = 400
[plant.site]
latitude_deg = {latitude_deg}
[[noise_cases]]
name = "bias_only"
[[algorithms]]
[algorithms.two_stage]

[study]
kind = "solve"
parameter = "plant.gyro.turn_on_bias_sigma_deg_per_h"
range = [0.0005, 0.05]
tolerance = 0.02
requirement = {{ channel = "heading", statistic = "share_within", at_s = 600.0, tolerance_arcmin = 3.0, at_least = 0.95 }}
"#
    )
}

#[test]
fn the_solved_bias_interval_holds_the_analytic_boundary_at_two_latitudes() {
    for lat in [30.0f64, 60.0] {
        let s = Study::from_toml(&study(lat)).unwrap();
        let r = s.run(&mut |_, _, c| Ok(c.run_all())).unwrap();
        let sol = r.solution.expect("a solve has a solution");
        let arcmin = (3.0f64 / 60.0).to_radians();
        let truth = arcmin * OMEGA * lat.to_radians().cos() / 1.959_964;
        let truth_deg_per_h = truth.to_degrees() * 3600.0;
        assert!(sol.converged, "{lat}: {sol:?}");
        assert!(!sol.ci_reaches_range_end, "{lat}: {sol:?}");
        assert!(
            sol.ci[0] <= truth_deg_per_h && truth_deg_per_h <= sol.ci[1],
            "latitude {lat}: the analytic σ = {truth_deg_per_h:.5} °/h is outside the solved interval {:?} (value {:.5})",
            sol.ci,
            sol.value
        );
        // 400 runs: the share's interval is about ±2 %, which is ±8 % of σ here (the
        // share falls 0.95 → 0.93 over σ → 1.08σ): the interval is that narrow, not wider.
        let width = (sol.ci[1] - sol.ci[0]) / truth_deg_per_h;
        assert!(
            width < 0.35,
            "latitude {lat}: interval {:?} is {width:.2} of σ",
            sol.ci
        );
        // Every point the solver ran is a point of the study, in the order it ran them.
        assert_eq!(r.points.len(), sol.evaluations);
    }
}
