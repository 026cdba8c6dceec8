//! Requests too big for memory, refused before anything is allocated: a `MemoryError`
//! naming the parameter, its value, about how much the request needs, how much the machine
//! has available and what to change.
//!
//! Each estimate is a generous bound of the peak memory of the call, Python's copies
//! included (the engine's `memory_estimate` counts only its own records and traces). A
//! request within the bound goes ahead; one beyond it would have failed anyway, later — an
//! allocation failure aborts the process, the kernel's out-of-memory killer ends it.

use crate::error::{Error, Result};
use gyroalign_align::montecarlo::campaign::available_memory;
use gyroalign_align::{Campaign, RunRecord, TRACE_EVERY, TRACE_WIDTH};
use pyo3::exceptions::PyMemoryError;
use std::fmt::Display;
use std::ops::Range;

/// Peak working memory per generated noise sample \[bytes\] (colored_noise, noise): the
/// spectral method's random draws, spectrum and output over an FFT of ≥ 2n points (≈ 48 B
/// per sample), the fractional difference's convolution (≈ 100 B per sample), the sum of a
/// model's terms; rounded up.
pub const NOISE_SAMPLE_BYTES: f64 = 128.0;

/// Python's copy of one trace sample \[bytes\]: the numpy arrays of a `Trajectory` (t, three
/// angles twice, four (N, 3) arrays, servo, stage, iteration: 158 B) and the largest
/// temporary of the conversion (24 B).
pub const PY_SAMPLE_BYTES: f64 = 182.0;

/// Python's share of one job of a campaign result \[bytes\]: the runs columns (4 int64, 16
/// float64, three str columns as lists and as numpy arrays, a failure message's width in
/// every row of its column) and the metric table they are made from; rounded up.
pub const PY_JOB_BYTES: f64 = 2048.0;

/// One untraced job's record in a shard's bytes \[bytes\] (≈ 0.5 kB; rounded up).
pub const JOURNAL_JOB_BYTES: f64 = 1024.0;

/// One trace sample in a shard's bytes \[bytes\]: 19 floats as IEEE-754 bit patterns in
/// decimal (≤ 20 digits and a comma each) and the brackets.
pub const JOURNAL_SAMPLE_BYTES: f64 = 420.0;

/// Refuses a request that needs about `need` bytes when the machine has less available:
/// `MemoryError("{name} = {value}: {what} needs about … GB in memory, more than the … GB
/// this machine has available: {fix}")`. Without a way to tell what is available (not
/// Linux), every request goes ahead.
pub fn check(need: f64, name: &str, value: impl Display, what: &str, fix: &str) -> Result<()> {
    match available_memory() {
        Some(have) if need > have => Err(Error::from(PyMemoryError::new_err(format!(
            "{name} = {value}: {what} needs about {:.1} GB in memory, more than the {:.1} GB \
             this machine has available: {fix}",
            need / 1e9,
            have / 1e9
        )))),
        _ => Ok(()),
    }
}

/// Samples of each traced run of `campaign` (every [`TRACE_EVERY`] steps and t = 0).
fn traced_samples(campaign: &Campaign) -> f64 {
    (campaign.steps() / TRACE_EVERY + 1) as f64
}

/// The traced jobs among jobs `0..x` of `campaign`: job g = (case·R + run)·A + algorithm is
/// traced when run < trace_runs.
fn traced_below(campaign: &Campaign, x: u64) -> u64 {
    let s = campaign.scenario();
    let per_case = s.runs as u64 * s.algorithms.len() as u64;
    let traced_per_case = s.trace_runs as u64 * s.algorithms.len() as u64;
    (x / per_case) * traced_per_case + (x % per_case).min(traced_per_case)
}

/// Jobs and traced jobs of `range`.
fn counts(campaign: &Campaign, range: &Range<u64>) -> (f64, f64) {
    let traced = traced_below(campaign, range.end) - traced_below(campaign, range.start);
    ((range.end - range.start) as f64, traced as f64)
}

/// The engine's records of the jobs `range` \[bytes\]: a record per job and the traced
/// runs' samples (for the whole campaign, the engine's `memory_estimate`).
fn records(campaign: &Campaign, range: &Range<u64>) -> f64 {
    let (jobs, traced) = counts(campaign, range);
    jobs * std::mem::size_of::<RunRecord>() as f64
        + traced * traced_samples(campaign) * (TRACE_WIDTH * 8) as f64
}

/// Python's copy of the campaign result of the jobs `range` \[bytes\].
fn python_result(campaign: &Campaign, range: &Range<u64>) -> f64 {
    let (jobs, traced) = counts(campaign, range);
    jobs * PY_JOB_BYTES + traced * traced_samples(campaign) * PY_SAMPLE_BYTES
}

/// montecarlo(): the records of every job and the dict made of them.
pub fn check_campaign(campaign: &Campaign) -> Result<()> {
    let all = 0..campaign.jobs();
    check(
        records(campaign, &all) + python_result(campaign, &all),
        "runs",
        campaign.scenario().runs,
        &format!(
            "the campaign's result ({} jobs, {} of them traced, as records and as Python objects)",
            campaign.jobs(),
            counts(campaign, &all).1
        ),
        "fewer runs, cases or trace_runs, or run it in shards (run_shard) and merge them \
         on a machine with more memory",
    )
}

/// run_shard(): the records of the range, its bytes (a string that grows by doubling, and
/// the `bytes` copy).
pub fn check_shard(campaign: &Campaign, range: &Range<u64>) -> Result<()> {
    let (jobs, traced) = counts(campaign, range);
    let bytes = jobs * JOURNAL_JOB_BYTES + traced * traced_samples(campaign) * JOURNAL_SAMPLE_BYTES;
    check(
        records(campaign, range) + 3.0 * bytes,
        "stop - start",
        range.end - range.start,
        &format!(
            "the shard of jobs {}..{} ({} of them traced, as records and as bytes)",
            range.start, range.end, traced
        ),
        "a smaller range (shard_range with a larger n)",
    )
}

/// merge_shards(): the shards decoded (records take less memory than their bytes), merged
/// (a second copy), and the dict made of them.
pub fn check_merge(campaign: &Campaign, shard_bytes: usize) -> Result<()> {
    let all = 0..campaign.jobs();
    check(
        2.0 * shard_bytes as f64 + python_result(campaign, &all),
        "shards",
        format!("{} bytes of shards", shard_bytes),
        &format!(
            "merging them into the result of the campaign's {} jobs",
            campaign.jobs()
        ),
        "merge on a machine with more memory, or summarise the campaign with the CLI \
         (montecarlo --merge)",
    )
}

/// simulate(): the trace of one run sampled every `every` of its `steps` steps, and its
/// numpy arrays.
pub fn check_trajectory(steps: usize, every: usize) -> Result<()> {
    let samples = steps / every + 1;
    check(
        samples as f64 * ((TRACE_WIDTH * 8) as f64 + PY_SAMPLE_BYTES),
        "every",
        every,
        &format!("the trajectory ({samples} samples of the run's {steps} steps)"),
        "a larger every, or a shorter scenario (duration_s)",
    )
}

/// colored_noise(), noise(): `n` samples and the work of making them.
pub fn check_noise(n: usize) -> Result<()> {
    check(
        n as f64 * NOISE_SAMPLE_BYTES,
        "n",
        n,
        &format!("generating {n} samples"),
        "fewer samples",
    )
}
