//! A campaign's folder: its scenario, the journal of finished runs (for `--resume` and
//! `--merge`), and the result files, each written atomically.
//!
//! | file | written | what |
//! |---|---|---|
//! | `scenario.toml` | at the start | the resolved scenario |
//! | `shard.toml` | at the start of a shard | `k`, `n` of `--shard k/n` |
//! | `journal.jsonl` | after every chunk of runs, appended and synced | one JSON record per finished run |
//! | `runs.csv` | at the end | one row per run |
//! | `summary.json`, `summary.csv` | at the end of an unsharded campaign or a merge | the tables |
//! | `traces/<case>-<algorithm>-<run>.csv` | as traced runs finish | whole trajectories |
//!
//! Result files go through a temporary file in the same folder and a rename, so a kill
//! never leaves a half-written one. A kill can cut the journal's last line; reading it
//! drops a line that does not parse (that run is simply done again).

use crate::montecarlo::campaign::RunRecord;
use super::run::Trace;
use crate::montecarlo::scenario::Scenario;
use std::fmt::Write as _;
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// Writes `text` to `path` atomically: a temporary file in the same folder, synced, then
/// renamed over `path`.
pub fn write_atomic(path: &Path, text: &str) -> io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    {
        let mut f = File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)
}

/// The journal of a campaign folder.
pub fn journal_path(dir: &Path) -> PathBuf {
    dir.join("journal.jsonl")
}

/// Appends `records` to the journal (one JSON line each) and syncs it.
pub fn append_journal(dir: &Path, records: &[RunRecord]) -> io::Result<()> {
    let mut f = OpenOptions::new()
        .create(true)
        .append(true)
        .open(journal_path(dir))?;
    let mut buf = String::new();
    for r in records {
        buf.push_str(&serde_json::to_string(r).map_err(io::Error::other)?);
        buf.push('\n');
    }
    f.write_all(buf.as_bytes())?;
    f.sync_data()
}

/// The records of a journal, sorted by job and deduplicated (the first record of a job
/// wins); lines that do not parse (a write cut by a kill) are dropped. No journal: none.
pub fn read_journal(dir: &Path) -> io::Result<Vec<RunRecord>> {
    let path = journal_path(dir);
    if !path.exists() {
        return Ok(Vec::new());
    }
    let mut recs: Vec<RunRecord> = BufReader::new(File::open(path)?)
        .lines()
        .map_while(|l| l.ok())
        .filter_map(|l| serde_json::from_str(&l).ok())
        .collect();
    recs.sort_by_key(|r| r.job);
    recs.dedup_by_key(|r| r.job);
    Ok(recs)
}

/// A trajectory as CSV: time, errors, sensor outputs, commands, markers.
pub fn trace_csv(t: &Trace) -> String {
    let mut out = String::from(
        "t_s,pitch_arcmin,roll_arcmin,heading_arcmin,gyro_x,gyro_y,gyro_z,accel_x,accel_y,accel_z,gimbal_outer,gimbal_middle,gimbal_inner,command_x,command_y,command_z,servo,stage,iteration\n",
    );
    for i in 0..t.t.len() {
        let (e, g, a, m, c) = (
            t.error_arcmin[i],
            t.gyro[i],
            t.accel[i],
            t.gimbal[i],
            t.command[i],
        );
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            t.t[i],
            e[0],
            e[1],
            e[2],
            g[0],
            g[1],
            g[2],
            a[0],
            a[1],
            a[2],
            m[0],
            m[1],
            m[2],
            c[0],
            c[1],
            c[2],
            u8::from(t.servo[i]),
            t.stage[i],
            t.iteration[i]
        );
    }
    out
}

/// Writes the trajectories of `records` that have one under `dir/traces/`.
pub fn write_traces(dir: &Path, s: &Scenario, records: &[RunRecord]) -> io::Result<()> {
    let cases = s.case_names();
    for r in records {
        if let Some(t) = &r.trace {
            let d = dir.join("traces");
            fs::create_dir_all(&d)?;
            let name = format!(
                "{}-{}-{}.csv",
                cases[r.case],
                s.algorithms[r.algorithm].name(),
                r.run
            );
            write_atomic(&d.join(name), &trace_csv(t))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.txt");
        write_atomic(&p, "one").unwrap();
        write_atomic(&p, "two").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "two");
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_cut_journal_line_is_dropped() {
        let d = tempfile::tempdir().unwrap();
        let mut s = crate::montecarlo::scenario::paper();
        s.runs = 1;
        s.duration_s = 1.0;
        let c = crate::montecarlo::campaign::Campaign::new(s).unwrap();
        let recs: Vec<_> = (0..3).map(|g| c.run_job(g)).collect();
        append_journal(d.path(), &recs[..2]).unwrap();
        // A kill in the middle of the third line.
        let line = serde_json::to_string(&recs[2]).unwrap();
        let mut f = OpenOptions::new()
            .append(true)
            .open(journal_path(d.path()))
            .unwrap();
        f.write_all(&line.as_bytes()[..line.len() / 2]).unwrap();
        let back = read_journal(d.path()).unwrap();
        assert_eq!(back, recs[..2].to_vec());
    }
}
