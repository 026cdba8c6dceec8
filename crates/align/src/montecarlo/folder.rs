//! A campaign's folder: [`CampaignFolder::start`] (of a whole campaign or of a [`Shard`]),
//! [`resume`](CampaignFolder::resume), [`run`](CampaignFolder::run),
//! [`finish`](CampaignFolder::finish), and [`merge_parts`] of finished shards into a
//! [`merged`](CampaignFolder::merged) folder. Shards cut by pyalign (`run_shard`'s bytes)
//! are journals too ([`super::journal`]): either front end merges the other's.
//!
//! | file | written | what |
//! |---|---|---|
//! | `scenario.toml` | at the start | the resolved scenario, to read or rerun |
//! | `journal.jsonl` | header at the start, then after every chunk of runs (appended, synced) | every finished run, traces included ([`super::journal`]) |
//! | result files | at [`finish`](CampaignFolder::finish) | what the report layer makes of the records (runs.csv, summary.json, summary.csv, traces/) |
//!
//! Result files go through a temporary file in the same folder and a rename, so a kill
//! never leaves a half-written one. The journal is the truth: a resume reads the scenario
//! from its header (and refuses a `scenario.toml` edited since), drops a line cut by a kill
//! and runs its job again.

use super::campaign::Campaign;
use super::job::Shard;
use super::journal::{self, Journal};
use super::record::RunRecord;
use super::scenario::Scenario;
use crate::{AlignError, Result};
use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The scenario file of a campaign folder.
pub const SCENARIO_FILE: &str = "scenario.toml";
/// The journal of a campaign folder.
pub const JOURNAL_FILE: &str = "journal.jsonl";
/// The lock file of a campaign folder: held exclusively by the one process writing it.
pub const LOCK_FILE: &str = ".lock";

/// Takes the folder's writer lock (held until the returned file is dropped, or the
/// process ends); a folder another process writes is refused.
fn lock(dir: &Path) -> Result<File> {
    let path = dir.join(LOCK_FILE);
    let f = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| AlignError::io(&path, "cannot open the lock file", e))?;
    match f.try_lock() {
        Ok(()) => Ok(f),
        Err(std::fs::TryLockError::WouldBlock) => Err(AlignError::Folder(format!(
            "{} is being written by another process (it holds {LOCK_FILE}): wait for it, or choose another folder",
            dir.display()
        ))),
        Err(std::fs::TryLockError::Error(e)) => Err(AlignError::io(&path, "cannot lock", e)),
    }
}

/// Removes the temporary files a killed [`write_atomic`] left in `dir`.
fn remove_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.contains(".tmp-") {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Writes `text` to `path` atomically: a temporary file in the same folder, synced, then
/// renamed over `path`.
pub fn write_atomic(path: &Path, text: &str) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let written = File::create(&tmp).and_then(|mut f| {
        f.write_all(text.as_bytes())?;
        f.sync_all()
    });
    let renamed = written.and_then(|()| fs::rename(&tmp, path));
    if renamed.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    renamed
}

/// The records of a folder's journal or of a journal file (a shard's bytes saved), read
/// as a part of a merge.
fn read_part(path: &Path) -> Result<Journal> {
    let file = if path.is_dir() {
        path.join(JOURNAL_FILE)
    } else {
        path.to_path_buf()
    };
    let bytes = fs::read(&file).map_err(|e| AlignError::io(&file, "cannot read", e))?;
    Journal::decode(&bytes, false)
        .map_err(|e| AlignError::Folder(format!("{}: {e}", file.display())))
}

/// The campaign and every record of finished shards — folders, or journal files such as a
/// shard's bytes saved — by [`journal::merge`]'s rule.
pub fn merge_parts(parts: &[PathBuf]) -> Result<(Campaign, Vec<RunRecord>)> {
    let read: Vec<(String, Journal)> = parts
        .iter()
        .map(|p| Ok((p.display().to_string(), read_part(p)?)))
        .collect::<Result<_>>()?;
    let first = read
        .first()
        .ok_or_else(|| AlignError::Folder("nothing to merge".into()))?;
    let named = |e: AlignError| AlignError::Folder(format!("{}: {e}", first.0));
    let campaign =
        Campaign::new(Scenario::from_toml(&first.1.scenario).map_err(named)?).map_err(named)?;
    let records = journal::merge(&campaign, read)?;
    Ok((campaign, records))
}

/// Appends `recs` to the journal at `path` and syncs it.
fn append_lines(path: &Path, recs: &[RunRecord]) -> Result<()> {
    OpenOptions::new()
        .append(true)
        .open(path)
        .and_then(|mut f| {
            f.write_all(journal::record_lines(recs).as_bytes())?;
            f.sync_data()
        })
        .map_err(|e| AlignError::io(path, "cannot append to the journal", e))
}

/// A campaign in its folder: what is done (its journal) and what is left.
#[derive(Debug)]
pub struct CampaignFolder {
    dir: PathBuf,
    campaign: Campaign,
    range: Range<u64>,
    shard: Option<Shard>,
    /// The finished runs of `range`, by job.
    records: Vec<RunRecord>,
    /// Journal lines dropped on resume (cut or malformed; their runs are done again).
    dropped: usize,
    /// The folder's writer lock, held while this value lives.
    _lock: File,
}

impl CampaignFolder {
    /// Starts `campaign` (or its `shard`) in `dir`, created if needed: writes the scenario
    /// and the journal's header. Refuses a folder that holds finished runs already.
    pub fn start(dir: &Path, campaign: Campaign, shard: Option<Shard>) -> Result<Self> {
        fs::create_dir_all(dir).map_err(|e| AlignError::io(dir, "cannot create the folder", e))?;
        let lock = lock(dir)?;
        remove_temporaries(dir);
        let journal = dir.join(JOURNAL_FILE);
        if let Ok(bytes) = fs::read(&journal) {
            let done = Journal::decode(&bytes, true).map_or(0, |j| j.records.len());
            if done > 0 {
                return Err(AlignError::Folder(format!(
                    "{} holds a campaign already ({done} runs done): resume it or choose another folder",
                    dir.display()
                )));
            }
        }
        let range = shard.map_or(0..campaign.jobs(), |s| s.range(campaign.jobs()));
        let scenario = dir.join(SCENARIO_FILE);
        write_atomic(&scenario, &campaign.scenario().to_toml())
            .map_err(|e| AlignError::io(&scenario, "cannot write", e))?;
        write_atomic(&journal, &journal::header_line(&campaign, &range, shard))
            .map_err(|e| AlignError::io(&journal, "cannot write", e))?;
        Ok(Self {
            dir: dir.to_path_buf(),
            campaign,
            range,
            shard,
            records: Vec::new(),
            dropped: 0,
            _lock: lock,
        })
    }

    /// Starts `campaign` (or its `shard`) in `dir`, or — when `dir` holds the same campaign
    /// and shard already — opens it to finish it (a rerun goes on where the last one
    /// stopped, and recomputes nothing once it is done). A folder of another campaign is
    /// refused.
    pub fn start_or_resume(dir: &Path, campaign: Campaign, shard: Option<Shard>) -> Result<Self> {
        let Ok(bytes) = fs::read(dir.join(JOURNAL_FILE)) else {
            return Self::start(dir, campaign, shard);
        };
        match Journal::decode(&bytes, true) {
            Ok(j) if j.records.is_empty() => Self::start(dir, campaign, shard),
            Ok(j) if j.scenario == campaign.scenario().to_toml() && j.shard == shard => {
                Self::resume(dir)
            }
            Ok(j) => Err(AlignError::Folder(format!(
                "{} holds another campaign ({} runs of {}{})",
                dir.display(),
                j.records.len(),
                Scenario::from_toml(&j.scenario).map_or("an unreadable scenario".into(), |s| {
                    format!("scenario {} seed {} runs {}", s.name, s.seed, s.runs)
                }),
                j.shard.map_or(String::new(), |k| format!(", shard {k}"))
            ))),
            Err(e) => Err(AlignError::Folder(format!(
                "{} holds something that is not a campaign: {}: {e}",
                dir.display(),
                JOURNAL_FILE
            ))),
        }
    }

    /// Starts `campaign` in `dir`, first removing the campaign it holds (its scenario,
    /// journal and result files).
    pub fn replace(dir: &Path, campaign: Campaign, shard: Option<Shard>) -> Result<Self> {
        if dir.join(JOURNAL_FILE).exists() {
            let _lock = lock(dir)?;
            for name in [
                SCENARIO_FILE,
                JOURNAL_FILE,
                "runs.csv",
                "summary.csv",
                "summary.json",
            ] {
                let p = dir.join(name);
                if p.exists() {
                    fs::remove_file(&p).map_err(|e| AlignError::io(&p, "cannot remove", e))?;
                }
            }
            let traces = dir.join("traces");
            if traces.exists() {
                fs::remove_dir_all(&traces)
                    .map_err(|e| AlignError::io(&traces, "cannot remove", e))?;
            }
        }
        Self::start(dir, campaign, shard)
    }

    /// Opens the campaign in `dir` to finish it: the scenario and range from its journal,
    /// every finished run kept. A line cut by a kill is cut off the journal.
    pub fn resume(dir: &Path) -> Result<Self> {
        let path = dir.join(JOURNAL_FILE);
        if !path.exists() {
            return Err(AlignError::Folder(format!(
                "{} holds no campaign (no {JOURNAL_FILE})",
                dir.display()
            )));
        }
        let lock = lock(dir)?;
        remove_temporaries(dir);
        let bytes = fs::read(&path).map_err(|e| AlignError::io(&path, "cannot read", e))?;
        let named = |e: AlignError| AlignError::Folder(format!("{}: {e}", path.display()));
        let journal = Journal::decode(&bytes, true).map_err(named)?;
        let campaign =
            Campaign::new(Scenario::from_toml(&journal.scenario).map_err(named)?).map_err(named)?;
        let toml = dir.join(SCENARIO_FILE);
        if fs::read_to_string(&toml).ok().as_deref() != Some(journal.scenario.as_str()) {
            return Err(AlignError::Folder(format!(
                "{} is not the scenario this campaign started with (edited or missing); the campaign's is in the journal's header: restore it, or start a new campaign in another folder",
                toml.display()
            )));
        }
        journal.check(&campaign).map_err(named)?;
        if journal.complete_len < bytes.len() {
            let f = OpenOptions::new().write(true).open(&path);
            f.and_then(|f| f.set_len(journal.complete_len as u64))
                .map_err(|e| AlignError::io(&path, "cannot cut the journal's last line", e))?;
        }
        let mut records = journal.records;
        records.sort_by_key(|r| r.job);
        records.dedup_by_key(|r| r.job);
        Ok(Self {
            dir: dir.to_path_buf(),
            campaign,
            range: journal.range,
            shard: journal.shard,
            records,
            dropped: journal.dropped,
            _lock: lock,
        })
    }

    /// A new folder `dir` holding the complete campaign `records` (e.g. of
    /// [`merge_parts`]).
    pub fn merged(dir: &Path, campaign: Campaign, records: Vec<RunRecord>) -> Result<Self> {
        let mut me = Self::start(dir, campaign, None)?;
        me.append(records)?;
        Ok(me)
    }

    /// The campaign.
    pub fn campaign(&self) -> &Campaign {
        &self.campaign
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The shard this folder runs, if it is one.
    pub fn shard(&self) -> Option<Shard> {
        self.shard
    }

    /// The jobs this folder runs.
    pub fn range(&self) -> Range<u64> {
        self.range.clone()
    }

    /// Journal lines a resume dropped (cut or malformed); their runs are done again.
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// Jobs left to run.
    pub fn todo(&self) -> u64 {
        (self.range.end - self.range.start) - self.records.len() as u64
    }

    /// The finished runs, in job order (all of the range once [`Self::todo`] is 0).
    pub fn records(&self) -> &[RunRecord] {
        &self.records
    }

    fn append(&mut self, recs: Vec<RunRecord>) -> Result<()> {
        append_lines(&self.dir.join(JOURNAL_FILE), &recs)?;
        self.records.extend(recs);
        Ok(())
    }

    /// Runs the jobs left (in parallel on the current rayon pool), journaling them in
    /// chunks of about `chunk` jobs; `progress` is told how many jobs finished. When
    /// `interrupted()` is true after a chunk, it stops there with
    /// [`AlignError::Interrupted`] (every finished run journaled).
    pub fn run(
        &mut self,
        chunk: usize,
        progress: &(dyn Fn(u64) + Sync),
        interrupted: &dyn Fn() -> bool,
    ) -> Result<()> {
        let done: Vec<u64> = self.records.iter().map(|r| r.job).collect();
        let path = self.dir.join(JOURNAL_FILE);
        let total = self.range.end - self.range.start;
        let mut new = Vec::new();
        let outcome =
            self.campaign
                .run_range(self.range.clone(), &done, chunk, progress, &mut |recs| {
                    append_lines(&path, &recs)?;
                    new.extend(recs);
                    if interrupted() {
                        return Err(AlignError::Interrupted {
                            kept: (done.len() + new.len()) as u64,
                            total,
                        });
                    }
                    Ok(())
                });
        self.records.extend(new);
        self.records.sort_by_key(|r| r.job);
        outcome
    }

    /// Writes the result `files` (paths relative to the folder, contents), each
    /// atomically.
    pub fn finish(&self, files: &[(String, String)]) -> Result<()> {
        for (name, text) in files {
            let p = self.dir.join(name);
            if let Some(parent) = p.parent() {
                fs::create_dir_all(parent)
                    .map_err(|e| AlignError::io(parent, "cannot create the folder", e))?;
            }
            write_atomic(&p, text).map_err(|e| AlignError::io(&p, "cannot write", e))?;
        }
        Ok(())
    }
}
