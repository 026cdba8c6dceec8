//! Contract: a sweep is the full grid of its parameters' values (the first outermost), each
//! point the base campaign with those values set, run on common random numbers: a point
//! that sets the base's own values is the base campaign bit for bit, and a parameter one
//! algorithm ignores leaves that algorithm's records identical at every point.

use gyroalign_align::{Campaign, RunRecord, Study};

const SWEEP: &str = r#"
extends = "paper"
runs = 6
duration_s = 120.0
[[noise_cases]]
name = "white"
gyro = { arw_deg_per_sqrt_h = 0.002, bias_instability_deg_per_h = 0.002 }
accel = { vrw_m_per_s_per_sqrt_h = 0.01 }
[[algorithms]]
[algorithms.two_stage]
[[algorithms]]
[algorithms.kalman]

[study]
kind = "sweep"
parameters = { "algorithms.kalman.update_s" = [0.5, 1.0, 2.0] }
"#;

fn bits(recs: &[RunRecord], algorithm: usize) -> Vec<String> {
    recs.iter()
        .filter(|r| r.algorithm == algorithm)
        .map(|r| format!("{:?}", r.metrics))
        .collect()
}

#[test]
fn common_random_numbers_leave_an_ignored_parameter_without_effect() {
    let s = Study::from_toml(SWEEP).unwrap();
    let mut recs: Vec<Vec<RunRecord>> = Vec::new();
    let r = s
        .run(&mut |_, _, c| {
            let out = c.run_all();
            recs.push(out.clone());
            Ok(out)
        })
        .unwrap();
    assert_eq!(r.points.len(), 3);
    assert_eq!(r.points[0].name, "update_s=0.5");
    assert_eq!(
        r.points.iter().map(|p| p.values[0]).collect::<Vec<_>>(),
        [0.5, 1.0, 2.0]
    );
    // two_stage ignores the Kalman filter's update period: the same records everywhere.
    assert_eq!(bits(&recs[0], 0), bits(&recs[1], 0));
    assert_eq!(bits(&recs[0], 0), bits(&recs[2], 0));
    // The Kalman filter does not.
    assert_ne!(bits(&recs[0], 1), bits(&recs[1], 1));
    assert_ne!(bits(&recs[1], 1), bits(&recs[2], 1));
    // update_s = 1.0 is the base's own value: that point is the base campaign.
    let base = Campaign::new(s.base().clone()).unwrap().run_all();
    assert_eq!(format!("{base:?}"), format!("{:?}", recs[1]));
    assert_eq!(
        r.points[1].summary,
        gyroalign_align::summarize(&Campaign::new(s.base().clone()).unwrap(), &base)
    );
}

#[test]
fn two_parameters_make_the_full_grid_first_outermost() {
    let text = SWEEP.replace(
        r#"parameters = { "algorithms.kalman.update_s" = [0.5, 1.0, 2.0] }"#,
        r#"parameters = { "plant.site.latitude_deg" = { lin = [30, 50, 2] }, "noise_cases.white.scale" = { log = [0.1, 10, 3] } }"#,
    );
    let s = Study::from_toml(&text).unwrap();
    let mut seen = Vec::new();
    let r = s
        .run(&mut |_, _, c| {
            let sc = c.scenario();
            seen.push((
                sc.plant.site.latitude_deg,
                sc.noise_cases[0].gyro.arw_deg_per_sqrt_h,
            ));
            Ok(c.run_all())
        })
        .unwrap();
    assert_eq!(
        r.parameters,
        ["noise_cases.white.scale", "plant.site.latitude_deg"].map(String::from)
    );
    // TOML tables are read in key order: the scale is the first parameter.
    let lat = [30.0, 50.0];
    let arw = [0.1, 1.0, 10.0].map(|k| 0.002 * k);
    let want: Vec<(f64, f64)> = arw.iter().flat_map(|&a| lat.map(|l| (l, a))).collect();
    assert_eq!(seen.len(), 6);
    for ((l, a), (wl, wa)) in seen.iter().zip(&want) {
        assert_eq!(l, wl);
        assert!((a / wa - 1.0).abs() < 1e-12, "{a} vs {wa}");
    }
    assert_eq!(r.points[1].name, "white.scale=0.1, latitude_deg=50");
    // study.csv: a row per point, case, algorithm and channel, the parameters' columns.
    let csv = r.to_csv();
    assert_eq!(csv.lines().count(), 1 + 6 * 2 * 3);
    assert!(csv.starts_with("point,point_name,noise_cases.white.scale,plant.site.latitude_deg,case,algorithm,channel,"), "{}", &csv[..200]);
}
