//! The one journal format, for a campaign folder's `journal.jsonl` and for a shard's bytes
//! alike, and the one merge rule.
//!
//! UTF-8 JSON lines: a header `{"gyroalign_journal": 1, "version", "scenario" (its TOML),
//! "start", "stop", "shard"}` naming the campaign and the job range the journal is of,
//! then one [`RunRecord`] per line (serde_json with `float_roundtrip`: every f64 read back
//! bit for bit; a traced run's trajectory in its `trace` field, floats as IEEE-754 bits).
//! Records come in the order they finished (job order within a chunk). A folder's journal
//! is appended to as chunks of runs finish; a kill can cut its last line, which a resume
//! drops (and redoes).
//!
//! **Merge** ([`merge`]): every part must be of the same scenario and version; records are
//! keyed by job; a job found twice (a retried shard, overlapping ranges) must be the same
//! record byte for byte, or the merge is refused; every job of the campaign must be there.

use super::campaign::Campaign;
use super::job::Shard;
use super::record::RunRecord;
use crate::{AlignError, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::ops::Range;

/// The journal format this build writes and reads.
pub const FORMAT: u32 = 1;

/// The version stamped into journals: a journal of another version is refused (its jobs
/// may be numbered or computed differently).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The first line of a journal.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    gyroalign_journal: u32,
    version: String,
    scenario: String,
    start: u64,
    stop: u64,
    shard: Option<String>,
}

/// A journal read back: the campaign it is of, its job range and the records it holds.
#[derive(Debug, Clone)]
pub struct Journal {
    /// The scenario, as TOML.
    pub scenario: String,
    /// The build that wrote it.
    pub version: String,
    /// The jobs it is of.
    pub range: Range<u64>,
    /// The shard it is, if it is one of `--shard K/N`.
    pub shard: Option<Shard>,
    /// Its records, in the order read.
    pub records: Vec<RunRecord>,
    /// Lines dropped as malformed or cut (only when read tolerantly).
    pub dropped: usize,
    /// Length of its bytes up to the end of the last complete line.
    pub complete_len: usize,
}

/// The header line of a journal of `campaign`'s jobs `range` (with its newline).
pub fn header_line(campaign: &Campaign, range: &Range<u64>, shard: Option<Shard>) -> String {
    let h = Header {
        gyroalign_journal: FORMAT,
        version: VERSION.to_string(),
        scenario: campaign.scenario().to_toml(),
        start: range.start,
        stop: range.end,
        shard: shard.map(|s| s.to_string()),
    };
    serde_json::to_string(&h).expect("a header always serialises") + "\n"
}

/// The record lines of `records` (each with its newline).
pub fn record_lines(records: &[RunRecord]) -> String {
    let mut out = String::new();
    for r in records {
        let _ = writeln!(
            out,
            "{}",
            serde_json::to_string(r).expect("a record always serialises")
        );
    }
    out
}

/// A whole journal (a shard's bytes): header and records.
pub fn encode(campaign: &Campaign, range: Range<u64>, records: &[RunRecord]) -> Vec<u8> {
    let mut s = header_line(campaign, &range, None);
    s.push_str(&record_lines(records));
    s.into_bytes()
}

impl Journal {
    /// Reads a journal. `tolerant` (a folder's own journal on resume): a malformed or cut
    /// record line is dropped and counted, so that its job is run again; otherwise (a shard
    /// to merge) it is an error. The header must always parse.
    pub fn decode(bytes: &[u8], tolerant: bool) -> Result<Self> {
        let bad = |m: String| AlignError::Folder(m);
        let complete_len = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let (body, cut) = bytes.split_at(complete_len);
        let mut lines = body.split(|&b| b == b'\n');
        let header: Header = lines
            .next()
            .and_then(|l| serde_json::from_slice(l).ok())
            .ok_or_else(|| {
                bad(if bytes.first() == Some(&0x78) {
                    "is not a gyroalign journal (still zlib-compressed? decompress it first)".into()
                } else {
                    "is not a gyroalign journal (no header line)".into()
                })
            })?;
        if header.gyroalign_journal != FORMAT {
            return Err(bad(format!(
                "is journal format {} (this build reads format {FORMAT})",
                header.gyroalign_journal
            )));
        }
        let shard = header.shard.as_deref().map(str::parse).transpose()?;
        let mut records = Vec::new();
        let mut dropped = usize::from(!cut.is_empty());
        if dropped > 0 && !tolerant {
            return Err(bad("ends in a cut line (not all of it was written)".into()));
        }
        for (i, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
            match serde_json::from_slice::<RunRecord>(line) {
                Ok(r) => records.push(r),
                Err(_) if tolerant => dropped += 1,
                Err(e) => return Err(bad(format!("line {}: not a run record: {e}", i + 2))),
            }
        }
        Ok(Self {
            scenario: header.scenario,
            version: header.version,
            range: header.start..header.stop,
            shard,
            records,
            dropped,
            complete_len,
        })
    }

    /// Checks that the journal is of `campaign` (same scenario, same version) and that each
    /// record is one of its jobs, within the journal's range, with consistent indices.
    pub fn check(&self, campaign: &Campaign) -> Result<()> {
        let bad = |m: String| Err(AlignError::Folder(m));
        if self.version != VERSION {
            return bad(format!(
                "was written by version {}, this is {VERSION}: run every part with the same version",
                self.version
            ));
        }
        if self.scenario != campaign.scenario().to_toml() {
            return bad("is of another scenario".into());
        }
        let jobs = campaign.jobs();
        if self.range.start > self.range.end || self.range.end > jobs {
            return bad(format!(
                "is of jobs {}..{}, not within the campaign's 0..{jobs}",
                self.range.start, self.range.end
            ));
        }
        for r in &self.records {
            if !self.range.contains(&r.job) || campaign.job(r.job) != r.key() {
                return bad(format!(
                    "holds a record of job {} (case {}, run {}, algorithm {}) that is not one of its jobs {}..{}",
                    r.job, r.case, r.run, r.algorithm, self.range.start, self.range.end
                ));
            }
        }
        Ok(())
    }
}

/// The one merge rule ([module docs](self)): the records of every part, each checked to be
/// of `campaign`, keyed by job → every job of the campaign once, in job order. `parts` are
/// labelled for the messages (a path, `shards[2]`).
pub fn merge(campaign: &Campaign, parts: Vec<(String, Journal)>) -> Result<Vec<RunRecord>> {
    let mut all: Vec<(RunRecord, usize)> = Vec::new();
    let labels: Vec<String> = parts.iter().map(|(l, _)| l.clone()).collect();
    for (i, (label, part)) in parts.into_iter().enumerate() {
        part.check(campaign)
            .map_err(|e| AlignError::Folder(format!("{label} {e}")))?;
        all.extend(part.records.into_iter().map(|r| (r, i)));
    }
    all.sort_by_key(|(r, _)| r.job);
    let mut records: Vec<RunRecord> = Vec::with_capacity(all.len());
    let mut from: Vec<usize> = Vec::with_capacity(all.len());
    for (r, i) in all {
        if let Some(last) = records.last()
            && last.job == r.job
        {
            if serde_json::to_string(last).ok() != serde_json::to_string(&r).ok() {
                return Err(AlignError::Folder(format!(
                    "{} and {} hold different records of job {}: they are not of the same computation",
                    labels[from[from.len() - 1]],
                    labels[i],
                    r.job
                )));
            }
            continue;
        }
        records.push(r);
        from.push(i);
    }
    let missing = missing(&records, campaign.jobs());
    if !missing.is_empty() {
        let n: u64 = missing.iter().map(|r| r.end - r.start).sum();
        return Err(AlignError::Folder(format!(
            "the parts hold {} of the campaign's {} jobs; missing {n}: jobs {}; run the missing shards (or resume them) first",
            records.len(),
            campaign.jobs(),
            describe(&missing)
        )));
    }
    Ok(records)
}

/// The job ranges of `0..jobs` that `records` (sorted, distinct) do not hold.
fn missing(records: &[RunRecord], jobs: u64) -> Vec<Range<u64>> {
    let mut out = Vec::new();
    let mut next = 0;
    for r in records {
        if r.job > next {
            out.push(next..r.job);
        }
        next = r.job + 1;
    }
    if next < jobs {
        out.push(next..jobs);
    }
    out
}

/// "a..b, c..d" for the first few `ranges`, and how many more there are.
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
