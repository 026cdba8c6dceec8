//! Shards of a campaign: any range of its jobs, run anywhere (another process, another
//! machine), returned as bytes, and merged back into exactly the unsharded result.
//!
//! Conversions only: a shard's bytes are a journal in the engine's one format
//! (`gyroalign_align::montecarlo::journal`), the same as a CLI campaign folder's
//! `journal.jsonl`, and they merge by the engine's one rule (`gyroalign_align::merge`), so
//! the CLI merges pyalign's shards and the reverse.

use crate::args;
use crate::error::{Error, Result, invalid};
use crate::sim::{Scenario, campaign_result, thread_pool, threads_arg};
use gyroalign_align::{AlignError, Journal, Shard, merge};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::ops::Range;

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
/// Jobs are numbered as in montecarlo()'s runs["job"]: job g = (case·R + run)·A +
/// algorithm, for A algorithms and R runs (Scenario.jobs in all; shard_range() gives the
/// CLI's --shard k/n ranges). A job's result depends on nothing but the scenario and g, so a
/// shard is the same whoever runs it, on whichever machine, however often.
///
/// The bytes are a journal exactly as the CLI's journal.jsonl: JSON lines, a header
/// (format, version, the scenario's TOML, the range), then one record per job (times in
/// s, angles in arcmin, every float exact; the traced jobs' trajectories included). Saved
/// to a file, `montecarlo --merge` merges them with CLI shard folders. About 0.5 kB per
/// untraced job; zlib compresses it fivefold.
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
    let campaign = scenario.campaign();
    let range = job_range(start, stop, campaign.jobs())?;
    let bytes = py.detach(move || -> Result<Vec<u8>> {
        let records = thread_pool(threads)?.install(|| campaign.run_jobs(range.clone()));
        Ok(gyroalign_align::montecarlo::journal::encode(
            campaign, range, &records,
        ))
    })?;
    Ok(PyBytes::new(py, &bytes))
}

/// Merges the shards of the scenario's campaign → exactly what montecarlo(scenario)
/// returns (summary, tables, runs, traces), bit for bit.
///
/// shards: an iterable of bytes, each what run_shard(scenario, start, stop) returned
/// (decompressed) or a CLI shard folder's journal.jsonl, in any order. Together they must
/// cover every job 0..Scenario.jobs. A job held by two shards (a retried shard,
/// overlapping ranges) counts once if both hold the same record, and is an error
/// otherwise; a job that no shard holds, and bytes that are not a shard of this scenario
/// (another scenario or version, cut or altered), raise ValueError naming the shard (its
/// position in the iterable) and what is wrong.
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
    let campaign = scenario.campaign();
    let mut parts: Vec<(String, Journal)> = Vec::new();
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
        let label = format!("shards[{i}]");
        let journal = py
            .detach(|| Journal::decode(data, false))
            .map_err(|e| Error::from(PyValueError::new_err(format!("{label}: {e}"))))?;
        parts.push((label, journal));
    }
    let records = py.detach(|| merge(campaign, parts)).map_err(|e| match e {
        AlignError::Folder(m) => Error::from(PyValueError::new_err(m)),
        other => Error::from(other),
    })?;
    campaign_result(py, campaign, records)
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
    let n = args::int_arg(n, "n", 1, max, "must be an int in [1, 2**64)")?;
    let k = args::int_arg(
        k,
        "k",
        1,
        n,
        &format!("must be an int in [1, n] = [1, {n}]"),
    )?;
    // In range by the checks above.
    let r = Shard::new(k as u64, n as u64)
        .map_err(|e| invalid("k", k, &e.to_string()))?
        .range(jobs as u64);
    Ok((r.start, r.end))
}
