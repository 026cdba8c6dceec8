//! The `montecarlo` binary: determinism across threads and shards, resume after a kill,
//! the preset as TOML, and bad input (exit status 2, one line naming field and value).

use gyroalign_align::CampaignFolder;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_montecarlo");

fn mc(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) {
    let o = mc(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A small campaign: the paper preset (six noise cases, four algorithms), 3 runs of 120 s.
fn small_scenario(dir: &Path, runs: usize, duration_s: f64) -> PathBuf {
    let o = mc(&["--print-preset"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    let mut s = gyroalign_align::Scenario::from_toml(&text).unwrap();
    s.runs = runs;
    s.duration_s = duration_s;
    let p = dir.join("small.toml");
    fs::write(&p, s.to_toml()).unwrap();
    p
}

fn read(p: &Path) -> Vec<u8> {
    fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn summary_is_identical_for_1_2_8_threads_and_3_merged_shards() {
    let d = tempfile::tempdir().unwrap();
    let cfg = small_scenario(d.path(), 3, 120.0);
    let cfg = cfg.to_str().unwrap();
    let out = |n: &str| d.path().join(n);
    for t in ["1", "2", "8"] {
        ok(&[
            "--config",
            cfg,
            "--threads",
            t,
            "--quiet",
            "--out",
            out(t).to_str().unwrap(),
        ]);
    }
    let reference = read(&out("1").join("summary.json"));
    assert!(reference.len() > 1000);
    for t in ["2", "8"] {
        assert_eq!(read(&out(t).join("summary.json")), reference, "{t} threads");
        assert_eq!(
            read(&out(t).join("runs.csv")),
            read(&out("1").join("runs.csv"))
        );
    }
    let mut shards = Vec::new();
    for k in 1..=3 {
        let dir = out(&format!("shard{k}"));
        ok(&[
            "--config",
            cfg,
            "--shard",
            &format!("{k}/3"),
            "--threads",
            "2",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(
            !dir.join("summary.json").exists(),
            "a shard writes no summary"
        );
        shards.push(dir.to_str().unwrap().to_string());
    }
    let merged = out("merged");
    let mut args = vec!["--quiet", "--out", merged.to_str().unwrap(), "--merge"];
    args.extend(shards.iter().map(String::as_str));
    ok(&args);
    assert_eq!(
        read(&merged.join("summary.json")),
        reference,
        "merged shards"
    );
    assert_eq!(
        read(&merged.join("summary.csv")),
        read(&out("1").join("summary.csv"))
    );
    assert_eq!(
        read(&merged.join("runs.csv")),
        read(&out("1").join("runs.csv"))
    );
    // Merging an incomplete set is refused.
    let o = mc(&[
        "--quiet",
        "--out",
        out("bad").to_str().unwrap(),
        "--merge",
        &shards[0],
        &shards[2],
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("run the missing shards"));
}

#[test]
fn a_killed_campaign_resumed_gives_the_uninterrupted_summary() {
    let d = tempfile::tempdir().unwrap();
    // 6 × 5 × 4 = 120 runs of 600 s, one thread, a commit every 4 runs: a few
    // seconds in all, killed as soon as the database holds runs.
    let cfg = small_scenario(d.path(), 4, 600.0);
    let cfg = cfg.to_str().unwrap();
    let full = d.path().join("full");
    ok(&[
        "--config",
        cfg,
        "--threads",
        "2",
        "--quiet",
        "--out",
        full.to_str().unwrap(),
    ]);
    let cut = d.path().join("cut");
    let mut child = Command::new(BIN)
        .args([
            "--config",
            cfg,
            "--threads",
            "1",
            "--chunk",
            "4",
            "--quiet",
            "--out",
            cut.to_str().unwrap(),
        ])
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while CampaignFolder::runs_in(&cut).unwrap_or(0) < 8 {
        assert!(t0.elapsed().as_secs() < 120, "no progress");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = CampaignFolder::runs_in(&cut).unwrap();
    assert!(
        !cut.join("summary.json").exists(),
        "killed before the end (done {done} of 120)"
    );
    // Another campaign in the folder is refused, naming --out and --force; a plain rerun
    // of the same one finishes it (as --resume does).
    let o = mc(&[
        "--config",
        cfg,
        "--seed",
        "7",
        "--quiet",
        "--out",
        cut.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--out =") && err.contains("--force"), "{err}");
    ok(&[
        "--config",
        cfg,
        "--threads",
        "2",
        "--quiet",
        "--out",
        cut.to_str().unwrap(),
    ]);
    assert_eq!(
        read(&cut.join("summary.json")),
        read(&full.join("summary.json"))
    );
    // Run again: the tables from the folder, nothing recomputed.
    let db = read(&cut.join("runs.sqlite"));
    let o = mc(&["--config", cfg, "--out", cut.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("0 runs to do"));
    // The paper's experiment read back from its TOML (4 runs of 600 s): its values beside.
    assert!(String::from_utf8_lossy(&o.stdout).contains("paper Table 2"));
    assert_eq!(read(&cut.join("runs.sqlite")), db);
    assert_eq!(read(&cut.join("runs.csv")), read(&full.join("runs.csv")));
}

#[test]
fn ctrl_c_keeps_the_finished_runs_and_says_how_to_finish() {
    let d = tempfile::tempdir().unwrap();
    let cfg = small_scenario(d.path(), 4, 600.0);
    let cfg = cfg.to_str().unwrap();
    let out = d.path().join("out");
    let child = Command::new(BIN)
        .args(["--config", cfg, "--threads", "1", "--chunk", "4"])
        .args(["--quiet", "--out", out.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    while CampaignFolder::runs_in(&out).unwrap_or(0) < 5 {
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
    assert!(
        err.contains("runs are kept in") && err.contains("--resume --out"),
        "{err}"
    );
    let kept = CampaignFolder::runs_in(&out).unwrap();
    assert!(
        kept < 120 && err.contains(&format!("interrupted: {kept} of 120")),
        "{err}"
    );
    ok(&["--resume", "--quiet", "--out", out.to_str().unwrap()]);
    let whole = d.path().join("whole");
    ok(&["--config", cfg, "--quiet", "--out", whole.to_str().unwrap()]);
    assert_eq!(
        read(&out.join("summary.json")),
        read(&whole.join("summary.json"))
    );
}

#[test]
fn the_preset_printed_as_toml_reads_back_to_the_same_campaign() {
    let d = tempfile::tempdir().unwrap();
    let o = mc(&["--print-preset", "--runs", "2"]);
    assert!(o.status.success());
    let p = d.path().join("paper.toml");
    fs::write(&p, &o.stdout).unwrap();
    let a = d.path().join("a");
    let b = d.path().join("b");
    ok(&[
        "--config",
        p.to_str().unwrap(),
        "--quiet",
        "--out",
        a.to_str().unwrap(),
    ]);
    ok(&["--runs", "2", "--quiet", "--out", b.to_str().unwrap()]);
    assert_eq!(read(&a.join("summary.json")), read(&b.join("summary.json")));
}

/// Writes `text` to `dir/name`; its path.
fn file_in(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// Exit status 2 and a single line naming the field, the value and what is allowed.
fn rejected(args: &[&str], want: &[&str]) {
    let o = mc(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    let line = err.trim_end();
    for w in want {
        assert!(line.contains(w), "{args:?}: {line:?} lacks {w:?}");
    }
    assert_eq!(line.lines().count(), 1, "{args:?}: {line:?}");
}

#[test]
fn bad_input_exits_2_naming_field_value_and_range() {
    let d = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| file_in(d.path(), name, text);
    let out = d.path().join("out");
    let out = out.to_str().unwrap();
    // A seed beyond a TOML integer could not be kept in the folder's scenario.
    rejected(
        &["--seed", "9223372036854775808", "--out", out],
        &["--seed = 9223372036854775808: must be in 0..=9223372036854775807"],
    );
    let malformed = write("malformed.toml", "runs = [1,");
    rejected(
        &["--config", &malformed, "--out", out],
        &["malformed.toml: line 1, column 11:"],
    );
    let unknown = write("unknown.toml", "runs = 3\nrunz = 4\n");
    rejected(
        &["--config", &unknown, "--out", out],
        &["line 2, column 1: unknown field `runz`, expected one of"],
    );
    let range = write(
        "range.toml",
        "runs = 3\n[plant.site]\nlatitude_deg = 123.0\n",
    );
    rejected(
        &["--config", &range, "--out", out],
        &["plant.site.latitude_deg = 123", "90"],
    );
    let pole = write("pole.toml", "runs = 3\n[plant.site]\nlatitude_deg = 85.0\n");
    rejected(
        &["--config", &pole, "--out", out],
        &["site.latitude_deg = 85", "<= 80"],
    );
    rejected(
        &["--runs", "0", "--out", out],
        &["runs = 0", "must be in 1..="],
    );
    rejected(
        &["--preset", "moon", "--out", out],
        &["preset = moon", "paper, navigation_grade"],
    );
    rejected(
        &["--shard", "4/3", "--out", out],
        &["--shard = 4/3", "1 <= K <= N"],
    );
    rejected(&["--threads", "0", "--out", out], &["--threads = 0"]);
    rejected(
        &["--config", "/nonexistent/x.toml", "--out", out],
        &["--config = /nonexistent/x.toml", "cannot read"],
    );
    // An output folder that cannot be created (a file is in the way).
    let file = write("file", "");
    rejected(
        &["--runs", "1", "--out", &format!("{file}/sub")],
        &["--out =", "cannot create"],
    );
    rejected(
        &[
            "--resume",
            "--out",
            d.path().join("empty").to_str().unwrap(),
        ],
        &["holds no campaign"],
    );
}

#[test]
fn command_line_errors_huge_input_and_endless_campaigns_are_one_line() {
    let d = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| file_in(d.path(), name, text);
    let out = d.path().join("out");
    let out = out.to_str().unwrap();
    // Command-line errors in one line too, with clap's tip.
    rejected(
        &["--bogus"],
        &["unexpected argument '--bogus'", "see --help"],
    );
    rejected(&["--runz", "3"], &["tip:", "'--runs'"]);
    rejected(
        &["--runs", "abc"],
        &["invalid value 'abc' for '--runs <N>'"],
    );
    rejected(&["--shard"], &["a value is required for '--shard <K/N>'"]);
    // A 10 MB unknown key is not echoed whole.
    let huge = write("huge.toml", &format!("{} = 1\n", "k".repeat(10 << 20)));
    rejected(&["--config", &huge, "--out", out], &["bytes in all)"]);
    assert!(mc(&["--config", &huge]).stderr.len() < 3000);
    // A campaign that would take months.
    let long = write("long.toml", "duration_s = 1e6\n");
    rejected(
        &["--config", &long, "--runs", "100000", "--out", out],
        &["runs = 100000", "days on this machine", "at most 1e14"],
    );
}

#[test]
fn an_imu_log_becomes_the_noise_case() {
    use gyroalign_noise::{NoiseModel, batch};
    use rand::SeedableRng;
    use std::fmt::Write;
    let d = tempfile::tempdir().unwrap();
    // 30 min at 100 Hz of white noise: ARW 0.01 °/√h on the gyros (logged in deg/s), VRW
    // 0.02 m/s/√h on the accelerometers (logged in g), no time column.
    let (fs, n) = (100.0, 180_000);
    let arw = 0.01f64.to_radians() / 60.0;
    let vrw = 0.02 / 60.0;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
    let cols: Vec<Vec<f64>> = (0..6)
        .map(|c| {
            let m = NoiseModel::white(if c < 3 { arw } else { vrw });
            batch::model(&m, n, fs, batch::Method::Spectral, &mut rng).unwrap()
        })
        .collect();
    let mut text = String::new();
    for i in 0..n {
        let row: Vec<String> = cols
            .iter()
            .enumerate()
            .map(|(c, col)| {
                format!(
                    "{}",
                    if c < 3 {
                        col[i].to_degrees()
                    } else {
                        col[i] / 9.80665
                    }
                )
            })
            .collect();
        let _ = writeln!(text, "{}", row.join(","));
    }
    let log = d.path().join("imu.csv");
    fs::write(&log, text).unwrap();
    let log = log.to_str().unwrap();
    let imu = [
        "--imu-log",
        log,
        "--imu-rate",
        "100",
        "--gyro-unit",
        "deg/s",
        "--accel-unit",
        "g",
        "--runs",
        "2",
    ];
    let o = mc(&[&imu[..], &["--print-preset"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = gyroalign_align::Scenario::from_toml(&String::from_utf8(o.stdout).unwrap()).unwrap();
    assert_eq!(s.noise_cases.len(), 1);
    let c = &s.noise_cases[0];
    assert_eq!(c.name, "imu_log");
    // 30 min of data: the white-noise coefficient is identified to about 1 % per axis.
    assert!(
        (c.gyro.arw_deg_per_sqrt_h / 0.01 - 1.0).abs() < 0.05,
        "{:?}",
        c.gyro
    );
    assert!(
        (c.accel.vrw_m_per_s_per_sqrt_h / 0.02 - 1.0).abs() < 0.05,
        "{:?}",
        c.accel
    );
    // And the campaign runs with it.
    let out = d.path().join("out");
    ok(&[&imu[..], &["--quiet", "--out", out.to_str().unwrap()]].concat());
    assert!(read(&out.join("summary.csv")).starts_with(b"case,algorithm"));
    rejected(
        &[
            "--imu-log",
            log,
            "--gyro-unit",
            "deg/s",
            "--accel-unit",
            "g",
            "--out",
            out.to_str().unwrap(),
        ],
        &["rate_hz = none"],
    );
}
