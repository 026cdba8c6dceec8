//! The tables `montecarlo` prints: for each algorithm, the paper's Tables 2–5 shapes —
//! settle time ([`settle_table`]), steady state ([`steady_table`]) — and the final error
//! against the white-noise bound ([`final_table`]), ours beside the paper's values
//! ([`super::paper`]) where it has them. An algorithm is named by its label; the paper's
//! values are its kind's (a labelled `two_stage` is set beside the paper's Tables 2, 3).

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

/// The kind of the algorithm labelled `alg` (its groups say it where it is not `alg`).
fn kind<'a>(s: &'a Summary, alg: &'a str) -> &'a str {
    s.groups
        .iter()
        .find(|g| g.algorithm == alg)
        .and_then(|g| g.kind.as_deref())
        .unwrap_or(alg)
}

/// The algorithm labelled `alg` as a table's title names it: its label, and its kind
/// where that is another name.
fn titled(s: &Summary, alg: &str) -> String {
    match kind(s, alg) {
        k if k == alg => alg.to_string(),
        k => format!("{alg} ({k})"),
    }
}

/// The paper's table numbers for the algorithm of kind `kind`: (settle, steady state).
fn paper_names(kind: &str) -> (&'static str, &'static str) {
    match kind {
        "two_stage" => ("paper Table 2", "paper Table 3"),
        "optimization" => ("paper Table 4", "paper Table 5"),
        _ => ("not in the paper", "not in the paper"),
    }
}

/// Settle time (paper Tables 2, 4): the mean for `none`, the change of the mean for the
/// others, with the share of runs that settled where not all did. `alg`: a label.
pub fn settle_table(s: &Summary, alg: &str) -> String {
    let paper = super::paper::tables(kind(s, alg));
    let tol = s.tolerance_arcmin;
    let title = format!(
        "\n{} — settle time (last exit from ±{tol}′; none: mean, others: change of the mean), ours [{}]",
        titled(s, alg),
        paper_names(kind(s, alg)).0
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
/// `alg`: a label.
pub fn steady_table(s: &Summary, alg: &str) -> String {
    let paper = super::paper::tables(kind(s, alg));
    let title = format!(
        "{} — steady state (last third of the run), std / mean [deg], ours [{}]",
        titled(s, alg),
        paper_names(kind(s, alg)).1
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

/// Final error across runs: RMS with its 95 % interval (× the white-noise bound) and the
/// share within ±tolerance with its Wilson 95 % interval, in whole percent rounded outward
/// (the printed interval holds the computed one). `alg`: a label.
pub fn final_table(s: &Summary, alg: &str) -> String {
    let tol = s.tolerance_arcmin;
    let title = format!(
        "{} — final error across runs: RMS [arcmin] [95 % interval] (× white-noise bound), \
         share within ±{tol}′ [95 % interval]",
        titled(s, alg)
    );
    table(s, &title, 46, alg, &|_, g, ch| {
        let c = &g.channels[ch];
        let b = c
            .rms_over_bound
            .map_or(String::new(), |r| format!(" (×{r:.1})"));
        let rms = c.final_error.rms.map_or("—".into(), |r| format!("{r:.3}"));
        let rms_ci = c
            .final_error
            .rms_ci
            .map_or(String::new(), |[lo, hi]| format!(" [{lo:.3}, {hi:.3}]"));
        let [lo, hi] = c.within_tolerance_ci.map(|v| 100.0 * v);
        let share = format!(
            "{:.0} % [{:.0}, {:.0}]",
            100.0 * c.within_tolerance,
            lo.floor(),
            hi.ceil()
        );
        let cell = format!("{rms}{rms_ci}{b} {share}");
        format!("{cell:>46}")
    })
}

/// Every table of every algorithm of the campaign (by label), in the order of its
/// algorithms.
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
