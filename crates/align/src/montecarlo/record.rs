//! What a job leaves behind ([`RunRecord`]) and the one list of the runs table's columns
//! ([`run_columns`]: runs.csv, the journal's readers and Python's `runs` columns).

use super::job::Job;
use super::metrics::{CHANNELS, RunMetrics};
use super::run::RunOutcome;
use super::trace::Trace;
use crate::Result;
use serde::{Deserialize, Serialize};

/// The columns of the runs table that identify a run: job index, noise case, algorithm,
/// run, why it failed (empty if it did not).
pub const RUN_ID_COLUMNS: [&str; 5] = ["job", "case", "algorithm", "run", "failure"];

/// The columns of a run's metrics (times in s, angles in arcmin; no value: never settled,
/// failed, or no own estimate): when the algorithm declared itself aligned, then for each
/// of pitch, roll, heading its settle time, steady-state mean and std, final error and the
/// algorithm's own final 1-σ.
pub const METRIC_COLUMNS: [&str; 16] = [
    "aligned_at_s",
    "pitch_settle_s",
    "pitch_steady_mean_arcmin",
    "pitch_steady_std_arcmin",
    "pitch_final_arcmin",
    "pitch_reported_sigma_arcmin",
    "roll_settle_s",
    "roll_steady_mean_arcmin",
    "roll_steady_std_arcmin",
    "roll_final_arcmin",
    "roll_reported_sigma_arcmin",
    "heading_settle_s",
    "heading_steady_mean_arcmin",
    "heading_steady_std_arcmin",
    "heading_final_arcmin",
    "heading_reported_sigma_arcmin",
];

/// Every column of the runs table: [`RUN_ID_COLUMNS`] then [`METRIC_COLUMNS`].
pub fn run_columns() -> impl Iterator<Item = &'static str> {
    RUN_ID_COLUMNS.into_iter().chain(METRIC_COLUMNS)
}

/// The values of [`METRIC_COLUMNS`] for a run's metrics, `aligned_at` and own 1-σ.
pub fn metric_row(
    metrics: Option<&RunMetrics>,
    aligned_at: Option<f64>,
    reported_sigma_arcmin: Option<[f64; 3]>,
) -> [Option<f64>; 16] {
    let mut row = [None; 16];
    row[0] = aligned_at;
    for ch in 0..CHANNELS.len() {
        let c = metrics.map(|m| m.channels[ch]);
        row[1 + 5 * ch..6 + 5 * ch].copy_from_slice(&[
            c.and_then(|c| c.settle_time),
            c.and_then(|c| c.steady.map(|s| s.mean)),
            c.and_then(|c| c.steady.map(|s| s.std)),
            c.map(|c| c.final_error),
            reported_sigma_arcmin.map(|r| r[ch]),
        ]);
    }
    row
}

/// What one job leaves behind (its trajectory only when asked for).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Global job index.
    pub job: u64,
    /// Noise case index.
    pub case: usize,
    /// Algorithm index.
    pub algorithm: usize,
    /// Run index within the case and algorithm.
    pub run: usize,
    /// Metrics; `None` if the run failed.
    pub metrics: Option<RunMetrics>,
    /// Why the run failed (e.g. gimbal lock), if it did.
    pub failure: Option<String>,
    /// When the algorithm declared itself aligned \[s\].
    pub aligned_at: Option<f64>,
    /// The algorithm's own final 1-σ \[arcmin\].
    pub reported_sigma_arcmin: Option<[f64; 3]>,
    /// The run's trajectory, for the first `trace_runs` runs of a group only.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        with = "super::trace::bits"
    )]
    pub trace: Option<Trace>,
}

impl RunRecord {
    /// Takes a run's outcome: its metrics, or why it failed.
    pub(crate) fn finish(&mut self, outcome: Result<RunOutcome>) {
        match outcome {
            Ok(o) => {
                self.metrics = Some(o.metrics);
                self.aligned_at = o.aligned_at;
                self.reported_sigma_arcmin = o.reported_sigma_arcmin;
            }
            Err(e) => self.failure = Some(e.to_string()),
        }
    }
}

impl RunRecord {
    /// The job this record is of.
    pub fn key(&self) -> Job {
        Job {
            case: self.case,
            run: self.run,
            algorithm: self.algorithm,
        }
    }

    /// The values of [`METRIC_COLUMNS`].
    pub fn metric_row(&self) -> [Option<f64>; 16] {
        metric_row(
            self.metrics.as_ref(),
            self.aligned_at,
            self.reported_sigma_arcmin,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_columns_are_named_after_the_channels() {
        for (ch, name) in CHANNELS.iter().enumerate() {
            for (i, what) in [
                "settle_s",
                "steady_mean_arcmin",
                "steady_std_arcmin",
                "final_arcmin",
                "reported_sigma_arcmin",
            ]
            .iter()
            .enumerate()
            {
                assert_eq!(METRIC_COLUMNS[1 + 5 * ch + i], format!("{name}_{what}"));
            }
        }
        assert_eq!(run_columns().count(), 21);
    }
}
