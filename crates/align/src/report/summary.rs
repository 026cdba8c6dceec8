//! From per-run records to the campaign's tables: statistics per noise case, algorithm and
//! channel, the paper's Tables 2–5 side by side with ours, and the CSV/JSON files.
//!
//! Every statistic is computed sequentially over the records in job order, so the summary
//! of a campaign is byte-for-byte the same whatever the thread count or sharding.
//!
//! Definitions (per case and algorithm, per channel):
//! * `settle_time`: over the runs that settled (the last exit from ±tolerance; see
//!   [`crate::montecarlo::metrics`]); `settled` counts them. `settle_increase_pct` is the increase of
//!   the mean settle time over the same algorithm's `none` case — the paper's Tables 2, 4.
//! * `steady_std`, `steady_mean`: the mean over runs of each run's standard deviation and
//!   mean after settling — the paper's Tables 3, 5 ("std and mean of the angles in the
//!   steady state after the algorithm"), in arcmin.
//! * `final_error`: across runs, the error at the end of the run: its mean, std and RMS
//!   are the alignment accuracy; `within_tolerance` the fraction of runs ending inside ±tol.
//! * `bound`: the white-noise bound of SPEC §4 over the run length for the case's white
//!   gyro and accelerometer noise, and `final_rms / bound`.
//! * `p95_abs`: the 95th percentile of |final error| — the band that holds 95 % of the runs,
//!   to set against a ±tolerance requirement (the signed `final_error.p95` bounds one side).
//!
//! Every statistic carries its 95 % confidence interval (`*_ci`, `[lo, hi]`, `null` where
//! there is none; [`super::intervals`], `docs/statistics.md`): Student t for the mean, χ²
//! for the std and the RMS (the RMS's assumes zero-mean Gaussian values), order statistics
//! for the median and the percentiles, Wilson for the share within tolerance.

use super::intervals;
use crate::{Campaign, RunRecord, white_noise_bound};
use gyroalign_platform::units::{DEG_PER_SQRT_H, M_PER_S_PER_SQRT_H};
use serde::{Deserialize, Serialize};

/// Order statistics and moments of a sample (`None` when it is empty), each with its 95 %
/// confidence interval (`None` where the sample is too small for one; [`super::intervals`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Sample size.
    pub n: usize,
    /// Mean.
    pub mean: Option<f64>,
    /// Sample standard deviation (`None` below two values).
    pub std: Option<f64>,
    /// Root mean square.
    pub rms: Option<f64>,
    /// Median.
    pub median: Option<f64>,
    /// 95th percentile.
    pub p95: Option<f64>,
    /// Smallest value.
    pub min: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
    /// Student-t interval of the mean (`n ≥ 2`).
    #[serde(default)]
    pub mean_ci: Option<[f64; 2]>,
    /// χ² interval of the standard deviation, for Gaussian values (`n ≥ 2`).
    #[serde(default)]
    pub std_ci: Option<[f64; 2]>,
    /// χ² interval of the RMS, for zero-mean Gaussian values (`n ≥ 1`).
    #[serde(default)]
    pub rms_ci: Option<[f64; 2]>,
    /// Distribution-free order-statistic interval of the median (`n ≥ 6`).
    #[serde(default)]
    pub median_ci: Option<[f64; 2]>,
    /// Distribution-free order-statistic interval of the 95th percentile (`n ≥ 59`).
    #[serde(default)]
    pub p95_ci: Option<[f64; 2]>,
}

/// The `p`-quantile of the ascending, non-empty `s` by linear interpolation between order
/// statistics (Hyndman & Fan type 7).
pub(crate) fn quantile(s: &[f64], p: f64) -> f64 {
    let n = s.len();
    let h = (n as f64 - 1.0) * p;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    s[lo] + frac * (s[(lo + 1).min(n - 1)] - s[lo])
}

impl Stats {
    /// Statistics of `x` (sequential sums in the order given; quantiles by linear
    /// interpolation between order statistics, Hyndman & Fan type 7).
    pub fn of(x: &[f64]) -> Self {
        let n = x.len();
        if n == 0 {
            return Stats {
                n,
                mean: None,
                std: None,
                rms: None,
                median: None,
                p95: None,
                min: None,
                max: None,
                mean_ci: None,
                std_ci: None,
                rms_ci: None,
                median_ci: None,
                p95_ci: None,
            };
        }
        let nf = n as f64;
        let mean = x.iter().sum::<f64>() / nf;
        let std = (n > 1)
            .then(|| (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt());
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / nf).sqrt();
        let mut s = x.to_vec();
        s.sort_by(f64::total_cmp);
        Stats {
            n,
            mean: Some(mean),
            std,
            rms: Some(rms),
            median: Some(quantile(&s, 0.5)),
            p95: Some(quantile(&s, 0.95)),
            min: Some(s[0]),
            max: Some(s[n - 1]),
            mean_ci: std.and_then(|sd| intervals::mean_t(mean, sd, n)),
            std_ci: std.and_then(|sd| intervals::std_chi2(sd, n)),
            rms_ci: intervals::rms_chi2(rms, n),
            median_ci: intervals::quantile_order(&s, 0.5),
            p95_ci: intervals::quantile_order(&s, 0.95),
        }
    }
}

/// One channel of one case and algorithm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelSummary {
    /// "pitch", "roll" or "heading".
    pub channel: String,
    /// Runs that settled.
    pub settled: usize,
    /// Settle time over the settled runs \[s\].
    pub settle_time: Stats,
    /// Increase of the mean settle time over the `none` case \[%\].
    pub settle_increase_pct: Option<f64>,
    /// Mean within-run standard deviation after settling \[arcmin\].
    pub steady_std: Option<f64>,
    /// Mean within-run mean after settling \[arcmin\].
    pub steady_mean: Option<f64>,
    /// Final error across runs \[arcmin\].
    pub final_error: Stats,
    /// Fraction of runs ending within ±tolerance.
    pub within_tolerance: f64,
    /// Wilson 95 % interval of `within_tolerance` (a failed run counts as outside).
    #[serde(default)]
    pub within_tolerance_ci: [f64; 2],
    /// 95th percentile of |final error| \[arcmin\] (`None` without a finished run).
    #[serde(default)]
    pub p95_abs: Option<f64>,
    /// Order-statistic 95 % interval of `p95_abs` (`None` below 59 finished runs).
    #[serde(default)]
    pub p95_abs_ci: Option<[f64; 2]>,
    /// White-noise bound \[arcmin\] (`None` without white noise).
    pub bound: Option<f64>,
    /// RMS final error over the bound.
    pub rms_over_bound: Option<f64>,
    /// The algorithm's own final 1-σ \[arcmin\], if it reports one: its RMS over the
    /// runs, to compare with `final_error.rms`.
    pub reported_sigma: Option<f64>,
}

/// One noise case and algorithm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupSummary {
    /// Noise case name.
    pub case: String,
    /// Algorithm label ([`crate::AlgorithmSpec::label`]; by default its kind).
    pub algorithm: String,
    /// The algorithm's kind (`two_stage`, `optimization`, `analytic`, `kalman`) where its
    /// label is another name; absent (summary.json has no `kind`) where the label is it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// Runs.
    pub runs: usize,
    /// Runs that failed (their reasons in runs.csv).
    pub failed: usize,
    /// Fraction of runs with all three channels settled.
    pub settled_all: f64,
    /// Time when all three channels were settled, over the runs where they were \[s\].
    pub settle_time_all: Stats,
    /// When the algorithm declared itself aligned \[s\], over the runs where it did.
    pub aligned_at: Stats,
    /// Pitch, roll, heading.
    pub channels: Vec<ChannelSummary>,
}

/// The whole campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Campaign seed.
    pub seed: u64,
    /// Runs per group.
    pub runs: usize,
    /// Run length \[s\].
    pub duration_s: f64,
    /// Band ± \[arcmin\].
    pub tolerance_arcmin: f64,
    /// One per case and algorithm, cases outer.
    pub groups: Vec<GroupSummary>,
}

const CHANNELS: [&str; 3] = ["pitch", "roll", "heading"];

/// One channel of one group: `g` its records in run order, `tol` the band \[arcmin\],
/// `bound` the channel's white-noise bound (0: none), `none_mean` the mean settle time of
/// the same algorithm's `none` case (for the increase).
fn channel_summary(
    g: &[&RunRecord],
    ch: usize,
    tol: f64,
    bound: f64,
    none_mean: Option<f64>,
) -> ChannelSummary {
    let ok: Vec<_> = g.iter().filter_map(|r| r.metrics).collect();
    let settle: Vec<f64> = ok
        .iter()
        .filter_map(|m| m.channels[ch].settle_time)
        .collect();
    let steady: Vec<_> = ok.iter().filter_map(|m| m.channels[ch].steady).collect();
    let fin: Vec<f64> = ok.iter().map(|m| m.channels[ch].final_error).collect();
    let fin_stats = Stats::of(&fin);
    let within = fin.iter().filter(|e| e.abs() <= tol).count();
    let mut abs: Vec<f64> = fin.iter().map(|e| e.abs()).collect();
    abs.sort_by(f64::total_cmp);
    let b = (bound > 0.0).then_some(bound);
    let sig: Vec<f64> = g
        .iter()
        .filter_map(|r| r.reported_sigma_arcmin.map(|v| v[ch]))
        .collect();
    let settle_stats = Stats::of(&settle);
    ChannelSummary {
        channel: CHANNELS[ch].into(),
        settled: settle.len(),
        settle_increase_pct: none_mean
            .zip(settle_stats.mean)
            .map(|(base, m)| 100.0 * (m / base - 1.0)),
        settle_time: settle_stats,
        steady_std: Stats::of(&steady.iter().map(|x| x.std).collect::<Vec<_>>()).mean,
        steady_mean: Stats::of(&steady.iter().map(|x| x.mean).collect::<Vec<_>>()).mean,
        within_tolerance: within as f64 / g.len() as f64,
        within_tolerance_ci: intervals::wilson(within, g.len()),
        p95_abs: (!abs.is_empty()).then(|| quantile(&abs, 0.95)),
        p95_abs_ci: intervals::quantile_order(&abs, 0.95),
        bound: b,
        rms_over_bound: b.zip(fin_stats.rms).map(|(b, r)| r / b),
        final_error: fin_stats,
        reported_sigma: Stats::of(&sig).rms,
    }
}

/// The white-noise bound of noise case `case` over the run length, per channel \[arcmin\].
fn case_bound(c: &Campaign, case: usize) -> [f64; 3] {
    let (s, site) = (c.scenario(), c.site());
    let pc = s.plant_for_case(case);
    let arw = pc.gyro.noise.arw_deg_per_sqrt_h * DEG_PER_SQRT_H;
    let vrw = pc.accel.noise.vrw_m_per_s_per_sqrt_h * M_PER_S_PER_SQRT_H;
    white_noise_bound(arw, vrw, site.omega_north(), site.gravity, s.duration_s)
}

/// The summary of a complete campaign. `records` must hold every job once, in job order
/// (as [`crate::Campaign::run_all`] and the merge give them).
pub fn summarize(c: &Campaign, records: &[RunRecord]) -> Summary {
    let s = c.scenario();
    let cases = s.case_names();
    let none_case = cases.iter().position(|c| c == "none");
    // The records of case `case` and algorithm `a`, in run order.
    let group = |case: usize, a: usize| -> Vec<&RunRecord> {
        c.order()
            .group(case, a)
            .map(|g| &records[g as usize])
            .collect()
    };
    let mean_settle = |case: usize, a: usize, ch: usize| -> Option<f64> {
        let v: Vec<f64> = group(case, a)
            .iter()
            .filter_map(|r| r.metrics.and_then(|m| m.channels[ch].settle_time))
            .collect();
        Stats::of(&v).mean
    };
    let mut groups = Vec::new();
    for (ci, case) in cases.iter().enumerate() {
        let bound = case_bound(c, ci);
        for (a, alg) in s.algorithms.iter().enumerate() {
            let g = group(ci, a);
            let ok: Vec<_> = g.iter().filter_map(|r| r.metrics).collect();
            let channels = (0..3)
                .map(|ch| {
                    let none_mean = none_case
                        .filter(|&n| n != ci)
                        .and_then(|n| mean_settle(n, a, ch));
                    channel_summary(&g, ch, s.tolerance_arcmin, bound[ch], none_mean)
                })
                .collect();
            let all: Vec<f64> = ok.iter().filter_map(|m| m.settle_time_all()).collect();
            let aligned: Vec<f64> = g.iter().filter_map(|r| r.aligned_at).collect();
            groups.push(GroupSummary {
                case: case.clone(),
                algorithm: alg.label().into(),
                kind: (alg.label() != alg.config.name()).then(|| alg.config.name().into()),
                runs: g.len(),
                failed: g.len() - ok.len(),
                settled_all: all.len() as f64 / g.len() as f64,
                settle_time_all: Stats::of(&all),
                aligned_at: Stats::of(&aligned),
                channels,
            });
        }
    }
    Summary {
        scenario: s.name.clone(),
        seed: s.seed,
        runs: s.runs,
        duration_s: s.duration_s,
        tolerance_arcmin: s.tolerance_arcmin,
        groups,
    }
}

use super::files::{csv_table, opt};

/// The columns of summary.csv: one row per case, algorithm and channel. The 95 % intervals
/// (`_lo`, `_hi`: [`Stats`], [`ChannelSummary`]) and the signed and absolute final
/// percentiles follow the first 20 columns, so that those keep their places.
pub const SUMMARY_COLUMNS: [&str; 45] = [
    "case",
    "algorithm",
    "channel",
    "runs",
    "failed",
    "settled",
    "settle_mean_s",
    "settle_std_s",
    "settle_median_s",
    "settle_p95_s",
    "settle_increase_pct",
    "steady_std_arcmin",
    "steady_mean_arcmin",
    "final_mean_arcmin",
    "final_std_arcmin",
    "final_rms_arcmin",
    "within_tolerance",
    "bound_arcmin",
    "rms_over_bound",
    "reported_sigma_arcmin",
    "settle_mean_lo_s",
    "settle_mean_hi_s",
    "settle_std_lo_s",
    "settle_std_hi_s",
    "settle_median_lo_s",
    "settle_median_hi_s",
    "settle_p95_lo_s",
    "settle_p95_hi_s",
    "final_mean_lo_arcmin",
    "final_mean_hi_arcmin",
    "final_std_lo_arcmin",
    "final_std_hi_arcmin",
    "final_rms_lo_arcmin",
    "final_rms_hi_arcmin",
    "within_tolerance_lo",
    "within_tolerance_hi",
    "final_median_arcmin",
    "final_median_lo_arcmin",
    "final_median_hi_arcmin",
    "final_p95_arcmin",
    "final_p95_lo_arcmin",
    "final_p95_hi_arcmin",
    "final_p95_abs_arcmin",
    "final_p95_abs_lo_arcmin",
    "final_p95_abs_hi_arcmin",
];

/// The ends of an interval as two cells (empty without one).
fn ends(ci: Option<[f64; 2]>) -> [String; 2] {
    [opt(ci.map(|c| c[0])), opt(ci.map(|c| c[1]))]
}

impl Summary {
    /// Pretty JSON (deterministic: field order fixed, floats in shortest round-trip form).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary always serialises") + "\n"
    }

    /// One row per case, algorithm and channel ([`SUMMARY_COLUMNS`]).
    pub fn to_csv(&self) -> String {
        csv_table(&SUMMARY_COLUMNS, self.csv_rows())
    }

    /// The rows of [`Self::to_csv`]: one per case, algorithm and channel, in
    /// [`SUMMARY_COLUMNS`] order.
    pub fn csv_rows(&self) -> impl Iterator<Item = Vec<String>> + '_ {
        self.groups.iter().flat_map(|g| {
            g.channels.iter().map(move |c| {
                let (st, fe) = (&c.settle_time, &c.final_error);
                let mut row = vec![
                    g.case.clone(),
                    g.algorithm.clone(),
                    c.channel.clone(),
                    g.runs.to_string(),
                    g.failed.to_string(),
                    c.settled.to_string(),
                ];
                row.extend(
                    [
                        st.mean,
                        st.std,
                        st.median,
                        st.p95,
                        c.settle_increase_pct,
                        c.steady_std,
                        c.steady_mean,
                        fe.mean,
                        fe.std,
                        fe.rms,
                        Some(c.within_tolerance),
                        c.bound,
                        c.rms_over_bound,
                        c.reported_sigma,
                    ]
                    .map(opt),
                );
                let w = Some(c.within_tolerance_ci);
                for ci in [
                    st.mean_ci,
                    st.std_ci,
                    st.median_ci,
                    st.p95_ci,
                    fe.mean_ci,
                    fe.std_ci,
                    fe.rms_ci,
                    w,
                ] {
                    row.extend(ends(ci));
                }
                for (v, ci) in [
                    (fe.median, fe.median_ci),
                    (fe.p95, fe.p95_ci),
                    (c.p95_abs, c.p95_abs_ci),
                ] {
                    row.push(opt(v));
                    row.extend(ends(ci));
                }
                row
            })
        })
    }

    /// The paper's Tables 2–5 (for two_stage and optimization) and the same tables for
    /// every other algorithm, ours beside the paper's where the row is the paper's
    /// experiment ([`super::tables`], [`super::paper::beside`]). `scenario`: the campaign's,
    /// the one this summary is of.
    pub fn paper_tables(&self, scenario: &crate::Scenario) -> String {
        super::tables::paper_tables(self, scenario)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_of_a_known_sample() {
        let s = Stats::of(&[4.0, 1.0, 3.0, 2.0, 5.0]);
        assert_eq!(s.n, 5);
        assert_eq!(s.mean, Some(3.0));
        assert_eq!(s.median, Some(3.0));
        assert_eq!(s.p95, Some(4.8));
        assert_eq!(s.min, Some(1.0));
        assert_eq!(s.max, Some(5.0));
        assert!((s.std.unwrap() - 2.5f64.sqrt()).abs() < 1e-15);
        assert!((s.rms.unwrap() - 11f64.sqrt()).abs() < 1e-15);
        let e = Stats::of(&[]);
        assert_eq!((e.n, e.mean, e.std), (0, None, None));
        assert_eq!(Stats::of(&[2.0]).std, None);
    }
}
