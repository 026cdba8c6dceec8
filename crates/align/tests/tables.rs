//! Contract: the tables a campaign prints read at a glance — every line of a table is as
//! wide as the others whatever its labels' lengths (in characters: ′ ° ± × ν count one),
//! no number is a signed zero, the steady state is in arcmin (the paper's degrees
//! converted), and the paper's values stand beside a row only where it is the paper's
//! experiment (the plant, run length, band, case and algorithm of the `paper` preset, or
//! of `paper_matched`, the same at the levels that reproduce Table 3).

use gyroalign_align::report::grid::width;
use gyroalign_align::report::paper::{beside, experiments};
use gyroalign_align::{Campaign, Scenario, preset, summarize};

/// The tables of `s` run in full.
fn tables(s: Scenario) -> String {
    let c = Campaign::new(s).unwrap();
    summarize(&c, &c.run_all()).paper_tables(c.scenario())
}

/// The paper preset with `runs` runs of `duration_s` of its two paper algorithms.
fn paper(runs: usize, duration_s: f64) -> Scenario {
    let mut s = preset("paper").unwrap();
    s.runs = runs;
    s.duration_s = duration_s;
    s.algorithms.truncate(2);
    s
}

/// The tables' grids: runs of consecutive lines with a column separator.
fn grids(text: &str) -> Vec<Vec<&str>> {
    let mut out: Vec<Vec<&str>> = Vec::new();
    let mut open = false;
    for line in text.lines() {
        let is_grid = line.contains(" | ") || line.contains("-+-");
        match (is_grid, open) {
            (true, true) => out.last_mut().unwrap().push(line),
            (true, false) => out.push(vec![line]),
            _ => {}
        }
        open = is_grid;
    }
    out
}

#[test]
fn every_line_of_a_table_is_as_wide_for_long_labels() {
    let mut s = paper(2, 60.0);
    s.noise_cases.truncate(2);
    s.noise_cases[1].name = "white_noise_of_a_rather_long_name".into();
    s.algorithms[0].label = Some("two_stage_with_a_label_longer_than_eight".into());
    let text = tables(s);
    let gs = grids(&text);
    // Three tables per algorithm, each a head, a rule and a row per case.
    assert_eq!(gs.len(), 6, "{text}");
    for g in &gs {
        assert_eq!(g.len(), 4, "{text}");
        let w: Vec<usize> = g.iter().map(|l| width(l)).collect();
        assert!(
            w.iter().all(|&x| x == w[0]),
            "widths {w:?}:\n{}",
            g.join("\n")
        );
        // The column separators stand in the same character columns on every line.
        let bars = |l: &str| -> Vec<usize> {
            l.chars()
                .enumerate()
                .filter(|&(_, c)| c == '|' || c == '+')
                .map(|(i, _)| i)
                .collect()
        };
        assert!(g.iter().all(|l| bars(l) == bars(g[0])), "{}", g.join("\n"));
    }
    assert!(
        text.contains("white_noise_of_a_rather_long_name |"),
        "{text}"
    );
}

/// The numbers of `text`: its tokens (split at spaces, brackets, commas, slashes) that read
/// as numbers once their units are taken off.
fn numbers(text: &str) -> Vec<&str> {
    text.split(|c: char| c.is_whitespace() || "[](),/×".contains(c))
        .map(|t| t.trim_end_matches(['′', '%', 's']))
        .filter(|t| t.parse::<f64>().is_ok())
        .collect()
}

#[test]
fn no_signed_zero_in_a_campaign_of_tiny_values() {
    // The paper's levels: steady-state and final errors of 1e-8′ to 1e-2′, settle times
    // that hardly change with the noise — what printed `-0.0000` and `-0.0 %` before.
    let mut s = preset("paper").unwrap();
    s.runs = 3;
    s.duration_s = 120.0;
    let text = tables(s);
    let nums = numbers(&text);
    assert!(nums.len() > 500, "{} numbers", nums.len());
    for t in nums {
        let v: f64 = t.parse().unwrap();
        assert!(!(v == 0.0 && t.starts_with(['-', '+'])), "{t} in:\n{text}");
    }
    assert!(!text.contains("−0"), "{text}");
}

#[test]
fn the_steady_state_is_in_arcmin_with_the_papers_degrees_converted() {
    let text = tables(paper(1, 600.0));
    let steady: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("— steady state"))
        .collect();
    assert_eq!(steady.len(), 2, "{text}");
    for title in steady {
        assert!(
            title.contains("std / mean [arcmin]")
                && title.contains("its degrees converted to arcmin")
                && !title.contains("[deg]"),
            "{title}"
        );
    }
    // Table 3, white, pitch: std 0.015°, mean 0.02° = 0.9′, 1.2′; Table 5, red, roll:
    // 0.27°, -0.013° = 16.2′, -0.78′ (exact conversions, ×60).
    let row = |case: &str, nth: usize| {
        text.lines()
            .filter(|l| l.starts_with(&format!("  {case} ")))
            .nth(nth)
            .unwrap_or_default()
    };
    // The rows of a case: settle, steady, final for two_stage, then for optimization.
    assert!(row("white", 1).contains("[0.9′ / 1.2′]"), "{text}");
    assert!(row("red", 4).contains("[16.2′ / -0.78′]"), "{text}");
}

#[test]
fn the_papers_values_stand_beside_the_paper_preset_only() {
    let text = tables(paper(1, 600.0));
    for want in ["[paper Table 2]", "[paper Table 4]", "[191 s]", "[+16.2 %]"] {
        assert!(text.contains(want), "{want} missing:\n{text}");
    }
    let mut nav = preset("navigation_grade").unwrap();
    nav.runs = 1;
    let text = tables(nav);
    for unwanted in ["paper Table", " s]", " %]", "′]"] {
        assert!(!text.contains(unwanted), "{unwanted}:\n{text}");
    }
}

#[test]
fn the_rule_is_the_experiment_not_the_name() {
    let p = preset("paper").unwrap();
    let x = experiments();
    let on = |s: &Scenario, case: &str, alg: &str| beside(&x, s, case, alg).is_some();
    // Name, runs and seed are not the experiment.
    let mut s = p.clone();
    s.name = "my_copy".into();
    s.runs = 7;
    s.seed = 1;
    assert!(on(&s, "white", "two_stage") && on(&s, "red", "optimization"));
    // Neither the analytic nor the Kalman rows are in the paper.
    assert!(!on(&s, "white", "analytic") && !on(&s, "white", "kalman"));
    // A shorter run, another band, another latitude: not the paper's experiment.
    for edit in [
        (|s: &mut Scenario| s.duration_s = 60.0) as fn(&mut Scenario),
        |s| s.tolerance_arcmin = 6.0,
        |s| s.plant.site.latitude_deg = 45.0,
    ] {
        let mut e = p.clone();
        edit(&mut e);
        assert!(!on(&e, "white", "two_stage"));
    }
    // paper_matched is the experiment at the levels that reproduce Table 3; a case at any
    // other level is not.
    let m = preset("paper_matched").unwrap();
    assert!(on(&m, "none", "two_stage") && on(&m, "red", "optimization"));
    let mut scaled = p.clone();
    let red = scaled
        .noise_cases
        .iter_mut()
        .find(|c| c.name == "red")
        .unwrap();
    red.gyro = red.gyro.scaled(2.0);
    assert!(!on(&scaled, "red", "two_stage") && on(&scaled, "white", "two_stage"));
    // The preset's name on another scenario does not bring the paper's values back.
    let mut n = preset("navigation_grade").unwrap();
    n.name = "paper".into();
    assert!(!on(&n, "navigation_grade", "two_stage"));
}
