//! The files a finished campaign folder holds besides its journal: `runs.csv` (one row per
//! run, [`crate::run_columns`]), `summary.json` and `summary.csv` (per case, algorithm and
//! channel), and `traces/<case>-<algorithm>-<run>.csv` (one row per trace sample,
//! [`crate::TRACE_COLUMNS`]); an algorithm is named by its label
//! ([`crate::AlgorithmSpec::label`]) throughout. [`outputs`] makes them all from the records;
//! [`crate::CampaignFolder::finish`] writes them.

use super::summary::summarize;
use crate::{Campaign, RunRecord, TRACE_COLUMNS, Trace, run_columns};

/// A number as the files write it (shortest round-trip form); nothing for no value, and
/// nothing for a non-finite one (as summary.json's `null`).
pub(crate) fn opt(v: Option<f64>) -> String {
    v.filter(|x| x.is_finite())
        .map_or(String::new(), |x| format!("{x}"))
}

/// A CSV table of `header` and `rows`, quoted where a cell needs it (RFC 4180).
pub(crate) fn csv_table<I, R>(header: &[&str], rows: I) -> String
where
    I: IntoIterator<Item = R>,
    R: IntoIterator<Item = String>,
{
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let written = w.write_record(header).and_then(|()| {
        rows.into_iter()
            .try_for_each(|r| w.write_record(r.into_iter().collect::<Vec<_>>()))
    });
    written.expect("writing CSV to memory cannot fail");
    let bytes = w.into_inner().expect("writing CSV to memory cannot fail");
    String::from_utf8(bytes).expect("the cells are UTF-8")
}

/// One row per run, in the order given.
pub fn runs_csv(c: &Campaign, records: &[RunRecord]) -> String {
    let s = c.scenario();
    let cases = s.case_names();
    let header: Vec<&str> = run_columns().collect();
    let rows = records.iter().map(|r| {
        let id = [
            r.job.to_string(),
            cases[r.case].clone(),
            s.algorithms[r.algorithm].label().to_string(),
            r.run.to_string(),
            r.failure.clone().unwrap_or_default(),
        ];
        id.into_iter().chain(r.metric_row().into_iter().map(opt))
    });
    csv_table(&header, rows)
}

/// A trajectory as CSV: a header of [`TRACE_COLUMNS`], a row per sample (no value where
/// there is none: the sensor outputs at t = 0).
pub fn trace_csv(t: &Trace) -> String {
    let rows = t
        .rows()
        .iter()
        .map(|row| row.iter().map(|&v| opt(Some(v))).collect::<Vec<_>>());
    csv_table(&TRACE_COLUMNS, rows)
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
                s.algorithms[r.algorithm].label(),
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
