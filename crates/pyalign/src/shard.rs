//! Shards of a campaign: any range of its jobs, run anywhere (another process, another
//! machine), returned as bytes, and merged back into exactly the unsharded result.
//!
//! A shard is UTF-8 JSON lines:
//!
//! 1. a header `{"pyalign_shard": 1, "version", "scenario" (its TOML), "start", "stop",
//!    "traces"}`;
//! 2. one line per job `start..stop`, in job order, each a record exactly as in the CLI's
//!    `journal.jsonl` (serde_json with `float_roundtrip`: every f64 read back bit for bit);
//! 3. `traces` lines, one per traced job (its first `trace_runs` runs of each case and
//!    algorithm), its floats as their IEEE-754 bit patterns (exact, NaN included).
//!
//! Jobs are deterministic (`Campaign::run_job`), so a shard's bytes depend only on the
//! scenario and the range: the same whoever runs it, however often.

use crate::args;
use crate::error::{Error, Result, invalid};
use crate::sim::{Scenario, campaign_result, thread_pool, threads_arg};
use gyroalign_align::montecarlo::campaign::{self, Campaign, RunRecord};
use gyroalign_align::Trace;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::ops::Range;

/// The shard format this build writes and reads.
const FORMAT: u32 = 1;

/// The first line of a shard.
#[derive(Serialize, Deserialize)]
struct Header {
    /// Format version ([`FORMAT`]); also marks the bytes as a shard.
    pyalign_shard: u32,
    /// The pyalign version that ran it.
    version: String,
    /// The scenario, as TOML.
    scenario: String,
    /// First job.
    start: u64,
    /// One past the last job.
    stop: u64,
    /// Number of trace lines after the records.
    traces: usize,
}

/// A trace line: a job's [`Trace`], each f64 as its bit pattern.
#[derive(Serialize, Deserialize)]
struct TraceLine {
    job: u64,
    every: usize,
    t: Vec<u64>,
    error_arcmin: Vec<[u64; 3]>,
    gyro: Vec<[u64; 3]>,
    accel: Vec<[u64; 3]>,
    gimbal: Vec<[u64; 3]>,
    command: Vec<[u64; 3]>,
    servo: Vec<bool>,
    stage: Vec<u8>,
    iteration: Vec<u32>,
}

fn bits3(v: &[[f64; 3]]) -> Vec<[u64; 3]> {
    v.iter().map(|r| r.map(f64::to_bits)).collect()
}

fn floats3(v: Vec<[u64; 3]>) -> Vec<[f64; 3]> {
    v.into_iter().map(|r| r.map(f64::from_bits)).collect()
}

impl TraceLine {
    fn new(job: u64, t: &Trace) -> Self {
        Self {
            job,
            every: t.every,
            t: t.t.iter().map(|v| v.to_bits()).collect(),
            error_arcmin: bits3(&t.error_arcmin),
            gyro: bits3(&t.gyro),
            accel: bits3(&t.accel),
            gimbal: bits3(&t.gimbal),
            command: bits3(&t.command),
            servo: t.servo.clone(),
            stage: t.stage.clone(),
            iteration: t.iteration.clone(),
        }
    }

    fn into_trace(self) -> std::result::Result<Trace, String> {
        let n = self.t.len();
        let lens = [
            self.error_arcmin.len(),
            self.gyro.len(),
            self.accel.len(),
            self.gimbal.len(),
            self.command.len(),
            self.servo.len(),
            self.stage.len(),
            self.iteration.len(),
        ];
        if lens.iter().any(|&l| l != n) {
            return Err(format!(
                "the trace of job {} has columns of unequal lengths",
                self.job
            ));
        }
        Ok(Trace {
            every: self.every,
            t: self.t.into_iter().map(f64::from_bits).collect(),
            error_arcmin: floats3(self.error_arcmin),
            gyro: floats3(self.gyro),
            accel: floats3(self.accel),
            gimbal: floats3(self.gimbal),
            command: floats3(self.command),
            servo: self.servo,
            stage: self.stage,
            iteration: self.iteration,
        })
    }
}

fn json<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).expect("shard lines always serialise")
}

/// The bytes of a shard: the records of `range` (in job order) with their traces.
fn encode(scenario_toml: String, range: Range<u64>, records: &[RunRecord]) -> Vec<u8> {
    let traces: Vec<TraceLine> = records
        .iter()
        .filter_map(|r| r.trace.as_ref().map(|t| TraceLine::new(r.job, t)))
        .collect();
    let header = Header {
        pyalign_shard: FORMAT,
        version: env!("CARGO_PKG_VERSION").to_string(),
        scenario: scenario_toml,
        start: range.start,
        stop: range.end,
        traces: traces.len(),
    };
    let mut out = json(&header);
    out.push('\n');
    for r in records {
        out.push_str(&json(r));
        out.push('\n');
    }
    for t in &traces {
        out.push_str(&json(t));
        out.push('\n');
    }
    out.into_bytes()
}

/// A shard read back: its range and its records (traces attached), in job order.
struct Decoded {
    range: Range<u64>,
    records: Vec<RunRecord>,
}

/// Reads one shard of the campaign whose scenario is `scenario_toml` and whose job count is
/// `jobs`; the error says what is wrong with it.
fn decode(bytes: &[u8], scenario_toml: &str, jobs: u64) -> std::result::Result<Decoded, String> {
    let mut lines = bytes.split(|&b| b == b'\n');
    let header: Header = lines
        .next()
        .and_then(|l| serde_json::from_slice(l).ok())
        .ok_or_else(|| {
            // zlib streams start with 0x78.
            if bytes.first() == Some(&0x78) {
                "not a pyalign shard (still zlib-compressed? decompress it first)".to_string()
            } else {
                "not a pyalign shard (run_shard's bytes)".to_string()
            }
        })?;
    if header.pyalign_shard != FORMAT {
        return Err(format!(
            "shard format {} (this pyalign reads format {FORMAT})",
            header.pyalign_shard
        ));
    }
    let version = env!("CARGO_PKG_VERSION");
    if header.version != version {
        return Err(format!(
            "run by pyalign {}, this is {version}: run every shard with the same version",
            header.version
        ));
    }
    if header.scenario != scenario_toml {
        return Err("holds the jobs of another scenario".to_string());
    }
    let range = header.start..header.stop;
    if range.start > range.end || range.end > jobs {
        return Err(format!(
            "jobs {}..{} are not within the campaign's 0..{jobs}",
            range.start, range.end
        ));
    }
    let mut records = Vec::with_capacity((range.end - range.start) as usize);
    for g in range.clone() {
        let rec: RunRecord = lines
            .next()
            .and_then(|l| serde_json::from_slice(l).ok())
            .ok_or_else(|| format!("the record of job {g} is missing or malformed"))?;
        if rec.job != g {
            return Err(format!("holds job {} where job {g} belongs", rec.job));
        }
        records.push(rec);
    }
    for _ in 0..header.traces {
        let line: TraceLine = lines
            .next()
            .and_then(|l| serde_json::from_slice(l).ok())
            .ok_or_else(|| "a trace is missing or malformed".to_string())?;
        let job = line.job;
        let rec = job
            .checked_sub(range.start)
            .and_then(|i| records.get_mut(i as usize))
            .ok_or_else(|| format!("holds a trace of job {job}, outside its jobs"))?;
        if rec.trace.is_some() {
            return Err(format!("holds two traces of job {job}"));
        }
        rec.trace = Some(line.into_trace()?);
    }
    if lines.any(|l| !l.is_empty()) {
        return Err("has data after its last trace".to_string());
    }
    Ok(Decoded { range, records })
}

/// The validated job range `start..stop` of a campaign of `jobs` jobs.
fn job_range(start: &Bound<'_, PyAny>, stop: &Bound<'_, PyAny>, jobs: u64) -> Result<Range<u64>> {
    let j = i128::from(jobs);
    let lo = args::int_arg(
        start,
        "start",
        0,
        j,
        &format!("must be an int in [0, jobs] = [0, {jobs}]"),
    )?;
    let hi = args::int_arg(
        stop,
        "stop",
        lo,
        j,
        &format!("must be an int in [start, jobs] = [{lo}, {jobs}]"),
    )?;
    // Both within [0, jobs] by the checks above.
    Ok(lo as u64..hi as u64)
}

/// Runs the jobs start..stop of the scenario's campaign (in parallel, with the GIL
/// released) → the shard: bytes, picklable, to merge with merge_shards().
///
/// Jobs are numbered as in montecarlo()'s runs["job"]: job g = (case·A + algorithm)·R +
/// run, for A algorithms and R runs (Scenario.jobs in all; shard_range() gives the CLI's
/// --shard k/n ranges). A job's result depends on nothing but the scenario and g, so a
/// shard is the same whoever runs it, on whichever machine, however often.
///
/// The bytes are JSON lines: a header (format, pyalign version, the scenario's TOML, the
/// range), then one record per job exactly as in the CLI's journal.jsonl (times in s,
/// angles in arcmin, every float exact), then the traces of the traced jobs
/// (scenario.trace_runs). About 0.5 kB per untraced job; zlib compresses it fivefold.
///
/// start, stop: the job range, 0 <= start <= stop <= Scenario.jobs.
/// threads: worker threads (None: one per core). The bytes do not depend on it.
#[pyfunction]
#[pyo3(signature = (scenario, start, stop, threads=None))]
pub fn run_shard<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    start: &Bound<'py, PyAny>,
    stop: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyBytes>> {
    let threads = threads_arg(threads)?;
    let campaign = Campaign::new(scenario.inner.clone())?;
    let range = job_range(start, stop, campaign.jobs())?;
    let bytes = py.detach(move || -> Result<Vec<u8>> {
        let records = thread_pool(threads)?.install(|| campaign.run_jobs(range.clone()));
        Ok(encode(campaign.scenario().to_toml(), range, &records))
    })?;
    Ok(PyBytes::new(py, &bytes))
}

/// "jobs a..b, c..d" for the first few `ranges`, and how many more there are.
fn describe(ranges: &[Range<u64>]) -> String {
    const SHOWN: usize = 5;
    let mut s = String::new();
    for (i, r) in ranges.iter().take(SHOWN).enumerate() {
        let sep = if i == 0 { "" } else { ", " };
        let _ = write!(s, "{sep}{}..{}", r.start, r.end);
    }
    if ranges.len() > SHOWN {
        let _ = write!(s, " and {} more ranges", ranges.len() - SHOWN);
    }
    s
}

/// Merges the shards of the scenario's campaign → exactly what montecarlo(scenario)
/// returns (summary, tables, runs, traces), bit for bit.
///
/// shards: an iterable of bytes, each what run_shard(scenario, start, stop) returned
/// (decompressed), in any order. Together they must cover every job 0..Scenario.jobs.
/// The same range twice (a shard that was retried) counts once; shards whose ranges
/// overlap otherwise, a job that no shard holds, and bytes that are not a shard of this
/// scenario (another scenario or pyalign version, cut or altered) raise ValueError naming
/// the shard (its position in the iterable) and what is wrong.
#[pyfunction]
pub fn merge_shards<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    shards: &Bound<'py, PyAny>,
) -> Result<Bound<'py, PyDict>> {
    if shards.is_instance_of::<PyBytes>() {
        return Err(Error::from(PyTypeError::new_err(
            "shards must be an iterable of shards (bytes), not one bytes object: pass [shard]",
        )));
    }
    let campaign = Campaign::new(scenario.inner.clone())?;
    let jobs = campaign.jobs();
    let toml = campaign.scenario().to_toml();
    let mut decoded: Vec<(usize, Decoded)> = Vec::new();
    for (i, item) in shards.try_iter()?.enumerate() {
        let item = item?;
        let bytes = item.cast::<PyBytes>().map_err(|_| {
            let ty = item
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default();
            Error::from(PyTypeError::new_err(format!(
                "shards[{i}] must be bytes (as run_shard returns), not {ty}"
            )))
        })?;
        let data = bytes.as_bytes();
        let d = py
            .detach(|| decode(data, &toml, jobs))
            .map_err(|m| Error::from(PyValueError::new_err(format!("shards[{i}]: {m}"))))?;
        decoded.push((i, d));
    }
    decoded.sort_by_key(|(_, d)| (d.range.start, d.range.end));
    let mut records: Vec<RunRecord> = Vec::with_capacity(jobs as usize);
    let mut missing: Vec<Range<u64>> = Vec::new();
    // The shard that holds the last job taken so far (its index and range).
    let mut last: Option<(usize, Range<u64>)> = None;
    for (i, d) in decoded {
        let done = last.as_ref().map_or(0, |(_, r)| r.end);
        if d.range.is_empty() {
            continue;
        }
        if let Some((j, r)) = &last {
            if *r == d.range {
                // A retried shard: the same jobs again, counted once.
                continue;
            }
            if d.range.start < r.end {
                return Err(invalid(
                    &format!("shards[{i}]"),
                    format!("jobs {}..{}", d.range.start, d.range.end),
                    &format!(
                        "overlaps shards[{j}] (jobs {}..{}); shards must be disjoint ranges (the same range twice counts once)",
                        r.start, r.end
                    ),
                ));
            }
        }
        if d.range.start > done {
            missing.push(done..d.range.start);
        }
        records.extend(d.records);
        last = Some((i, d.range));
    }
    let done = last.map_or(0, |(_, r)| r.end);
    if done < jobs {
        missing.push(done..jobs);
    }
    if !missing.is_empty() {
        let n: u64 = missing.iter().map(|r| r.end - r.start).sum();
        return Err(invalid(
            "shards",
            format!("{} of the campaign's {jobs} jobs", jobs - n),
            &format!(
                "must hold every job; missing {n}: jobs {}",
                describe(&missing)
            ),
        ));
    }
    campaign_result(py, &campaign, records)
}

/// The jobs of shard k of n: (start, stop), as the CLI's --shard k/n (contiguous ranges,
/// as even as possible, in order; the n shards tile 0..jobs).
///
/// jobs: the campaign's job count (Scenario.jobs); k: 1-based shard index in [1, n].
#[pyfunction]
pub fn shard_range(
    jobs: &Bound<'_, PyAny>,
    k: &Bound<'_, PyAny>,
    n: &Bound<'_, PyAny>,
) -> Result<(u64, u64)> {
    let max = i128::from(u64::MAX);
    let jobs = args::int_arg(jobs, "jobs", 0, max, "must be an int in [0, 2**64)")?;
    // The engine computes jobs·k in u64.
    let n = args::int_arg(
        n,
        "n",
        1,
        max / jobs.max(1),
        "must be an int >= 1 with jobs·n < 2**64",
    )?;
    let k = args::int_arg(
        k,
        "k",
        1,
        n,
        &format!("must be an int in [1, n] = [1, {n}]"),
    )?;
    // In range by the checks above.
    let r = campaign::shard_range(jobs as u64, k as u64, n as u64);
    Ok((r.start, r.end))
}
