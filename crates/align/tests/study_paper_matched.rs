//! Contract: at the `paper_matched` preset's levels (each colour's case of the paper preset
//! scaled by its `PAPER_MATCHED_SCALES` entry), the two-stage algorithm's heading
//! steady-state std reproduces the paper's Table 3: for every colour the paper's value lies
//! inside the Student-t 95 % interval of our mean within-run std over 100 runs (seed 2022),
//! measured as the scales were solved (`studies/paper_matched_*.toml`,
//! `docs/paper_matched.md`): the colour's case alone, two-stage only, settling band widened
//! to ±600′ so that no run's steady state is cut off by the paper's ±3′ band.

use gyroalign_align::report::paper::TWO_STAGE;
use gyroalign_align::{Campaign, PAPER_MATCHED_SCALES, Stats, preset};

#[test]
fn two_stage_heading_steady_std_matches_table_3() {
    let matched = preset("paper_matched").unwrap();
    assert_eq!((matched.runs, matched.seed), (100, 2022));
    for case in matched.noise_cases.iter().filter(|c| c.name != "none") {
        // The solve's campaign: this case alone — so it is case 0 and draws the solve's
        // random streams (common random numbers) — 100 runs, two-stage, ±600′. On the
        // streams of the preset's own case index (1–5) the estimate is an independent
        // sample: it differs from the solve's by up to ~2.4 standard errors of the
        // difference (blue: 1.17′ against 1.08′), the sampling uncertainty of the scales
        // themselves, which their 95 % intervals in the doc give. Here the estimate at the
        // rounded scale sits within 2 % (the solve's bracket) + 0.5 % (3 digits) of the
        // paper's value, while the interval's half-width is 4–9 % of it: no extra tolerance.
        let mut s = matched.clone();
        s.noise_cases.retain(|c| c.name == case.name);
        s.algorithms.retain(|a| a.label() == "two_stage");
        s.tolerance_arcmin = 600.0;
        let c = Campaign::new(s).unwrap();
        let stds: Vec<f64> = c
            .run_all()
            .iter()
            .filter_map(|r| r.metrics.and_then(|m| m.channels[2].steady).map(|x| x.std))
            .collect();
        assert_eq!(stds.len(), 100, "{}: every run settles in ±600′", case.name);
        let st = Stats::of(&stds);
        let ([lo, hi], mean) = (st.mean_ci.unwrap(), st.mean.unwrap());
        let paper_deg = TWO_STAGE
            .steady
            .iter()
            .find(|row| row.0 == case.name)
            .and_then(|row| row.1)
            .unwrap()[2];
        let paper = 60.0 * paper_deg;
        eprintln!(
            "{}: ours {mean:.3}′ [{lo:.3}, {hi:.3}], paper {paper:.3}′",
            case.name
        );
        assert!(
            (lo..=hi).contains(&paper),
            "{}: paper {paper:.3}′ outside our [{lo:.3}, {hi:.3}]′ (mean {mean:.3}′, scales {:?})",
            case.name,
            PAPER_MATCHED_SCALES
        );
    }
}
