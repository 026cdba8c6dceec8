//! What a study leaves: [`StudyResult`] (study.json), its tidy table (study.csv: one row
//! per point, noise case, algorithm and channel — summary.csv's columns after the point's),
//! a budget's table (budget.csv) and the printed tables.

use super::spec::Requirement;
use crate::report::files::{csv_table, opt};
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
        let name_w = self
            .points
            .iter()
            .map(|p| p.name.len())
            .max()
            .unwrap_or(5)
            .max(5);
        let Some(first) = self.points.first() else {
            return out;
        };
        let group_w = first
            .summary
            .groups
            .iter()
            .map(|g| g.case.len() + g.algorithm.len() + 1)
            .max()
            .unwrap_or(5)
            .max(5);
        let _ = writeln!(
            out,
            "{} study: final error RMS [95 % interval] in arcmin, share within ±{}′",
            self.kind, first.summary.tolerance_arcmin
        );
        let _ = write!(
            out,
            "  {:<name_w$}  {:<group_w$}",
            "point", "case/algorithm"
        );
        for ch in CHANNELS {
            let _ = write!(out, "  {:<24}", format!("{ch} RMS"));
        }
        let _ = write!(out, "  {:<22}", "heading within");
        if let Some(r) = &self.requirement {
            let _ = write!(out, "  {}", r.describe());
        }
        out.push('\n');
        for p in &self.points {
            for g in &p.summary.groups {
                out.push_str(&Self::point_row(p, g, name_w, group_w));
            }
        }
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

    /// One row of the point table: point `p`, group `g`.
    fn point_row(p: &PointResult, g: &GroupSummary, name_w: usize, group_w: usize) -> String {
        let mut out = String::new();
        let _ = write!(
            out,
            "  {:<name_w$}  {:<group_w$}",
            p.name,
            format!("{}/{}", g.case, g.algorithm)
        );
        for c in &g.channels {
            let _ = write!(
                out,
                "  {:<24}",
                with_ci(c.final_error.rms, c.final_error.rms_ci, 3)
            );
        }
        let h = &g.channels[2];
        let _ = write!(
            out,
            "  {:<22}",
            format!(
                "{:.0} % [{:.0}, {:.0}]",
                100.0 * h.within_tolerance,
                100.0 * h.within_tolerance_ci[0],
                100.0 * h.within_tolerance_ci[1]
            )
        );
        if let Some(e) = p
            .requirement
            .iter()
            .find(|e| e.case == g.case && e.algorithm == g.algorithm)
        {
            let _ = write!(
                out,
                "  {} {}",
                with_ci(Some(e.estimate.value), e.estimate.ci, 4),
                if e.met { "met" } else { "not met" }
            );
        }
        out.push('\n');
        out
    }

    fn budget_tables(&self) -> String {
        let mut out = String::from(
            "error budget: final-error RMS of each source alone [arcmin] and its share of the variance\n",
        );
        let w = self
            .budget
            .iter()
            .flat_map(|r| r.parts.iter().map(|p| p.source.len()))
            .max()
            .unwrap_or(6)
            .max(24);
        for r in &self.budget {
            let _ = writeln!(out, "\n  {} / {} — {}", r.case, r.algorithm, r.channel);
            for p in &r.parts {
                let _ = writeln!(
                    out,
                    "    {:<w$}  {:>11.4}  {:>5.1} %",
                    p.source,
                    p.rms,
                    100.0 * p.share
                );
            }
            let _ = writeln!(
                out,
                "    {:<w$}  {:>11.4}\n    {:<w$}  {:>11.4}  (rss / all = {})",
                "root-sum-square",
                r.rss,
                "all sources together",
                r.all_rms,
                r.rss_over_all.map_or("-".into(), |x| format!("{x:.3}"))
            );
            if let Some(d) = r.deterministic {
                let _ = writeln!(out, "    {:<w$}  {:>+11.4}", "no source (transient)", d);
            }
        }
        out
    }
}

/// `v [lo, hi]` with `digits` significant-ish decimals; `-` without a value.
fn with_ci(v: Option<f64>, ci: Option<[f64; 2]>, digits: usize) -> String {
    let Some(v) = v.filter(|v| v.is_finite()) else {
        return "-".into();
    };
    match ci {
        Some([lo, hi]) => format!("{v:.digits$} [{lo:.digits$}, {hi:.digits$}]"),
        None => format!("{v:.digits$}"),
    }
}
