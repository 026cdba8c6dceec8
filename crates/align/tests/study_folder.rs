//! Contract: a study's folder is a campaign folder per point (`points/NNN`) under the
//! study's own `study.toml`: run in shards and merged, its study.json is byte for byte the
//! unsharded study's; rerun, it runs nothing; another study there is refused unless
//! replaced; a solve (each point depending on the last) is not sharded.

use gyroalign_align::study::folder::{StudyFolder, point_dir};
use gyroalign_align::{Shard, Study, StudyResult, outputs};
use std::path::Path;

const SWEEP: &str = r#"
extends = "paper"
runs = 5
duration_s = 30.0
[[noise_cases]]
name = "white"
gyro = { arw_deg_per_sqrt_h = 0.002 }
[[algorithms]]
[algorithms.two_stage]
[[algorithms]]
[algorithms.analytic]
[study]
kind = "sweep"
parameters = { "plant.site.latitude_deg" = [20, 40, 60] }
"#;

/// Runs the study in `dir` (its shard), as the CLI does; the number of runs it ran and,
/// for a whole study, the result.
fn run_in(dir: &Path, study: Study, shard: Option<Shard>) -> (u64, Option<StudyResult>) {
    let folder = StudyFolder::open(dir, study, shard, false).unwrap();
    let mut ran = 0;
    let mut point = |i: usize, _: &str, c: &gyroalign_align::Campaign| {
        let mut f = folder.point(i, c)?;
        ran += f.todo();
        f.run(7, &|_| {}, &|| false)?;
        f.finish(&outputs(c, f.records(), f.shard().is_none()))?;
        Ok(f.records().to_vec())
    };
    if shard.is_some() {
        for (i, (name, c)) in folder
            .study()
            .campaigns()
            .unwrap()
            .unwrap()
            .iter()
            .enumerate()
        {
            point(i, name, c).unwrap();
        }
        return (ran, None);
    }
    let r = folder.study().run(&mut point).unwrap();
    folder.finish(&r).unwrap();
    (ran, Some(r))
}

#[test]
fn shards_merged_are_the_study_and_a_rerun_runs_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let study = Study::from_toml(SWEEP).unwrap();
    let whole = study.run(&mut |_, _, c| Ok(c.run_all())).unwrap();
    let mut parts = Vec::new();
    for k in 1..=2 {
        let d = tmp.path().join(format!("shard{k}"));
        let (ran, _) = run_in(&d, study.clone(), Some(Shard::new(k, 2).unwrap()));
        assert!(ran > 0);
        parts.push(d);
    }
    let out = tmp.path().join("merged");
    StudyFolder::merge(&out, &parts).unwrap();
    let (ran, merged) = run_in(&out, study.clone(), None);
    assert_eq!(ran, 0, "a merged study is complete");
    assert_eq!(merged.unwrap().to_json(), whole.to_json());
    assert_eq!(
        std::fs::read_to_string(out.join("study.json")).unwrap(),
        whole.to_json()
    );
    assert!(point_dir(&out, 2).join("summary.json").exists());
    // Rerun in place: nothing to do, the same files.
    let (ran, again) = run_in(&out, study.clone(), None);
    assert_eq!((ran, again.unwrap().to_csv()), (0, whole.to_csv()));
}

#[test]
fn another_study_is_refused_unless_replaced_and_a_solve_is_not_sharded() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    run_in(&dir, Study::from_toml(SWEEP).unwrap(), None);
    let other = Study::from_toml(&SWEEP.replace("[20, 40, 60]", "[20, 40]")).unwrap();
    let e = StudyFolder::open(&dir, other.clone(), None, false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("holds another study (a sweep of scenario paper)"),
        "{e}"
    );
    // The same study as a shard is another folder's content too.
    let e = StudyFolder::open(
        &dir,
        Study::from_toml(SWEEP).unwrap(),
        Some(Shard::new(1, 2).unwrap()),
        false,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("holds another study"), "{e}");
    StudyFolder::open(&dir, other, None, true).unwrap();
    assert!(!dir.join("points").exists() && !dir.join("study.json").exists());
    let solve = Study::from_toml(
        r#"
extends = "paper"
runs = 5
[[noise_cases]]
name = "none"
[[algorithms]]
[algorithms.two_stage]
[study]
kind = "solve"
parameter = "plant.gyro.turn_on_bias_sigma_deg_per_h"
range = [0.001, 0.1]
requirement = { channel = "heading", statistic = "rms", at_most = 3.0 }
"#,
    )
    .unwrap();
    let e = StudyFolder::open(
        &tmp.path().join("solve"),
        solve,
        Some(Shard::new(1, 2).unwrap()),
        false,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("shard = 1/2: a solve cannot be sharded"),
        "{e}"
    );
    // A campaign's folder is not a study's.
    let camp = tmp.path().join("campaign");
    let mut s = gyroalign_align::preset("paper").unwrap();
    s.runs = 1;
    s.duration_s = 1.0;
    gyroalign_align::CampaignFolder::start(&camp, gyroalign_align::Campaign::new(s).unwrap(), None)
        .unwrap();
    let e = StudyFolder::open(&camp, Study::from_toml(SWEEP).unwrap(), None, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("holds a campaign, not a study"), "{e}");
}
