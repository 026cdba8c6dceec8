//! Contract: a campaign folder's database keeps every finished run through damage — a run
//! record that fails its checksum, or that is another job's, is dropped and recomputed on
//! resume; a file that is not a campaign database is refused, naming it — and the resumed
//! campaign's result files, traces included, are byte-identical to an uninterrupted one's.
//! The runs table is plain SQL: its columns are runs.csv's.

use gyroalign_align::{Campaign, CampaignFolder, outputs, preset, run_columns};
use rusqlite::Connection;
use std::fs;
use std::path::Path;

/// The paper preset cut to 2 runs of 3 s, run 0 of each group traced: 60 jobs.
fn campaign() -> Campaign {
    let mut s = preset("paper").unwrap();
    s.runs = 2;
    s.duration_s = 3.0;
    s.trace_runs = 1;
    Campaign::new(s).unwrap()
}

fn finish(f: &CampaignFolder) -> Vec<(String, String)> {
    let files = outputs(f.campaign(), f.records(), true);
    f.finish(&files).unwrap();
    files
}

fn sql(dir: &Path) -> Connection {
    Connection::open(dir.join("runs.sqlite")).unwrap()
}

#[test]
fn damaged_records_are_recomputed_and_the_files_come_out_the_same() {
    let d = tempfile::tempdir().unwrap();
    let (whole, cut) = (d.path().join("whole"), d.path().join("cut"));
    let mut f = CampaignFolder::start(&whole, campaign(), None).unwrap();
    f.run(16, &|_| {}, &|| false).unwrap();
    let expected = finish(&f);
    assert!(expected.iter().any(|(n, _)| n.starts_with("traces/")));
    drop(f);

    let mut f = CampaignFolder::start(&cut, campaign(), None).unwrap();
    // Interrupted after the first chunk, on one worker: the runs then under way (at most
    // one in hand and two queued for the database) are committed too.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let e = one.install(|| f.run(16, &|_| {}, &|| true)).unwrap_err();
    assert!(e.to_string().starts_with("interrupted: "), "{e}");
    drop(f);
    let kept = CampaignFolder::runs_in(&cut).unwrap();
    assert!((3..60).contains(&kept), "{kept}");
    // Job 0's record altered in place (valid JSON, a traced run), job 1's replaced by
    // job 2's record (a foreign line).
    let db = sql(&cut);
    let n = db
        .execute(
            "UPDATE runs SET record = replace(record, '\"run\":0', '\"run\":1') WHERE job = 0",
            [],
        )
        .unwrap();
    assert_eq!(n, 1);
    db.execute(
        "UPDATE runs SET record = (SELECT record FROM runs WHERE job = 2) WHERE job = 1",
        [],
    )
    .unwrap();
    drop(db);
    let mut f = CampaignFolder::resume(&cut).unwrap();
    assert_eq!(f.dropped(), 2);
    assert_eq!(f.records().len() as u64, kept - 2);
    f.run(16, &|_| {}, &|| false).unwrap();
    assert_eq!(finish(&f), expected);
    drop(f);
    for (name, text) in &expected {
        assert_eq!(&fs::read_to_string(cut.join(name)).unwrap(), text, "{name}");
    }
    // The runs table has runs.csv's columns (and the record), one row per job.
    let db = sql(&cut);
    let cols: Vec<String> = db
        .prepare("SELECT * FROM runs")
        .unwrap()
        .column_names()
        .into_iter()
        .map(String::from)
        .collect();
    let mut want: Vec<String> = run_columns().map(String::from).collect();
    want.push("record".into());
    assert_eq!(cols, want);
    let rows: i64 = db
        .query_row(
            "SELECT count(*) FROM runs WHERE \"case\" = 'white'",
            [],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(rows, 10); // 5 algorithms × 2 runs
}

#[test]
fn what_is_not_a_campaign_database_is_refused_by_name() {
    let d = tempfile::tempdir().unwrap();
    fs::write(d.path().join("runs.sqlite"), "not a database, just text").unwrap();
    for e in [
        CampaignFolder::start(d.path(), campaign(), None).unwrap_err(),
        CampaignFolder::start_or_resume(d.path(), campaign(), None).unwrap_err(),
        CampaignFolder::resume(d.path()).unwrap_err(),
    ] {
        let e = e.to_string();
        assert!(e.contains("runs.sqlite") && e.contains("not a"), "{e}");
    }
    // A SQLite database of something else.
    fs::remove_file(d.path().join("runs.sqlite")).unwrap();
    let db = sql(d.path());
    db.execute_batch("CREATE TABLE t (x)").unwrap();
    drop(db);
    let e = CampaignFolder::resume(d.path()).unwrap_err().to_string();
    assert!(e.contains("is not a campaign database"), "{e}");
    // --force replaces it.
    let f = CampaignFolder::replace(d.path(), campaign(), None).unwrap();
    assert_eq!(f.todo(), 60);
}
