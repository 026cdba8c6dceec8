//! The tables `montecarlo` prints: for each algorithm, the paper's Tables 2–5 shapes —
//! settle time ([`settle_table`]), steady state ([`steady_table`]) — and the final error
//! against the white-noise bound ([`final_table`]), ours beside the paper's values
//! ([`super::paper`]) where it has them.

use super::summary::{GroupSummary, Summary};
use std::fmt::Write;

/// One table: a title line, a header, then a row per noise case with a cell per channel
/// (`cell(case, group, channel)`), for the groups of algorithm `alg`.
fn table(
    s: &Summary,
    title: &str,
    width: usize,
    alg: &str,
    cell: &dyn Fn(&str, &GroupSummary, usize) -> String,
) -> String {
    let mut out = format!("{title}\n");
    let _ = write!(out, "  {:<8}", "noise");
    for ch in ["pitch ν", "roll γ", "heading ψ"] {
        let _ = write!(out, " | {ch:^width$}");
    }
    out.push('\n');
    for g in s.groups.iter().filter(|g| g.algorithm == alg) {
        let _ = write!(out, "  {:<8}", g.case);
        for ch in 0..g.channels.len() {
            let _ = write!(out, " | {}", cell(&g.case, g, ch));
        }
        out.push('\n');
    }
    out
}

/// The paper's table numbers for algorithm `alg`: (settle, steady state).
fn paper_names(alg: &str) -> (&'static str, &'static str) {
    match alg {
        "two_stage" => ("paper Table 2", "paper Table 3"),
        "optimization" => ("paper Table 4", "paper Table 5"),
        _ => ("not in the paper", "not in the paper"),
    }
}

/// Settle time (paper Tables 2, 4): the mean for `none`, the change of the mean for the
/// others, with the share of runs that settled where not all did.
pub fn settle_table(s: &Summary, alg: &str) -> String {
    let paper = super::paper::tables(alg);
    let tol = s.tolerance_arcmin;
    let title = format!(
        "\n{alg} — settle time (last exit from ±{tol}′; none: mean, others: change of the mean), ours [{}]",
        paper_names(alg).0
    );
    table(s, &title, 26, alg, &|case, g, ch| {
        let c = &g.channels[ch];
        let ours = match (case == "none", c.settle_increase_pct, c.settle_time.mean) {
            (false, Some(p), _) => format!("{p:+.1} %"),
            (_, _, Some(m)) => format!("{m:.1} s"),
            (_, _, None) => "never".into(),
        };
        let ours = if c.settled < g.runs {
            format!("{ours} ({} of {})", c.settled, g.runs)
        } else {
            ours
        };
        let theirs = paper
            .and_then(|p| p.settle(case, ch))
            .map_or(String::new(), |v| {
                if case == "none" {
                    format!("[{v} s]")
                } else {
                    format!("[+{v} %]")
                }
            });
        format!("{ours:>15} {theirs:>10}")
    })
}

/// Steady state (paper Tables 3, 5): std / mean in degrees over the last third of a run.
pub fn steady_table(s: &Summary, alg: &str) -> String {
    let paper = super::paper::tables(alg);
    let title = format!(
        "{alg} — steady state (last third of the run), std / mean [deg], ours [{}]",
        paper_names(alg).1
    );
    table(s, &title, 34, alg, &|case, g, ch| {
        let c = &g.channels[ch];
        let deg = |v: Option<f64>| v.map_or("—".into(), |x| format!("{:.4}", x / 60.0));
        let ours = format!("{} / {}", deg(c.steady_std), deg(c.steady_mean));
        let theirs = paper
            .and_then(|p| p.steady(case, ch))
            .map_or(String::new(), |(s, m)| {
                format!("[{} / {m}]", s.map_or("—".into(), |s| s.to_string()))
            });
        format!("{ours:>17} {theirs:>16}")
    })
}

/// Final error across runs: RMS (× the white-noise bound) and the share within ±tolerance.
pub fn final_table(s: &Summary, alg: &str) -> String {
    let tol = s.tolerance_arcmin;
    let title = format!(
        "{alg} — final error across runs: RMS [arcmin] (× white-noise bound), share within ±{tol}′"
    );
    table(s, &title, 26, alg, &|_, g, ch| {
        let c = &g.channels[ch];
        let b = c
            .rms_over_bound
            .map_or(String::new(), |r| format!(" (×{r:.1})"));
        let rms = c.final_error.rms.map_or("—".into(), |r| format!("{r:.3}"));
        let cell = format!("{rms}{b} {:.0} %", 100.0 * c.within_tolerance);
        format!("{cell:>26}")
    })
}

/// Every table of every algorithm of the campaign, in the order of its algorithms.
pub fn paper_tables(s: &Summary) -> String {
    let mut algs: Vec<&str> = Vec::new();
    for g in &s.groups {
        if !algs.contains(&g.algorithm.as_str()) {
            algs.push(&g.algorithm);
        }
    }
    algs.iter()
        .map(|alg| settle_table(s, alg) + &steady_table(s, alg) + &final_table(s, alg))
        .collect()
}
