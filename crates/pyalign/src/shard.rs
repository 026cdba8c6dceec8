//! Shards of a campaign: any range of its jobs, run anywhere (another process, another
//! machine), returned as bytes, and merged back into exactly the unsharded result.
//!
//! Conversions only: a shard's bytes are a journal in the engine's one format
//! (`gyroalign_align::montecarlo::journal`), whose record lines are the records a CLI
//! campaign folder's `runs.sqlite` holds, and they merge by the engine's one rule
//! (`gyroalign_align::merge`), so the CLI merges pyalign's shards and the reverse.

use crate::args;
use crate::error::{Error, Result, invalid};
use crate::memory;
use crate::sim::{Scenario, campaign_result, run_jobs_interruptible, threads_arg};
use gyroalign_align::montecarlo::folder::{DB_FILE, read_part};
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
///
/// A shard whose records and bytes would not fit in the memory available raises
/// MemoryError before it starts. Ctrl-C (KeyboardInterrupt) stops it within about half a
/// second, as montecarlo().
#[pyfunction]
#[pyo3(signature = (scenario, start, stop, threads=None))]
pub fn run_shard<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    start: &Bound<'py, PyAny>,
    stop: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyBytes>> {
    let scenario = args::instance::<Scenario>(scenario, "scenario", "Scenario")?.get();
    let campaign = scenario.campaign();
    let range = job_range(start, stop, campaign.jobs())?;
    let threads = threads_arg(threads)?;
    memory::check_shard(campaign, &range)?;
    let bytes = py.detach(move || -> Result<Vec<u8>> {
        let records = run_jobs_interruptible(campaign, range.clone(), threads)?;
        Ok(gyroalign_align::montecarlo::journal::encode(
            campaign, range, &records,
        ))
    })?;
    Ok(PyBytes::new(py, &bytes))
}

/// One of merge_shards' `shards`: a shard's bytes, or the path of a CLI folder, its
/// database or a saved journal.
enum Part<'py> {
    Bytes(Bound<'py, PyBytes>),
    Path(std::path::PathBuf),
}

impl Part<'_> {
    /// Its size in bytes (for the memory check): a folder's database's.
    fn size(&self) -> usize {
        match self {
            Part::Bytes(b) => b.as_bytes().len(),
            Part::Path(p) => {
                let file = if p.is_dir() {
                    p.join(DB_FILE)
                } else {
                    p.clone()
                };
                std::fs::metadata(file).map_or(0, |m| m.len() as usize)
            }
        }
    }
}

/// The items of merge_shards' `shards`, each checked to be bytes or a path.
fn shard_items<'py>(shards: &Bound<'py, PyAny>) -> Result<Vec<Part<'py>>> {
    if shards.is_instance_of::<PyBytes>() {
        return Err(Error::from(PyTypeError::new_err(
            "shards must be an iterable of shards (bytes or paths), not one bytes object: pass [shard]",
        )));
    }
    let what = "an iterable of shards (bytes or paths)";
    args::items(shards, "shards", what, usize::MAX, |i, item| {
        let name = format!("shards[{i}]");
        match item.cast_into::<PyBytes>() {
            Ok(b) => Ok(Part::Bytes(b)),
            Err(e) => {
                let item = e.into_inner();
                args::path(&item, &name).map(Part::Path).map_err(|_| {
                    args::wrong_type(
                        item.as_any(),
                        &name,
                        "bytes (as run_shard returns) or the path (str, os.PathLike) of a CLI folder, its runs.sqlite or a saved shard",
                    )
                })
            }
        }
    })
}

/// Merges the shards of the scenario's campaign → exactly what montecarlo(scenario)
/// returns (summary, tables, runs, traces), bit for bit.
///
/// shards: an iterable, in any order, of bytes (each what run_shard(scenario, start,
/// stop) returned, decompressed) or paths (str or os.PathLike) of CLI shard folders
/// (`montecarlo --shard K/N --out DIR`), their runs.sqlite, or saved shards. Together they
/// must cover every job 0..Scenario.jobs. A job held by two shards (a retried shard,
/// overlapping ranges) counts once if both hold the same record, and is an error
/// otherwise; a job that no shard holds, and a shard that is not of this scenario
/// (another scenario or version, cut or altered: every record carries a checksum), raise
/// ValueError naming the shard (its position in the iterable) and what is wrong. A merge
/// whose result would not fit in the memory available raises MemoryError before it
/// starts; Ctrl-C (KeyboardInterrupt) stops it between two shards.
#[pyfunction]
pub fn merge_shards<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    shards: &Bound<'py, PyAny>,
) -> Result<Bound<'py, PyDict>> {
    let scenario = args::instance::<Scenario>(scenario, "scenario", "Scenario")?.get();
    let campaign = scenario.campaign();
    let items = shard_items(shards)?;
    memory::check_merge(campaign, items.iter().map(Part::size).sum())?;
    let mut parts: Vec<(String, Journal)> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let label = format!("shards[{i}]");
        let journal = match item {
            Part::Bytes(b) => {
                let data = b.as_bytes();
                py.detach(|| Journal::decode(data))
            }
            Part::Path(p) => py.detach(|| read_part(p)),
        }
        .map_err(|e| match e {
            AlignError::Io { .. } | AlignError::Folder(_) => {
                Error::from(PyValueError::new_err(format!("{label}: {e}")))
            }
            other => Error::from(other),
        })?;
        parts.push((label, journal));
        py.check_signals()?;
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
