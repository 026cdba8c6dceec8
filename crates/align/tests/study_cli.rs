//! Contract: `montecarlo study FILE` runs a study into its folder and prints its table;
//! its study.json is byte for byte the same on 1 or 2 threads and from two shards merged
//! (`--shard K/N`, then `study --merge`); interrupted (Ctrl-C) it keeps its runs, says how
//! to finish, and finished so gives the uninterrupted study.json; a bad study or option
//! exits 2 with one line naming the field, the value and what is allowed.

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_montecarlo");

const SWEEP: &str = r#"
extends = "paper"
runs = 4
duration_s = 30.0
[[noise_cases]]
name = "white"
gyro = { arw_deg_per_sqrt_h = 0.002 }
[[algorithms]]
[algorithms.two_stage]
[[algorithms]]
[algorithms.kalman]
[study]
kind = "sweep"
parameters = { "noise_cases.white.scale" = { log = [0.1, 10, 3] } }
requirement = { channel = "heading", statistic = "rms", at_most = 3.0 }
"#;

fn mc(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) -> String {
    let o = mc(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).unwrap()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn threads_and_merged_shards_give_the_same_study() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("sweep.toml");
    fs::write(&file, SWEEP).unwrap();
    let out = |n: &str| d.path().join(n);
    let printed = ok(&[
        "study",
        path(&file),
        "--threads",
        "1",
        "--out",
        path(&out("t1")),
    ]);
    assert!(
        printed.contains("sweep study: final error RMS"),
        "{printed}"
    );
    assert!(
        printed.contains("white.scale=0.1 | white/two_stage |"),
        "{printed}"
    );
    assert!(printed.contains("heading rms at 30 s <= 3"), "{printed}");
    ok(&[
        "study",
        path(&file),
        "--threads",
        "2",
        "--quiet",
        "--out",
        path(&out("t2")),
    ]);
    for k in ["1/2", "2/2"] {
        let o = ok(&[
            "study",
            path(&file),
            "--shard",
            k,
            "--out",
            path(&out(&k.replace('/', "of"))),
        ]);
        assert!(
            o.contains(&format!("study shard {k} done (3 points)")),
            "{o}"
        );
    }
    ok(&[
        "study",
        "--merge",
        path(&out("1of2")),
        path(&out("2of2")),
        "--quiet",
        "--out",
        path(&out("merged")),
    ]);
    let json = |n: &str| fs::read_to_string(out(n).join("study.json")).unwrap();
    assert_eq!(json("t1"), json("t2"));
    assert_eq!(json("t1"), json("merged"));
    for f in ["study.csv", "study.toml", "points/002/summary.json"] {
        assert!(out("t1").join(f).exists(), "{f}");
    }
    // A rerun of the same study there runs nothing and prints the same table.
    let again = ok(&["study", path(&file), "--out", path(&out("t1"))]);
    assert_eq!(again, printed);
}

#[test]
fn bad_studies_and_options_exit_2_in_one_line() {
    let d = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = d.path().join(name);
        fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let bad_path = write(
        "p.toml",
        &SWEEP.replace("noise_cases.white.scale", "noise_cases.white.scal"),
    );
    let no_study = write("n.toml", "runs = 3\n");
    let good = write("g.toml", SWEEP);
    let out = d.path().join("o");
    for (args, want) in [
        (
            vec!["study", bad_path.as_str()],
            "noise_cases.white has no key \"scal\"",
        ),
        (
            vec!["study", no_study.as_str()],
            "study = missing: a study file needs a [study] table",
        ),
        (
            vec!["study", "/no/such.toml"],
            "FILE = /no/such.toml: cannot read",
        ),
        (
            vec!["study", good.as_str(), "--shard", "3/2"],
            "--shard = 3/2: must be K/N",
        ),
        (
            vec!["study", good.as_str(), "--runs", "0"],
            "error: --runs = 0: must be in 1..=",
        ),
        (
            vec!["study", "--merge", good.as_str()],
            "--merge needs --out DIR",
        ),
        (
            vec!["study"],
            "the following required arguments were not provided",
        ),
    ] {
        let mut args = args.clone();
        let o_str = path(&out).to_string();
        if !args.contains(&"--merge") {
            args.extend(["--out", o_str.as_str()]);
        }
        let o = mc(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    }
    // A campaign folder is not a study's, and another study needs --force.
    ok(&["study", good.as_str(), "--quiet", "--out", path(&out)]);
    let other = write("o.toml", &SWEEP.replace("[0.1, 10, 3]", "[0.1, 10, 2]"));
    let o = mc(&["study", other.as_str(), "--quiet", "--out", path(&out)]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds another study"));
    ok(&[
        "study",
        other.as_str(),
        "--quiet",
        "--force",
        "--out",
        path(&out),
    ]);
}

#[test]
fn ctrl_c_keeps_the_finished_runs_and_says_how_to_finish_the_study() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("sweep.toml");
    fs::write(
        &file,
        SWEEP
            .replace("runs = 4", "runs = 60")
            .replace("30.0", "120.0"),
    )
    .unwrap();
    let out = d.path().join("out");
    let child = Command::new(BIN)
        .args([
            "study",
            path(&file),
            "--threads",
            "1",
            "--chunk",
            "4",
            "--quiet",
        ])
        .args(["--out", path(&out)])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let first = out.join("points").join("000");
    let t0 = std::time::Instant::now();
    while gyroalign_align::CampaignFolder::runs_in(&first).unwrap_or(0) < 5 {
        assert!(t0.elapsed().as_secs() < 120, "no progress");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    let resume = format!(
        "finish the study with: {BIN} study {} --out {}",
        path(&file),
        path(&out)
    );
    assert!(
        err.contains("runs are kept in") && err.contains(&resume),
        "{err}"
    );
    assert!(
        !out.join("study.json").exists(),
        "an interrupted study has no results yet"
    );
    ok(&["study", path(&file), "--quiet", "--out", path(&out)]);
    let whole = d.path().join("whole");
    ok(&["study", path(&file), "--quiet", "--out", path(&whole)]);
    assert_eq!(
        fs::read_to_string(out.join("study.json")).unwrap(),
        fs::read_to_string(whole.join("study.json")).unwrap()
    );
}
