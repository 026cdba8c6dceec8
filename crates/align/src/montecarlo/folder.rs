//! A campaign's folder: [`CampaignFolder::start`] (of a whole campaign or of a [`Shard`]),
//! [`resume`](CampaignFolder::resume), [`run`](CampaignFolder::run),
//! [`finish`](CampaignFolder::finish), and [`merge_parts`] of finished shards (folders, or
//! journals such as pyalign's `run_shard` bytes saved) into a
//! [`merged`](CampaignFolder::merged) folder.
//!
//! | file | written | what |
//! |---|---|---|
//! | `runs.sqlite` | at the start, then one transaction per chunk of runs | the truth: table `campaign` (format, version, scenario TOML, job range, shard), table `runs` (the runs.csv columns and each run's self-checking `record`, [`super::journal`]) |
//! | `scenario.toml` | at the start | the resolved scenario, to read or rerun |
//! | result files | at [`finish`](CampaignFolder::finish) | exports of the runs (runs.csv, summary.json, summary.csv, traces/) |
//!
//! SQLite in WAL mode: a chunk is committed whole or not at all, readers (any SQLite tool,
//! `pandas.read_sql`) may watch a running campaign. The writer holds `.lock` for its
//! lifetime. A resume reads the scenario from the database (and refuses a `scenario.toml`
//! edited since), and drops and redoes every run whose record fails its checksum or is not
//! of the campaign. Result files go through a temporary file and a rename. Decisions and
//! costs: `docs/campaign_folder.md`.

use super::campaign::Campaign;
use super::job::Shard;
use super::journal::{self, Header, Journal};
use super::record::{METRIC_COLUMNS, RUN_ID_COLUMNS, RunRecord};
use super::scenario::Scenario;
use crate::{AlignError, Result};
use rusqlite::types::Value;
use rusqlite::{Connection, OpenFlags, params_from_iter};
use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// The scenario file of a campaign folder.
pub const SCENARIO_FILE: &str = "scenario.toml";
/// The database of a campaign folder.
pub const DB_FILE: &str = "runs.sqlite";
/// The lock file of a campaign folder: held exclusively by the one process writing it.
pub const LOCK_FILE: &str = ".lock";
/// The result files [`CampaignFolder::replace`] removes (besides `traces/`).
const RESULT_FILES: [&str; 3] = ["runs.csv", "summary.csv", "summary.json"];
/// The journal of a folder written by gyroalign before its database (format 1).
const OLD_JOURNAL: &str = "journal.jsonl";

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

/// Removes the temporary files a killed [`write_atomic`] or start left in `dir`.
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

/// A database error on `path`, saying what failed.
fn db_err(path: &Path, what: &str) -> impl Fn(rusqlite::Error) -> AlignError {
    let path = path.display().to_string();
    let what = what.to_string();
    move |e| AlignError::Io {
        path: path.clone(),
        message: format!("{what}: {e}"),
    }
}

/// The SQL of the `runs` table: the runs.csv columns, then the record.
fn runs_table_sql() -> String {
    let mut cols: Vec<String> = RUN_ID_COLUMNS
        .iter()
        .map(|c| match *c {
            "job" => "\"job\" INTEGER PRIMARY KEY".to_string(),
            "run" => "\"run\" INTEGER NOT NULL".to_string(),
            "failure" => "\"failure\" TEXT".to_string(),
            c => format!("\"{c}\" TEXT NOT NULL"),
        })
        .collect();
    cols.extend(METRIC_COLUMNS.iter().map(|c| format!("\"{c}\" REAL")));
    cols.push("\"record\" TEXT NOT NULL".into());
    format!("CREATE TABLE runs ({})", cols.join(", "))
}

/// Opens the database at `path`. A campaign's database is in WAL mode (set when it is
/// created, kept in the file), where `synchronous = NORMAL` makes each commit durable
/// against a kill of the process.
fn open_db(path: &Path, flags: OpenFlags) -> Result<Connection> {
    let err = db_err(path, "cannot open the database");
    let conn = Connection::open_with_flags(path, flags).map_err(&err)?;
    conn.busy_timeout(std::time::Duration::from_secs(10))
        .map_err(&err)?;
    conn.pragma_update(None, "synchronous", "NORMAL")
        .map_err(&err)?;
    Ok(conn)
}

/// Column `i` of `r` as a u64 (SQLite's integers are i64).
fn unsigned(r: &rusqlite::Row, i: usize) -> rusqlite::Result<u64> {
    let v: i64 = r.get(i)?;
    u64::try_from(v).map_err(|_| rusqlite::Error::IntegralValueOutOfRange(i, v))
}

/// The header (`campaign` table) of the database at `path` and its number of runs.
fn read_header(conn: &Connection, path: &Path) -> Result<(Header, u64)> {
    let not = |e: rusqlite::Error| {
        AlignError::Folder(format!(
            "{} is not a campaign database: {e}",
            path.display()
        ))
    };
    let h = conn
        .query_row(
            "SELECT format, version, scenario, start, stop, shard FROM campaign",
            [],
            |r| {
                Ok(Header {
                    gyroalign_journal: r.get(0)?,
                    version: r.get(1)?,
                    scenario: r.get(2)?,
                    start: unsigned(r, 3)?,
                    stop: unsigned(r, 4)?,
                    shard: r.get(5)?,
                })
            },
        )
        .map_err(not)?;
    let n = conn
        .query_row("SELECT count(*) FROM runs", [], |r| unsigned(r, 0))
        .map_err(not)?;
    Ok((h, n))
}

/// The header and runs count of the folder `dir`'s database, if it has one.
fn existing(dir: &Path) -> Result<Option<(Header, u64)>> {
    let path = dir.join(DB_FILE);
    if !path.exists() {
        return Ok(None);
    }
    let conn = open_db(&path, OpenFlags::SQLITE_OPEN_READ_WRITE)?;
    read_header(&conn, &path).map(Some)
}

/// Puts a new database of `header` at `dir`/[`DB_FILE`], atomically: built beside it and
/// renamed over it (after removing a killed writer's write-ahead log, which belongs to the
/// database being replaced).
fn create_db(dir: &Path, header: &Header) -> Result<()> {
    let path = dir.join(DB_FILE);
    let tmp = dir.join(format!(".{DB_FILE}.tmp-{}", std::process::id()));
    let _ = fs::remove_file(&tmp);
    let err = db_err(&tmp, "cannot create the database");
    {
        let conn = open_db(&tmp, OpenFlags::default())?;
        conn.query_row("PRAGMA journal_mode = WAL", [], |_| Ok(()))
            .map_err(&err)?;
        conn.execute_batch(&format!(
            "CREATE TABLE campaign (format INTEGER NOT NULL, version TEXT NOT NULL, \
             scenario TEXT NOT NULL, start INTEGER NOT NULL, stop INTEGER NOT NULL, shard TEXT); {};",
            runs_table_sql()
        ))
        .map_err(&err)?;
        conn.execute(
            "INSERT INTO campaign VALUES (?1, ?2, ?3, ?4, ?5, ?6)",
            rusqlite::params![
                header.gyroalign_journal,
                header.version,
                header.scenario,
                header.start as i64,
                header.stop as i64,
                header.shard
            ],
        )
        .map_err(&err)?;
        conn.close().map_err(|(_, e)| err(e))?;
    }
    for side in ["-wal", "-shm"] {
        let p = dir.join(format!("{DB_FILE}{side}"));
        if p.exists() {
            fs::remove_file(&p).map_err(|e| AlignError::io(&p, "cannot remove", e))?;
        }
    }
    fs::rename(&tmp, &path).map_err(|e| AlignError::io(&path, "cannot create", e))
}

/// The values of a record's row in the `runs` table.
fn row(campaign: &Campaign, r: &RunRecord) -> Vec<Value> {
    let s = campaign.scenario();
    let mut v = vec![
        Value::Integer(r.job as i64),
        Value::Text(s.case_names()[r.case].clone()),
        Value::Text(s.algorithms[r.algorithm].label().to_string()),
        Value::Integer(r.run as i64),
        r.failure.clone().map_or(Value::Null, Value::Text),
    ];
    v.extend(
        r.metric_row()
            .iter()
            .map(|m| m.filter(|x| x.is_finite()).map_or(Value::Null, Value::Real)),
    );
    v.push(Value::Text(journal::record_line(r)));
    v
}

/// Appends `recs` to the database in one transaction.
fn append_rows(
    conn: &mut Connection,
    path: &Path,
    campaign: &Campaign,
    recs: &[RunRecord],
) -> Result<()> {
    let err = db_err(path, "cannot add runs to the database");
    let n = RUN_ID_COLUMNS.len() + METRIC_COLUMNS.len() + 1;
    let sql = format!("INSERT INTO runs VALUES ({})", vec!["?"; n].join(", "));
    let tx = conn.transaction().map_err(&err)?;
    {
        let mut st = tx.prepare_cached(&sql).map_err(&err)?;
        for r in recs {
            st.execute(params_from_iter(row(campaign, r)))
                .map_err(&err)?;
        }
    }
    tx.commit().map_err(&err)
}

/// The records of a finished part of a merge: a folder (its database), a database file,
/// or a journal file (a shard's bytes saved); every record checked.
pub fn read_part(path: &Path) -> Result<Journal> {
    let file = if path.is_dir() {
        path.join(DB_FILE)
    } else {
        path.to_path_buf()
    };
    let named = |e: AlignError| AlignError::Folder(format!("{}: {e}", file.display()));
    let mut magic = [0u8; 16];
    let is_db = File::open(&file)
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut magic))
        .is_ok()
        && &magic == b"SQLite format 3\0";
    if !is_db {
        let bytes = fs::read(&file).map_err(|e| AlignError::io(&file, "cannot read", e))?;
        return Journal::decode(&bytes).map_err(named);
    }
    let conn = open_db(&file, OpenFlags::SQLITE_OPEN_READ_ONLY)?;
    let (header, _) = read_header(&conn, &file)?;
    let mut records = Vec::new();
    for (job, line) in rows_of(&conn, &file)? {
        let r = journal::decode_record(line.as_bytes())
            .map_err(|e| named(AlignError::Folder(format!("the record of job {job} {e}"))))?;
        records.push(r);
    }
    Journal::from_header(header, records).map_err(named)
}

/// Every (job, record line) of the `runs` table, in job order.
fn rows_of(conn: &Connection, path: &Path) -> Result<Vec<(i64, String)>> {
    let err = db_err(path, "cannot read the runs (the database is damaged?)");
    let mut st = conn
        .prepare("SELECT job, record FROM runs ORDER BY job")
        .map_err(&err)?;
    let rows = st
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))
        .map_err(&err)?;
    rows.collect::<std::result::Result<_, _>>().map_err(&err)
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

/// A campaign in its folder: what is done (its database) and what is left.
#[derive(Debug)]
pub struct CampaignFolder {
    dir: PathBuf,
    campaign: Campaign,
    range: Range<u64>,
    shard: Option<Shard>,
    /// The finished runs of `range`, by job.
    records: Vec<RunRecord>,
    /// Records a resume dropped (failing their checksum, or not of the campaign; their runs
    /// are done again).
    dropped: usize,
    /// The database, open for appends.
    db: Connection,
    /// The folder's writer lock, held while this value lives.
    _lock: File,
}

impl CampaignFolder {
    /// Starts `campaign` (or its `shard`) in `dir`, created if needed: writes the database
    /// (its `campaign` table) and the scenario. Refuses a folder that holds finished runs
    /// already.
    pub fn start(dir: &Path, campaign: Campaign, shard: Option<Shard>) -> Result<Self> {
        fs::create_dir_all(dir).map_err(|e| AlignError::io(dir, "cannot create the folder", e))?;
        let lock = lock(dir)?;
        remove_temporaries(dir);
        if dir.join(OLD_JOURNAL).exists() {
            return Err(AlignError::Folder(format!(
                "{} holds a campaign of an earlier gyroalign ({OLD_JOURNAL}): finish it with that version, or choose another folder, or --force to replace it",
                dir.display()
            )));
        }
        match existing(dir) {
            Ok(Some((_, done))) if done > 0 => {
                return Err(AlignError::Folder(format!(
                    "{} holds a campaign already ({done} runs done): resume it or choose another folder",
                    dir.display()
                )));
            }
            Ok(_) => {}
            Err(e) => {
                return Err(AlignError::Folder(format!(
                    "{} holds something that is not a campaign ({e}): choose another folder, or --force to replace it",
                    dir.display()
                )));
            }
        }
        Self::create(dir, campaign, shard, lock)
    }

    /// The new campaign's database, then its scenario file (a kill in between leaves a
    /// campaign of no runs, which the next start replaces).
    fn create(dir: &Path, campaign: Campaign, shard: Option<Shard>, lock: File) -> Result<Self> {
        let range = shard.map_or(0..campaign.jobs(), |s| s.range(campaign.jobs()));
        create_db(dir, &Header::of(&campaign, &range, shard))?;
        let scenario = dir.join(SCENARIO_FILE);
        write_atomic(&scenario, &campaign.scenario().to_toml())
            .map_err(|e| AlignError::io(&scenario, "cannot write", e))?;
        Ok(Self {
            db: open_db(&dir.join(DB_FILE), OpenFlags::default())?,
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
        let header = existing(dir).map_err(|e| {
            AlignError::Folder(format!(
                "{} holds something that is not a campaign: {e}",
                dir.display()
            ))
        })?;
        let Some((h, done)) = header.filter(|(_, done)| *done > 0) else {
            return Self::start(dir, campaign, shard);
        };
        let theirs = h
            .shard
            .as_deref()
            .map(str::parse::<Shard>)
            .transpose()
            .ok()
            .flatten();
        if h.scenario == campaign.scenario().to_toml() && theirs == shard {
            return Self::resume(dir);
        }
        Err(AlignError::Folder(format!(
            "{} holds another campaign ({done} runs of {}{})",
            dir.display(),
            Scenario::from_toml(&h.scenario).map_or("an unreadable scenario".into(), |s| {
                format!("scenario {} seed {} runs {}", s.name, s.seed, s.runs)
            }),
            h.shard.map_or(String::new(), |k| format!(", shard {k}"))
        )))
    }

    /// Starts `campaign` in `dir` in place of the campaign it holds. Atomic: the result
    /// files go first (the old campaign stays whole and finishable), then the new database
    /// is renamed over the old one.
    pub fn replace(dir: &Path, campaign: Campaign, shard: Option<Shard>) -> Result<Self> {
        fs::create_dir_all(dir).map_err(|e| AlignError::io(dir, "cannot create the folder", e))?;
        let lock = lock(dir)?;
        remove_temporaries(dir);
        for name in RESULT_FILES.iter().chain(&[OLD_JOURNAL]) {
            let p = dir.join(name);
            if p.exists() {
                fs::remove_file(&p).map_err(|e| AlignError::io(&p, "cannot remove", e))?;
            }
        }
        let traces = dir.join("traces");
        if traces.exists() {
            fs::remove_dir_all(&traces).map_err(|e| AlignError::io(&traces, "cannot remove", e))?;
        }
        Self::create(dir, campaign, shard, lock)
    }

    /// Opens the campaign in `dir` to finish it: the scenario and range from its database,
    /// every finished run whose record holds kept; the others are deleted, to be run again.
    pub fn resume(dir: &Path) -> Result<Self> {
        let path = dir.join(DB_FILE);
        if !path.exists() {
            return Err(AlignError::Folder(format!(
                "{} holds no campaign (no {DB_FILE})",
                dir.display()
            )));
        }
        let lock = lock(dir)?;
        remove_temporaries(dir);
        let named = |e: AlignError| AlignError::Folder(format!("{}: {e}", path.display()));
        let db = open_db(&path, OpenFlags::default())?;
        let (header, _) = read_header(&db, &path)?;
        let journal = Journal::from_header(header, Vec::new()).map_err(named)?;
        let campaign =
            Campaign::new(Scenario::from_toml(&journal.scenario).map_err(named)?).map_err(named)?;
        let toml = dir.join(SCENARIO_FILE);
        if fs::read_to_string(&toml).ok().as_deref() != Some(journal.scenario.as_str()) {
            return Err(AlignError::Folder(format!(
                "{} is not the scenario this campaign started with (edited or missing); the campaign's is in {DB_FILE} (table campaign): restore it, or start a new campaign in another folder",
                toml.display()
            )));
        }
        journal.check_campaign(&campaign).map_err(named)?;
        let mut records = Vec::new();
        let mut bad = Vec::new();
        for (job, line) in rows_of(&db, &path)? {
            match journal::decode_record(line.as_bytes()) {
                Ok(r) if r.job as i64 == job && journal.holds(&campaign, &r) => records.push(r),
                _ => bad.push(job),
            }
        }
        let err = db_err(&path, "cannot delete the damaged runs");
        for job in &bad {
            db.execute("DELETE FROM runs WHERE job = ?1", [job])
                .map_err(&err)?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            campaign,
            range: journal.range,
            shard: journal.shard,
            records,
            dropped: bad.len(),
            db,
            _lock: lock,
        })
    }

    /// A new folder `dir` holding the complete campaign `records` (e.g. of
    /// [`merge_parts`]).
    pub fn merged(dir: &Path, campaign: Campaign, records: Vec<RunRecord>) -> Result<Self> {
        let mut me = Self::start(dir, campaign, None)?;
        append_rows(&mut me.db, &dir.join(DB_FILE), &me.campaign, &records)?;
        me.records = records;
        Ok(me)
    }

    /// How many runs the database of the folder `dir` holds, read without taking the
    /// writer's lock (a running campaign may be watched so).
    pub fn runs_in(dir: &Path) -> Result<u64> {
        let path = dir.join(DB_FILE);
        if !path.exists() {
            return Err(AlignError::Folder(format!(
                "{} holds no campaign (no {DB_FILE})",
                dir.display()
            )));
        }
        let conn = open_db(&path, OpenFlags::SQLITE_OPEN_READ_ONLY)?;
        Ok(read_header(&conn, &path)?.1)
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

    /// Records a resume dropped (failing their checksum, or not of the campaign); their
    /// runs are done again.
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

    /// Runs the jobs left (in parallel on the current rayon pool), committing them to the
    /// database in chunks of about `chunk` jobs; `progress` is told how many jobs finished.
    /// When `interrupted()` is true after a commit, no new run starts: the runs under way
    /// finish and are committed, then it returns [`AlignError::Interrupted`] (unless no
    /// run was left).
    pub fn run(
        &mut self,
        chunk: usize,
        progress: &(dyn Fn(u64) + Sync),
        interrupted: &(dyn Fn() -> bool + Sync),
    ) -> Result<()> {
        let done: Vec<u64> = self.records.iter().map(|r| r.job).collect();
        let path = self.dir.join(DB_FILE);
        let total = self.range.end - self.range.start;
        let mut new = Vec::new();
        let (campaign, db) = (&self.campaign, &mut self.db);
        let stop = AtomicBool::new(false);
        let outcome = campaign.run_range(
            self.range.clone(),
            &done,
            chunk,
            &stop,
            progress,
            &mut |recs| {
                append_rows(db, &path, campaign, &recs)?;
                new.extend(recs);
                if interrupted() {
                    stop.store(true, Ordering::Relaxed);
                }
                Ok(())
            },
        );
        let kept = (done.len() + new.len()) as u64;
        self.records.extend(new);
        self.records.sort_by_key(|r| r.job);
        outcome?;
        if stop.load(Ordering::Relaxed) && kept < total {
            return Err(AlignError::Interrupted { kept, total });
        }
        Ok(())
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
