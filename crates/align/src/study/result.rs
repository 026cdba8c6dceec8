//! What a study leaves: [`StudyResult`] (study.json), its tidy table (study.csv: one row
//! per point, noise case, algorithm and channel — summary.csv's columns after the point's),
//! a budget's table (budget.csv) and the printed tables.

use super::spec::Requirement;
use crate::report::files::{csv_table, opt};
use crate::report::grid::{Grid, fixed, sig};
use crate::report::summary::SUMMARY_COLUMNS;
use crate::{CHANNELS, GroupSummary, Summary};
use serde::Serialize;
use std::fmt::Write;

/// A statistic with its 95 % interval (`None`: too few runs for one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    /// The value.
    pub value: f64,
    /// `[lo, hi]`.
    pub ci: Option<[f64; 2]>,
}

/// The requirement's statistic for one noise case and algorithm at one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupEstimate {
    /// Noise case.
    pub case: String,
    /// Algorithm label.
    pub algorithm: String,
    /// The statistic and its interval.
    #[serde(flatten)]
    pub estimate: Estimate,
    /// Whether the value meets the requirement.
    pub met: bool,
}

/// One point of a study: one campaign.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointResult {
    /// Its index (its folder `points/NNN`).
    pub index: usize,
    /// In words: `path=value, …` or a budget's source.
    pub name: String,
    /// The parameters' values (a budget: none).
    pub values: Vec<f64>,
    /// The requirement's statistic per group, if the study has a requirement.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub requirement: Vec<GroupEstimate>,
    /// The campaign's summary (in study.csv's rows and the point's own summary.json, not
    /// in study.json: a grid of many points would repeat it many times).
    #[serde(skip)]
    pub summary: Summary,
}

/// A solved boundary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Solution {
    /// The parameter value where the statistic crosses the threshold.
    pub value: f64,
    /// Its 95 % interval: where the threshold lies inside the statistic's interval.
    pub ci: [f64; 2],
    /// The interval was cut by the end of the range (it may reach further).
    pub ci_reaches_range_end: bool,
    /// Every bracket got narrower than the tolerance within `max_points`.
    pub converged: bool,
    /// Points run.
    pub evaluations: usize,
    /// `(parameter, statistic)` at each point, ascending.
    pub points: Vec<(f64, Estimate)>,
}

/// One source's part of a budget row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BudgetPart {
    /// Its name ([`super::budget::SOURCES`]).
    pub source: String,
    /// RMS over runs of its final error alone (less the deterministic one) \[arcmin\].
    pub rms: f64,
    /// Its share of the sum of the parts' squares.
    pub share: f64,
}

/// The budget of one algorithm's channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BudgetRow {
    /// Noise case.
    pub case: String,
    /// Algorithm label.
    pub algorithm: String,
    /// Channel.
    pub channel: String,
    /// Runs of the all-sources point that finished.
    pub runs: usize,
    /// RMS of the all-sources final error (less the deterministic one) \[arcmin\].
    pub all_rms: f64,
    /// Root-sum-square of the parts \[arcmin\].
    pub rss: f64,
    /// `rss / all_rms`: 1 in a linear regime with independent sources.
    pub rss_over_all: Option<f64>,
    /// The final error without any source (the transient's residue) \[arcmin\].
    pub deterministic: Option<f64>,
    /// Largest first.
    pub parts: Vec<BudgetPart>,
}

/// A finished study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyResult {
    /// `sweep`, `solve` or `budget`.
    pub kind: String,
    /// The parameters' paths (a budget: none).
    pub parameters: Vec<String>,
    /// The requirement, if any.
    pub requirement: Option<Requirement>,
    /// Each point, in the order run (a solve's: in the order bisection asked for them).
    pub points: Vec<PointResult>,
    /// A solve's answer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solution: Option<Solution>,
    /// A budget's rows.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub budget: Vec<BudgetRow>,
}

/// The columns of study.csv before summary.csv's.
pub const POINT_COLUMNS: [&str; 2] = ["point", "point_name"];

/// The columns of study.csv after summary.csv's (filled on the requirement's channel).
pub const REQUIREMENT_COLUMNS: [&str; 4] = [
    "requirement_value",
    "requirement_lo",
    "requirement_hi",
    "requirement_met",
];

/// The columns of budget.csv.
pub const BUDGET_COLUMNS: [&str; 9] = [
    "case",
    "algorithm",
    "channel",
    "source",
    "rms_arcmin",
    "share",
    "all_rms_arcmin",
    "rss_arcmin",
    "rss_over_all",
];

fn ci_cells(ci: Option<[f64; 2]>) -> [String; 2] {
    [opt(ci.map(|c| c[0])), opt(ci.map(|c| c[1]))]
}

impl StudyResult {
    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a study always serialises") + "\n"
    }

    /// study.csv: [`POINT_COLUMNS`], the parameters, summary.csv's columns,
    /// [`REQUIREMENT_COLUMNS`].
    pub fn to_csv(&self) -> String {
        let mut header: Vec<&str> = POINT_COLUMNS.to_vec();
        header.extend(self.parameters.iter().map(String::as_str));
        header.extend(SUMMARY_COLUMNS);
        header.extend(REQUIREMENT_COLUMNS);
        let rows = self.points.iter().flat_map(|p| {
            p.summary.csv_rows().map(move |row| {
                let mut out = vec![p.index.to_string(), p.name.clone()];
                out.extend(p.values.iter().map(|v| format!("{v}")));
                let on_channel = self
                    .requirement
                    .as_ref()
                    .is_some_and(|r| row[2] == CHANNELS[r.channel]);
                let est = p
                    .requirement
                    .iter()
                    .find(|g| on_channel && g.case == row[0] && g.algorithm == row[1]);
                out.extend(row);
                match est {
                    Some(g) => {
                        out.push(opt(Some(g.estimate.value)));
                        out.extend(ci_cells(g.estimate.ci));
                        out.push(g.met.to_string());
                    }
                    None => out.extend(std::iter::repeat_n(String::new(), 4)),
                }
                out
            })
        });
        csv_table(&header, rows)
    }

    /// budget.csv: one row per algorithm, channel and source, largest first.
    pub fn budget_csv(&self) -> String {
        let rows = self.budget.iter().flat_map(|r| {
            r.parts.iter().map(move |p| {
                vec![
                    r.case.clone(),
                    r.algorithm.clone(),
                    r.channel.clone(),
                    p.source.clone(),
                    format!("{}", p.rms),
                    format!("{}", p.share),
                    format!("{}", r.all_rms),
                    format!("{}", r.rss),
                    opt(r.rss_over_all),
                ]
            })
        });
        csv_table(&BUDGET_COLUMNS, rows)
    }

    /// The files a finished study writes: study.json, study.csv (and budget.csv).
    pub fn files(&self) -> Vec<(String, String)> {
        let mut out = vec![
            ("study.json".to_string(), self.to_json()),
            ("study.csv".to_string(), self.to_csv()),
        ];
        if !self.budget.is_empty() {
            out.push(("budget.csv".to_string(), self.budget_csv()));
        }
        out
    }

    /// The tables printed at the end.
    pub fn tables(&self) -> String {
        match self.kind.as_str() {
            "budget" => self.budget_tables(),
            _ => self.point_tables(),
        }
    }

    fn point_tables(&self) -> String {
        let mut out = String::new();
        let Some(first) = self.points.first() else {
            return out;
        };
        let tol = first.summary.tolerance_arcmin;
        let _ = writeln!(
            out,
            "{} study: final error RMS [95 % interval] in arcmin, share within ±{tol}′",
            self.kind
        );
        let mut heads: Vec<String> = vec!["point".into(), "case/algorithm".into()];
        heads.extend(CHANNELS.iter().map(|ch| format!("{ch} RMS")));
        heads.push(format!("heading within ±{tol}′"));
        if let Some(r) = &self.requirement {
            heads.push(r.describe());
        }
        let mut grid = Grid::new(heads).labels(2);
        for p in &self.points {
            for g in &p.summary.groups {
                grid.row(Self::point_row(p, g));
            }
        }
        out += &grid.render();
        if let (Some(s), Some(r)) = (&self.solution, &self.requirement) {
            let _ = writeln!(
                out,
                "\nsolution: {} = {:.4e} [{:.4e}, {:.4e}] (95 %{}) for {}; {} points{}",
                self.parameters[0],
                s.value,
                s.ci[0],
                s.ci[1],
                if s.ci_reaches_range_end {
                    ", cut by the range's end"
                } else {
                    ""
                },
                r.describe(),
                s.evaluations,
                if s.converged {
                    ""
                } else {
                    " (not converged: raise study.max_points or study.tolerance)"
                }
            );
        }
        out
    }

    /// One row of the point table: point `p`, group `g`, each cell its parts.
    fn point_row(p: &PointResult, g: &GroupSummary) -> Vec<Vec<String>> {
        let mut row = vec![
            vec![p.name.clone()],
            vec![format!("{}/{}", g.case, g.algorithm)],
        ];
        row.extend(
            g.channels
                .iter()
                .map(|c| with_ci(c.final_error.rms, c.final_error.rms_ci)),
        );
        let h = &g.channels[2];
        let [lo, hi] = h.within_tolerance_ci.map(|v| 100.0 * v);
        row.push(vec![
            format!("{} %", fixed(100.0 * h.within_tolerance, 0)),
            format!("[{}, {}]", fixed(lo.floor(), 0), fixed(hi.ceil(), 0)),
        ]);
        if let Some(e) = p
            .requirement
            .iter()
            .find(|e| e.case == g.case && e.algorithm == g.algorithm)
        {
            let mut cell = with_ci(Some(e.estimate.value), e.estimate.ci);
            cell.push(if e.met { "met" } else { "not met" }.into());
            row.push(cell);
        }
        row
    }

    fn budget_tables(&self) -> String {
        let mut out = String::from(
            "error budget: final-error RMS of each source alone [arcmin] and its share of the variance\n",
        );
        for r in &self.budget {
            let _ = writeln!(out, "\n  {} / {} — {}", r.case, r.algorithm, r.channel);
            let mut grid = Grid::new(["source", "RMS [arcmin]", "share"]);
            for p in &r.parts {
                grid.row(vec![
                    vec![p.source.clone()],
                    vec![sig(p.rms, 3)],
                    vec![format!("{} %", fixed(100.0 * p.share, 1))],
                ]);
            }
            let ratio = r.rss_over_all.map_or("-".into(), |x| fixed(x, 3));
            grid.row(vec![
                vec!["root-sum-square".into()],
                vec![sig(r.rss, 3)],
                vec![format!("rss / all = {ratio}")],
            ]);
            grid.row(vec![
                vec!["all sources together".into()],
                vec![sig(r.all_rms, 3)],
            ]);
            if let Some(d) = r.deterministic {
                grid.row(vec![vec!["no source (transient)".into()], vec![sig(d, 3)]]);
            }
            out += &grid.render();
        }
        out
    }
}

/// The parts of `v [lo, hi]`, each to 3 significant digits ([`sig`]); `-` without a value.
fn with_ci(v: Option<f64>, ci: Option<[f64; 2]>) -> Vec<String> {
    let Some(v) = v.filter(|v| v.is_finite()) else {
        return vec!["-".into()];
    };
    let mut parts = vec![sig(v, 3)];
    if let Some([lo, hi]) = ci {
        parts.push(format!("[{}, {}]", sig(lo, 3), sig(hi, 3)));
    }
    parts
}
