//! The one journal format, for a shard's bytes and for every record a campaign folder's
//! database holds, and the one merge rule.
//!
//! UTF-8 JSON lines: a header `{"gyroalign_journal": 2, "version", "scenario" (its TOML),
//! "start", "stop", "shard"}` naming the campaign and the job range the journal is of,
//! then one [`RunRecord`] per line (serde_json with `float_roundtrip`: every f64 read back
//! bit for bit; a traced run's trajectory in its `trace` field, floats as IEEE-754 bits).
//! **Every record line checks itself**: it opens with `{"crc32":"hhhhhhhh",` — the CRC-32
//! (IEEE 802.3) of the record's JSON that follows the field — so a cut, altered or glued
//! line is detected, never trusted ([`decode_record`]).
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

/// The journal format this build writes and reads (2: record lines carry a CRC-32).
pub const FORMAT: u32 = 2;

/// The version stamped into journals: a journal of another version is refused (its jobs
/// may be numbered or computed differently).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// What a journal is of: its first line, and a campaign folder's `campaign` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Header {
    pub(crate) gyroalign_journal: u32,
    pub(crate) version: String,
    pub(crate) scenario: String,
    pub(crate) start: u64,
    pub(crate) stop: u64,
    pub(crate) shard: Option<String>,
}

impl Header {
    /// The header of a journal of `campaign`'s jobs `range`, written by this build.
    pub(crate) fn of(campaign: &Campaign, range: &Range<u64>, shard: Option<Shard>) -> Self {
        Self {
            gyroalign_journal: FORMAT,
            version: VERSION.to_string(),
            scenario: campaign.scenario().to_toml(),
            start: range.start,
            stop: range.end,
            shard: shard.map(|s| s.to_string()),
        }
    }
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
}

/// The header line of a journal of `campaign`'s jobs `range` (with its newline).
pub fn header_line(campaign: &Campaign, range: &Range<u64>, shard: Option<Shard>) -> String {
    serde_json::to_string(&Header::of(campaign, range, shard)).expect("a header always serialises")
        + "\n"
}

/// The prefix of a record line, before its checksum's 8 hex digits and `",`.
const CRC_PREFIX: &[u8] = b"{\"crc32\":\"";

/// A record's line (without newline): its JSON behind its own CRC-32 ([module docs](self)).
pub fn record_line(r: &RunRecord) -> String {
    let json = serde_json::to_string(r).expect("a record always serialises");
    let crc = crc32fast::hash(json.as_bytes());
    format!("{{\"crc32\":\"{crc:08x}\",{}", &json[1..])
}

/// A record from its line, if its checksum holds and it parses; else why not.
pub fn decode_record(line: &[u8]) -> std::result::Result<RunRecord, String> {
    let n = CRC_PREFIX.len();
    if !line.starts_with(CRC_PREFIX) {
        return Err("has no checksum (not a record line of this format)".into());
    }
    let (Some(head), Some(rest)) = (line.get(..n + 10), line.get(n + 10..)) else {
        return Err("is too short to be a record".into());
    };
    if &head[n + 8..] != b"\"," {
        return Err("has a malformed checksum".into());
    }
    let stated = std::str::from_utf8(&head[n..n + 8])
        .ok()
        .and_then(|h| u32::from_str_radix(h, 16).ok())
        .ok_or("has a malformed checksum")?;
    let mut json = Vec::with_capacity(rest.len() + 1);
    json.push(b'{');
    json.extend_from_slice(rest);
    if crc32fast::hash(&json) != stated {
        return Err("fails its checksum (cut or altered)".into());
    }
    serde_json::from_slice(&json).map_err(|e| format!("is not a run record: {e}"))
}

/// A whole journal (a shard's bytes): header and records.
pub fn encode(campaign: &Campaign, range: Range<u64>, records: &[RunRecord]) -> Vec<u8> {
    let mut s = header_line(campaign, &range, None);
    for r in records {
        let _ = writeln!(s, "{}", record_line(r));
    }
    s.into_bytes()
}

impl Journal {
    /// Reads a journal: every line must be complete and every record's checksum hold.
    pub fn decode(bytes: &[u8]) -> Result<Self> {
        let bad = |m: String| AlignError::Folder(m);
        let mut lines = bytes.split(|&b| b == b'\n');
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
        if bytes.last() != Some(&b'\n') {
            return Err(bad("ends in a cut line (not all of it was written)".into()));
        }
        let mut records = Vec::new();
        for (i, line) in lines.enumerate().filter(|(_, l)| !l.is_empty()) {
            records.push(decode_record(line).map_err(|e| bad(format!("line {}: {e}", i + 2)))?);
        }
        Self::from_header(header, records)
    }

    /// The journal of `header` and `records`: a header of another format is refused.
    pub(crate) fn from_header(header: Header, records: Vec<RunRecord>) -> Result<Self> {
        if header.gyroalign_journal != FORMAT {
            return Err(AlignError::Folder(format!(
                "is journal format {} (this build reads format {FORMAT})",
                header.gyroalign_journal
            )));
        }
        Ok(Self {
            shard: header.shard.as_deref().map(str::parse).transpose()?,
            scenario: header.scenario,
            version: header.version,
            range: header.start..header.stop,
            records,
        })
    }

    /// Checks that the journal is of `campaign` (same scenario, same version) and that each
    /// record is one of its jobs, within the journal's range, with consistent indices.
    pub fn check(&self, campaign: &Campaign) -> Result<()> {
        self.check_campaign(campaign)?;
        match self.records.iter().find(|r| !self.holds(campaign, r)) {
            Some(r) => Err(AlignError::Folder(format!(
                "holds a record of job {} (case {}, run {}, algorithm {}) that is not one of its jobs {}..{}",
                r.job, r.case, r.run, r.algorithm, self.range.start, self.range.end
            ))),
            None => Ok(()),
        }
    }

    /// Checks that the journal is of `campaign`: same scenario, same version, a range of
    /// its jobs.
    pub(crate) fn check_campaign(&self, campaign: &Campaign) -> Result<()> {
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
        Ok(())
    }

    /// Whether `r` is one of the journal's jobs of `campaign`, with consistent indices.
    pub(crate) fn holds(&self, campaign: &Campaign, r: &RunRecord) -> bool {
        self.range.contains(&r.job) && campaign.job(r.job) == r.key()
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
