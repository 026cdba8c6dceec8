//! Contract: a campaign folder has one writer at a time (a second is refused while the
//! first lives), an interrupt keeps every run finished, a rerun of the same campaign
//! resumes it, another campaign is refused unless replaced, and a killed writer's
//! temporary files are cleaned.

use gyroalign_align::{Campaign, CampaignFolder, Shard, preset};
use std::fs;

/// The paper preset cut to 2 runs of 2 s: 60 jobs.
fn campaign(seed: u64) -> Campaign {
    let mut s = preset("paper").unwrap();
    s.runs = 2;
    s.duration_s = 2.0;
    s.seed = seed;
    Campaign::new(s).unwrap()
}

#[test]
fn one_writer_at_a_time() {
    let d = tempfile::tempdir().unwrap();
    let first = CampaignFolder::start(d.path(), campaign(1), None).unwrap();
    for second in [
        CampaignFolder::resume(d.path()),
        CampaignFolder::start_or_resume(d.path(), campaign(1), None),
    ] {
        let e = second.unwrap_err().to_string();
        assert!(e.contains("is being written by another process"), "{e}");
    }
    drop(first);
    assert!(CampaignFolder::resume(d.path()).is_ok());
}

#[test]
fn reruns_resume_the_same_campaign_and_refuse_another() {
    let d = tempfile::tempdir().unwrap();
    let never = || false;
    let mut f = CampaignFolder::start(d.path(), campaign(1), None).unwrap();
    // Interrupted after the first chunk, on one worker: the runs then under way (at most
    // one in hand and two queued for the database) are committed too.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let finished = std::sync::atomic::AtomicU64::new(0);
    let count = |n| {
        finished.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
    };
    let e = one.install(|| f.run(8, &count, &|| true)).unwrap_err();
    let kept = f.records().len();
    assert_eq!(
        e.to_string(),
        format!("interrupted: {kept} of 60 runs are kept")
    );
    assert!((10..60).contains(&kept), "{kept}");
    assert_eq!(
        kept as u64,
        finished.into_inner(),
        "every run finished is kept"
    );
    drop(f);
    let mut f = CampaignFolder::start_or_resume(d.path(), campaign(1), None).unwrap();
    assert_eq!(f.records().len(), kept);
    f.run(8, &|_| {}, &never).unwrap();
    assert_eq!(f.todo(), 0);
    drop(f);
    let e = CampaignFolder::start_or_resume(d.path(), campaign(2), None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("holds another campaign (60 runs of scenario paper seed 1 runs 2)"),
        "{e}"
    );
    let shard = Some(Shard::new(1, 2).unwrap());
    let e = CampaignFolder::start_or_resume(d.path(), campaign(1), shard)
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds another campaign"), "{e}");
    let f = CampaignFolder::replace(d.path(), campaign(2), None).unwrap();
    assert_eq!((f.records().len(), f.todo()), (0, 60));
}

#[test]
fn resume_refuses_an_edited_scenario_and_cleans_temporaries() {
    let d = tempfile::tempdir().unwrap();
    drop(CampaignFolder::start(d.path(), campaign(1), None).unwrap());
    fs::write(d.path().join(".runs.csv.tmp-999"), "half").unwrap();
    drop(CampaignFolder::resume(d.path()).unwrap());
    assert!(!d.path().join(".runs.csv.tmp-999").exists());
    let toml = d.path().join("scenario.toml");
    let edited = fs::read_to_string(&toml)
        .unwrap()
        .replace("seed = 1", "seed = 999");
    fs::write(&toml, edited).unwrap();
    let e = CampaignFolder::resume(d.path()).unwrap_err().to_string();
    assert!(
        e.contains("is not the scenario this campaign started with"),
        "{e}"
    );
    let e = CampaignFolder::resume(&d.path().join("nothing"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds no campaign"), "{e}");
}

#[test]
fn a_folder_of_an_earlier_version_is_refused_unless_replaced() {
    let d = tempfile::tempdir().unwrap();
    fs::write(
        d.path().join("journal.jsonl"),
        "{\"gyroalign_journal\":1}\n",
    )
    .unwrap();
    for e in [
        CampaignFolder::start(d.path(), campaign(1), None).unwrap_err(),
        CampaignFolder::start_or_resume(d.path(), campaign(1), None).unwrap_err(),
    ] {
        let e = e.to_string();
        assert!(
            e.contains("a campaign of an earlier gyroalign (journal.jsonl)"),
            "{e}"
        );
    }
    let f = CampaignFolder::replace(d.path(), campaign(1), None).unwrap();
    assert_eq!(f.todo(), 60);
    assert!(!d.path().join("journal.jsonl").exists());
}
