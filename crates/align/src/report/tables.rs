//! The tables `montecarlo` prints ([`paper_tables`]): for each algorithm, the paper's
//! Tables 2–5 shapes — settle time, steady state — and the final error against the
//! white-noise bound, ours beside the paper's values in
//! brackets where the row is the paper's experiment ([`super::paper::beside`]). An
//! algorithm is named by its label; the paper's values are its kind's (a labelled
//! `two_stage` of the preset's parameters is set beside the paper's Tables 2, 3).
//!
//! Laid out by [`super::grid`]: aligned for any label length, no signed zeros. Angles are
//! in arcmin throughout (the paper's degrees converted), to [`super::grid::sig`] significant
//! digits.

use super::grid::{Grid, fixed, sig, signed};
use super::paper::{PaperTables, beside, experiments};
use super::summary::{ChannelSummary, GroupSummary, Summary};
use crate::Scenario;

/// The channel heads, in the paper's order.
const HEADS: [&str; 3] = ["pitch ν", "roll γ", "heading ψ"];

/// The legend of the final-error table's `(×b)`: what the white-noise bound is (SPEC §4,
/// [`crate::white_noise_bound`]), two lines.
pub const BOUND_LEGEND: &str = "  \
     (×b): the RMS over b, the white-noise bound: the least error that the case's white sensor\n  \
     noise alone allows over the whole run T, heading b = N_g/(Ω cos L √T), tilt b = N_a/(g √T)\n  \
     (N_g the gyro's ARW, N_a the accelerometer's VRW; Titterton & Weston §10.2.3).\n";

/// A cell's parts from its group, its channel (summary and index) and the paper's tables
/// beside its row.
type CellFn = dyn Fn(&GroupSummary, &ChannelSummary, usize, Option<&PaperTables>) -> Vec<String>;

/// One algorithm's rows: the groups of label `alg` with the paper's tables beside each
/// (where the row is the paper's experiment).
struct Rows<'a> {
    groups: Vec<(&'a GroupSummary, Option<&'static PaperTables>)>,
}

impl<'a> Rows<'a> {
    fn new(s: &'a Summary, scenario: &Scenario, paper: &[Scenario], alg: &str) -> Self {
        let groups = s
            .groups
            .iter()
            .filter(|g| g.algorithm == alg)
            .map(|g| (g, beside(paper, scenario, &g.case, alg)))
            .collect();
        Rows { groups }
    }

    /// Whether any row has the paper's values beside it.
    fn any_paper(&self) -> bool {
        self.groups.iter().any(|(_, p)| p.is_some())
    }

    /// The table: a row per group, a cell per channel from `cell(group, channel, paper)`.
    fn grid(&self, cell: &CellFn) -> String {
        let mut g = Grid::new(std::iter::once("noise").chain(HEADS));
        for (gr, p) in &self.groups {
            let mut row = vec![vec![gr.case.clone()]];
            row.extend(
                gr.channels
                    .iter()
                    .enumerate()
                    .map(|(ch, c)| cell(gr, c, ch, *p)),
            );
            g.row(row);
        }
        g.render()
    }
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
        "optimization" => ("paper Table 4", "paper Table 5"),
        _ => ("paper Table 2", "paper Table 3"),
    }
}

/// Settle time (paper Tables 2, 4): the mean for `none`, the change of the mean for the
/// others, with the share of runs that settled where not all did.
fn settle_table(s: &Summary, rows: &Rows, alg: &str) -> String {
    let tol = s.tolerance_arcmin;
    let theirs = if rows.any_paper() {
        format!(", ours [{}]", paper_names(kind(s, alg)).0)
    } else {
        String::new()
    };
    let mut out = format!(
        "\n{} — settle time (last exit from ±{tol}′; none: mean, others: change of the mean){theirs}\n",
        titled(s, alg),
    );
    out += &rows.grid(&|g, c, ch, p| {
        let ours = match (g.case == "none", c.settle_increase_pct, c.settle_time.mean) {
            (false, Some(pct), _) => format!("{} %", signed(pct, 1)),
            (_, _, Some(m)) => format!("{} s", fixed(m, 1)),
            (_, _, None) => "never".into(),
        };
        let few = if c.settled < g.runs {
            format!("({} of {})", c.settled, g.runs)
        } else {
            String::new()
        };
        let paper = p
            .and_then(|p| p.settle(&g.case, ch))
            .map_or(String::new(), |v| {
                if g.case == "none" {
                    format!("[{v} s]")
                } else {
                    format!("[+{v} %]")
                }
            });
        vec![ours, few, paper]
    });
    if rows
        .groups
        .iter()
        .any(|(g, _)| g.channels.iter().any(|c| c.settled < g.runs))
    {
        out += "  (k of n): only k of the n runs settled; the statistic is over those k.\n";
    }
    out
}

/// The paper's value `deg` \[deg\] in arcmin, as exactly as it converts (0.015° → 0.9′).
fn paper_arcmin(deg: f64) -> String {
    let s = format!("{}", (deg * 60.0 * 1e3).round() / 1e3);
    if s == "-0" { "0".into() } else { s }
}

/// Steady state (paper Tables 3, 5): std / mean in arcmin over the last third of a run.
fn steady_table(s: &Summary, rows: &Rows, alg: &str) -> String {
    let theirs = if rows.any_paper() {
        format!(
            ", ours [{}, its degrees converted to arcmin]",
            paper_names(kind(s, alg)).1
        )
    } else {
        String::new()
    };
    let mut out = format!(
        "{} — steady state (last third of the run): std / mean [arcmin]{theirs}\n",
        titled(s, alg),
    );
    out += &rows.grid(&|g, c, ch, p| {
        let am = |v: Option<f64>| v.map_or("—".into(), |x| format!("{}′", sig(x, 2)));
        let mut cell = vec![am(c.steady_std), "/".into(), am(c.steady_mean)];
        if let Some((sd, m)) = p.and_then(|p| p.steady(&g.case, ch)) {
            let sd = sd.map_or("—".into(), |v| format!("{}′", paper_arcmin(v)));
            cell.extend([
                format!("[{sd}"),
                "/".into(),
                format!("{}′]", paper_arcmin(m)),
            ]);
        }
        cell
    });
    out
}

/// Final error across runs: RMS with its 95 % interval (× the white-noise bound) and the
/// share within ±tolerance with its Wilson 95 % interval, in whole percent rounded outward
/// (the printed interval holds the computed one).
fn final_table(s: &Summary, rows: &Rows, alg: &str) -> String {
    let tol = s.tolerance_arcmin;
    let mut out = format!(
        "{} — final error across runs: RMS [arcmin] [95 % interval] (×b: over the white-noise \
         bound), share within ±{tol}′ [95 % interval]\n",
        titled(s, alg)
    );
    out += &rows.grid(&|_, c, _, _| {
        let rms = c.final_error.rms.map_or("—".into(), |r| sig(r, 3));
        let rms_ci = c.final_error.rms_ci.map_or(String::new(), |[lo, hi]| {
            format!("[{}, {}]", sig(lo, 3), sig(hi, 3))
        });
        let b = c
            .rms_over_bound
            .map_or(String::new(), |r| format!("(×{})", fixed(r, 1)));
        let [lo, hi] = c.within_tolerance_ci.map(|v| 100.0 * v);
        let share = format!("{} %", fixed(100.0 * c.within_tolerance, 0));
        let share_ci = format!("[{}, {}]", fixed(lo.floor(), 0), fixed(hi.ceil(), 0));
        vec![rms, rms_ci, b, share, share_ci]
    });
    if rows
        .groups
        .iter()
        .any(|(g, _)| g.channels.iter().any(|c| c.rms_over_bound.is_some()))
    {
        out += BOUND_LEGEND;
    }
    out
}

/// Every table of every algorithm of the campaign of `scenario` (by label), in the order
/// of its algorithms; the paper's values beside the rows that are its experiment.
pub fn paper_tables(s: &Summary, scenario: &Scenario) -> String {
    let paper = experiments();
    let mut algs: Vec<&str> = Vec::new();
    for g in &s.groups {
        if !algs.contains(&g.algorithm.as_str()) {
            algs.push(&g.algorithm);
        }
    }
    algs.iter()
        .map(|alg| {
            let rows = Rows::new(s, scenario, &paper, alg);
            settle_table(s, &rows, alg) + &steady_table(s, &rows, alg) + &final_table(s, &rows, alg)
        })
        .collect()
}
