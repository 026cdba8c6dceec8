//! The files a finished campaign folder holds besides its journal: `runs.csv` (one row per
//! run, [`crate::run_columns`]), `summary.json` and `summary.csv` (per case, algorithm and
//! channel), and `traces/<case>-<algorithm>-<run>.csv` (one row per trace sample,
//! [`crate::TRACE_COLUMNS`]). [`outputs`] makes them all from the records;
//! [`crate::CampaignFolder::finish`] writes them.

use super::summary::summarize;
use crate::{Campaign, RunRecord, TRACE_COLUMNS, Trace, run_columns};
use std::fmt::Write;

/// A number as the files write it (shortest round-trip form), nothing for no value.
pub(crate) fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// One row per run, in the order given.
pub fn runs_csv(c: &Campaign, records: &[RunRecord]) -> String {
    let s = c.scenario();
    let cases = s.case_names();
    let mut out = run_columns().collect::<Vec<_>>().join(",");
    out.push('\n');
    for r in records {
        let _ = write!(
            out,
            "{},{},{},{},{}",
            r.job,
            cases[r.case],
            s.algorithms[r.algorithm].name(),
            r.run,
            r.failure.as_deref().unwrap_or("").replace([',', '\n'], ";"),
        );
        for v in r.metric_row() {
            let _ = write!(out, ",{}", opt(v));
        }
        out.push('\n');
    }
    out
}

/// A trajectory as CSV: a header of [`TRACE_COLUMNS`], a row per sample.
pub fn trace_csv(t: &Trace) -> String {
    let mut out = TRACE_COLUMNS.join(",");
    out.push('\n');
    for row in t.rows() {
        let cells: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The trace files of `records` that have a trace: (path in the folder, contents).
pub fn trace_files(c: &Campaign, records: &[RunRecord]) -> Vec<(String, String)> {
    let s = c.scenario();
    let cases = s.case_names();
    records
        .iter()
        .filter_map(|r| {
            let t = r.trace.as_ref()?;
            let name = format!(
                "traces/{}-{}-{}.csv",
                cases[r.case],
                s.algorithms[r.algorithm].name(),
                r.run
            );
            Some((name, trace_csv(t)))
        })
        .collect()
}

/// The result files of `records`: for a whole campaign (every job once, in job order)
/// runs.csv, summary.csv, summary.json and the traces; for a shard (`whole = false`) its
/// runs.csv and traces only (its summary is the merge's).
pub fn outputs(c: &Campaign, records: &[RunRecord], whole: bool) -> Vec<(String, String)> {
    let mut files = vec![("runs.csv".to_string(), runs_csv(c, records))];
    if whole {
        let sum = summarize(c, records);
        files.push(("summary.csv".into(), sum.to_csv()));
        files.push(("summary.json".into(), sum.to_json()));
    }
    files.extend(trace_files(c, records));
    files
}
