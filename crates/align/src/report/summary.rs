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

use crate::RunRecord;
use crate::white_noise_bound;
use crate::Scenario;
use gyroalign_platform::units::{DEG_PER_SQRT_H, M_PER_S_PER_SQRT_H};
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Order statistics and moments of a sample (`None` when it is empty).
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
            };
        }
        let nf = n as f64;
        let mean = x.iter().sum::<f64>() / nf;
        let std = (n > 1)
            .then(|| (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt());
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / nf).sqrt();
        let mut s = x.to_vec();
        s.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let h = (nf - 1.0) * p;
            let (lo, frac) = (h.floor() as usize, h - h.floor());
            s[lo] + frac * (s[(lo + 1).min(n - 1)] - s[lo])
        };
        Stats {
            n,
            mean: Some(mean),
            std,
            rms: Some(rms),
            median: Some(q(0.5)),
            p95: Some(q(0.95)),
            min: Some(s[0]),
            max: Some(s[n - 1]),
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
    /// White-noise bound \[arcmin\] (`None` without white noise).
    pub bound: Option<f64>,
    /// RMS final error over the bound.
    pub rms_over_bound: Option<f64>,
    /// Mean of the algorithm's own final 1-σ \[arcmin\], if it reports one.
    pub reported_sigma: Option<f64>,
}

/// One noise case and algorithm.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupSummary {
    /// Noise case name.
    pub case: String,
    /// Algorithm name.
    pub algorithm: String,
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

/// The summary of a complete campaign. `records` must hold every job once, in job order
/// (as [`crate::Campaign::run_all`] and the merge give them).
pub fn summarize(s: &Scenario, records: &[RunRecord]) -> Summary {
    let cases = s.case_names();
    let (na, nr) = (s.algorithms.len(), s.runs);
    let none_case = cases.iter().position(|c| c == "none");
    let site = crate::Site::from_plant(&s.plant);
    // The records of case c and algorithm a, in run order (jobs `(c·R + r)·A + a`).
    let group = |c: usize, a: usize| -> Vec<&RunRecord> {
        records[c * nr * na..(c + 1) * nr * na]
            .iter()
            .skip(a)
            .step_by(na)
            .collect()
    };
    let mean_settle = |c: usize, a: usize, ch: usize| -> Option<f64> {
        let v: Vec<f64> = group(c, a)
            .iter()
            .filter_map(|r| r.metrics.and_then(|m| m.channels[ch].settle_time))
            .collect();
        Stats::of(&v).mean
    };
    let mut groups = Vec::new();
    for (c, case) in cases.iter().enumerate() {
        let pc = s.plant_for_case(c);
        let arw = pc.gyro.noise.arw_deg_per_sqrt_h * DEG_PER_SQRT_H;
        let vrw = pc.accel.noise.vrw_m_per_s_per_sqrt_h * M_PER_S_PER_SQRT_H;
        let bound = white_noise_bound(arw, vrw, site.omega_north(), site.gravity, s.duration_s);
        for (a, alg) in s.algorithms.iter().enumerate() {
            let g = group(c, a);
            let ok: Vec<_> = g.iter().filter_map(|r| r.metrics).collect();
            let channels = (0..3)
                .map(|ch| {
                    let settle: Vec<f64> = ok
                        .iter()
                        .filter_map(|m| m.channels[ch].settle_time)
                        .collect();
                    let steady: Vec<_> = ok.iter().filter_map(|m| m.channels[ch].steady).collect();
                    let fin: Vec<f64> = ok.iter().map(|m| m.channels[ch].final_error).collect();
                    let fin_stats = Stats::of(&fin);
                    let within = fin.iter().filter(|e| e.abs() <= s.tolerance_arcmin).count();
                    let b = (bound[ch] > 0.0).then_some(bound[ch]);
                    let sig: Vec<f64> = g
                        .iter()
                        .filter_map(|r| r.reported_sigma_arcmin.map(|v| v[ch]))
                        .collect();
                    let settle_stats = Stats::of(&settle);
                    ChannelSummary {
                        channel: CHANNELS[ch].into(),
                        settled: settle.len(),
                        settle_increase_pct: none_case
                            .filter(|&n| n != c)
                            .and_then(|n| mean_settle(n, a, ch))
                            .zip(settle_stats.mean)
                            .map(|(base, m)| 100.0 * (m / base - 1.0)),
                        settle_time: settle_stats,
                        steady_std: Stats::of(&steady.iter().map(|x| x.std).collect::<Vec<_>>())
                            .mean,
                        steady_mean: Stats::of(&steady.iter().map(|x| x.mean).collect::<Vec<_>>())
                            .mean,
                        within_tolerance: within as f64 / g.len() as f64,
                        bound: b,
                        rms_over_bound: b.zip(fin_stats.rms).map(|(b, r)| r / b),
                        final_error: fin_stats,
                        reported_sigma: Stats::of(&sig).mean,
                    }
                })
                .collect();
            let all: Vec<f64> = ok.iter().filter_map(|m| m.settle_time_all()).collect();
            let aligned: Vec<f64> = g.iter().filter_map(|r| r.aligned_at).collect();
            groups.push(GroupSummary {
                case: case.clone(),
                algorithm: alg.name().into(),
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

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

impl Summary {
    /// Pretty JSON (deterministic: field order fixed, floats in shortest round-trip form).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary always serialises") + "\n"
    }

    /// One row per case, algorithm and channel.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "case,algorithm,channel,runs,failed,settled,settle_mean_s,settle_std_s,settle_median_s,settle_p95_s,settle_increase_pct,steady_std_arcmin,steady_mean_arcmin,final_mean_arcmin,final_std_arcmin,final_rms_arcmin,within_tolerance,bound_arcmin,rms_over_bound,reported_sigma_arcmin\n",
        );
        for g in &self.groups {
            for c in &g.channels {
                let st = &c.settle_time;
                let fe = &c.final_error;
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    g.case,
                    g.algorithm,
                    c.channel,
                    g.runs,
                    g.failed,
                    c.settled,
                    opt(st.mean),
                    opt(st.std),
                    opt(st.median),
                    opt(st.p95),
                    opt(c.settle_increase_pct),
                    opt(c.steady_std),
                    opt(c.steady_mean),
                    opt(fe.mean),
                    opt(fe.std),
                    opt(fe.rms),
                    c.within_tolerance,
                    opt(c.bound),
                    opt(c.rms_over_bound),
                    opt(c.reported_sigma),
                );
            }
        }
        out
    }

    fn group(&self, case: &str, alg: &str) -> Option<&GroupSummary> {
        self.groups
            .iter()
            .find(|g| g.case == case && g.algorithm == alg)
    }

    /// The paper's Tables 2–5 (for two_stage and optimization) and the same tables for
    /// every other algorithm, ours beside the paper's where it has a value.
    pub fn paper_tables(&self) -> String {
        let mut out = String::new();
        let mut cases: Vec<&str> = Vec::new();
        let mut algs: Vec<&str> = Vec::new();
        for g in &self.groups {
            if !cases.contains(&g.case.as_str()) {
                cases.push(&g.case);
            }
            if !algs.contains(&g.algorithm.as_str()) {
                algs.push(&g.algorithm);
            }
        }
        // One table: a title line, a header, then a row per noise case with a cell per
        // channel.
        let mut table =
            |title: String,
             width: usize,
             alg: &str,
             cell: &dyn Fn(&str, &GroupSummary, usize) -> String| {
                let _ = writeln!(out, "{title}");
                let _ = write!(out, "  {:<8}", "noise");
                for ch in ["pitch ν", "roll γ", "heading ψ"] {
                    let _ = write!(out, " | {ch:^width$}");
                }
                out.push('\n');
                for case in &cases {
                    let Some(g) = self.group(case, alg) else {
                        continue;
                    };
                    let _ = write!(out, "  {case:<8}");
                    for ch in 0..g.channels.len() {
                        let _ = write!(out, " | {}", cell(case, g, ch));
                    }
                    out.push('\n');
                }
            };
        let tol = self.tolerance_arcmin;
        for alg in algs {
            let paper = super::paper::tables(alg);
            let (t_settle, t_std) = match alg {
                "two_stage" => ("paper Table 2", "paper Table 3"),
                "optimization" => ("paper Table 4", "paper Table 5"),
                _ => ("not in the paper", "not in the paper"),
            };
            table(
                format!(
                    "\n{alg} — settle time (last exit from ±{tol}′; none: mean, others: change of the mean), ours [{t_settle}]"
                ),
                26,
                alg,
                &|case, g, ch| {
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
                    let theirs =
                        paper
                            .and_then(|p| p.settle(case, ch))
                            .map_or(String::new(), |v| {
                                if case == "none" {
                                    format!("[{v} s]")
                                } else {
                                    format!("[+{v} %]")
                                }
                            });
                    format!("{ours:>15} {theirs:>10}")
                },
            );
            table(
                format!(
                    "{alg} — steady state (last third of the run), std / mean [deg], ours [{t_std}]"
                ),
                34,
                alg,
                &|case, g, ch| {
                    let c = &g.channels[ch];
                    let deg =
                        |v: Option<f64>| v.map_or("—".into(), |x| format!("{:.4}", x / 60.0));
                    let ours = format!("{} / {}", deg(c.steady_std), deg(c.steady_mean));
                    let theirs = paper
                        .and_then(|p| p.steady(case, ch))
                        .map_or(String::new(), |(s, m)| {
                            format!("[{} / {m}]", s.map_or("—".into(), |s| s.to_string()))
                        });
                    format!("{ours:>17} {theirs:>16}")
                },
            );
            table(
                format!(
                    "{alg} — final error across runs: RMS [arcmin] (× white-noise bound), share within ±{tol}′"
                ),
                26,
                alg,
                &|_, g, ch| {
                    let c = &g.channels[ch];
                    let b = c
                        .rms_over_bound
                        .map_or(String::new(), |r| format!(" (×{r:.1})"));
                    let rms = c.final_error.rms.map_or("—".into(), |r| format!("{r:.3}"));
                    let cell = format!("{rms}{b} {:.0} %", 100.0 * c.within_tolerance);
                    format!("{cell:>26}")
                },
            );
        }
        out
    }
}

/// One row per run.
pub fn runs_csv(s: &Scenario, records: &[RunRecord]) -> String {
    let cases = s.case_names();
    let mut out = String::from("job,case,algorithm,run,failure,aligned_at_s");
    for ch in CHANNELS {
        let _ = write!(
            out,
            ",{ch}_settle_s,{ch}_steady_mean_arcmin,{ch}_steady_std_arcmin,{ch}_final_arcmin,{ch}_reported_sigma_arcmin"
        );
    }
    out.push('\n');
    for r in records {
        let _ = write!(
            out,
            "{},{},{},{},{},{}",
            r.job,
            cases[r.case],
            s.algorithms[r.algorithm].name(),
            r.run,
            r.failure.as_deref().unwrap_or("").replace([',', '\n'], ";"),
            opt(r.aligned_at)
        );
        for ch in 0..3 {
            let m = r.metrics.map(|m| m.channels[ch]);
            let _ = write!(
                out,
                ",{},{},{},{},{}",
                opt(m.and_then(|c| c.settle_time)),
                opt(m.and_then(|c| c.steady.map(|x| x.mean))),
                opt(m.and_then(|c| c.steady.map(|x| x.std))),
                opt(m.map(|c| c.final_error)),
                opt(r.reported_sigma_arcmin.map(|v| v[ch]))
            );
        }
        out.push('\n');
    }
    out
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
