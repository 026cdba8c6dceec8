//! `montecarlo`: run an alignment Monte Carlo campaign (by default the paper's experiment)
//! and write its tables. `montecarlo --help` explains every option.

use clap::Parser;
use gyroalign_align::{Campaign, RunRecord, shard_range};
use gyroalign_align::identify_log;
use gyroalign_align::montecarlo::folder::{append_journal, read_journal, write_atomic, write_traces};
use gyroalign_align::montecarlo::scenario::{self, NoiseCase, Scenario};
use gyroalign_align::{runs_csv, summarize};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Monte Carlo simulation of the autonomous initial alignment of a gimbaled inertial
/// platform. With no arguments it runs the paper's experiment (noise cases none, white,
/// pink, red, blue, violet; the paper's two algorithms and our two), prints tables shaped
/// like the paper's Tables 2–5 with the paper's values beside ours, and writes
/// summary.json, summary.csv and runs.csv into the output folder.
#[derive(Parser, Debug)]
#[command(name = "montecarlo", version)]
struct Cli {
    /// Scenario file (TOML; unknown keys are errors). Default: the preset.
    #[arg(long, value_name = "FILE", conflicts_with = "preset")]
    config: Option<PathBuf>,
    /// Built-in scenario: paper (the default) or navigation_grade.
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// Print the scenario (preset or config, with --runs/--seed applied) as TOML and exit;
    /// edit it and pass it back with --config.
    #[arg(long)]
    print_preset: bool,
    /// Runs per noise case and algorithm (overrides the scenario's `runs`).
    #[arg(long, value_name = "N")]
    runs: Option<usize>,
    /// Campaign seed (overrides the scenario's `seed`).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Worker threads (default: every core). Results do not depend on it.
    #[arg(long, value_name = "T")]
    threads: Option<usize>,
    /// Output folder (default: montecarlo-out/NAME-seedSEED, NAME the scenario's).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Run only shard K of N (contiguous ranges of the job list); merge the shards'
    /// folders afterwards with --merge to get exactly the unsharded result.
    #[arg(long, value_name = "K/N", conflicts_with = "merge")]
    shard: Option<String>,
    /// Merge the folders of finished shards into --out (summary identical to an unsharded
    /// campaign).
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with_all = ["config", "preset", "resume"])]
    merge: Vec<PathBuf>,
    /// Finish the interrupted campaign in --out, keeping every run already done.
    #[arg(long, requires = "out", conflicts_with_all = ["config", "preset", "runs", "seed", "shard"])]
    resume: bool,
    /// Static log of your own IMU (CSV: t, gx, gy, gz, ax, ay, az, or the six sensor
    /// columns with --imu-rate): its noise is identified (Allan deviation, five-term IEEE
    /// fit) and replaces the scenario's noise cases by one case, "imu_log".
    #[arg(long, value_name = "FILE", conflicts_with_all = ["resume", "merge"])]
    imu_log: Option<PathBuf>,
    /// Sample rate of an --imu-log without a time column, Hz.
    #[arg(long, value_name = "HZ", requires = "imu_log")]
    imu_rate: Option<f64>,
    /// Unit of the --imu-log gyro columns: rad/s, deg/s or deg/h.
    #[arg(
        long,
        value_name = "UNIT",
        default_value = "rad/s",
        requires = "imu_log"
    )]
    gyro_unit: String,
    /// Unit of the --imu-log accelerometer columns: m/s2 or g.
    #[arg(
        long,
        value_name = "UNIT",
        default_value = "m/s2",
        requires = "imu_log"
    )]
    accel_unit: String,
    /// Jobs (runs of one algorithm) per journal flush, rounded up to whole runs of all the
    /// algorithms, which run together: a kill loses at most that much work (default 256).
    #[arg(long, value_name = "N", default_value_t = 256)]
    chunk: usize,
    /// No progress bar and no tables on the terminal.
    #[arg(long)]
    quiet: bool,
}

/// A failure with its exit status: 2 for bad input, 1 for a failure while running.
struct Fail(u8, String);

fn bad(msg: impl Into<String>) -> Fail {
    Fail(2, msg.into())
}

fn io_fail(what: &str, path: &Path, e: std::io::Error) -> Fail {
    Fail(1, format!("{what} {}: {e}", path.display()))
}

fn parse_shard(s: &str) -> Result<(u64, u64), Fail> {
    let err = || {
        bad(format!(
            "--shard = {s}: must be K/N with 1 <= K <= N, e.g. 2/3"
        ))
    };
    let (k, n) = s.split_once('/').ok_or_else(err)?;
    let (k, n): (u64, u64) = (
        k.trim().parse().map_err(|_| err())?,
        n.trim().parse().map_err(|_| err())?,
    );
    if k == 0 || n == 0 || k > n {
        return Err(err());
    }
    Ok((k, n))
}

fn load_scenario(path: &Path) -> Result<Scenario, Fail> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("--config = {}: cannot read: {e}", path.display())))?;
    Scenario::from_toml(&text).map_err(|e| bad(format!("{}: {e}", path.display())))
}

/// Prepares `dir` for output: creates it and checks it is writable.
fn prepare_out(dir: &Path) -> Result<(), Fail> {
    std::fs::create_dir_all(dir).map_err(|e| {
        bad(format!(
            "--out = {}: cannot create the folder: {e}",
            dir.display()
        ))
    })?;
    let probe = dir.join(".montecarlo-write-test");
    std::fs::write(&probe, b"")
        .and_then(|_| std::fs::remove_file(&probe))
        .map_err(|e| {
            bad(format!(
                "--out = {}: folder is not writable: {e}",
                dir.display()
            ))
        })
}

fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    let target = if !quiet && std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let pb = ProgressBar::with_draw_target(Some(total), target);
    pb.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs, ETA {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    pb
}

/// Writes the result files of a complete set of records and prints the tables.
fn finish(dir: &Path, s: &Scenario, recs: &[RunRecord], quiet: bool) -> Result<(), Fail> {
    let sum = summarize(s, recs);
    for (name, text) in [
        ("runs.csv", runs_csv(s, recs)),
        ("summary.csv", sum.to_csv()),
        ("summary.json", sum.to_json()),
    ] {
        let p = dir.join(name);
        write_atomic(&p, &text).map_err(|e| io_fail("cannot write", &p, e))?;
    }
    if !quiet {
        println!("{}", sum.paper_tables());
        println!("\nresults in {}", dir.display());
    }
    Ok(())
}

fn main_inner(cli: Cli) -> Result<(), Fail> {
    if cli.chunk == 0 {
        return Err(bad("--chunk = 0: must be >= 1"));
    }
    if let Some(t) = cli.threads {
        if t == 0 {
            return Err(bad("--threads = 0: must be >= 1"));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| Fail(1, format!("cannot start {t} threads: {e}")))?;
    }
    // The scenario: from the folder to resume, the shards to merge, a file, or a preset.
    let mut s = if cli.resume {
        let dir = cli.out.as_ref().expect("clap: --resume requires --out");
        let p = dir.join("scenario.toml");
        if !p.exists() {
            return Err(bad(format!(
                "--resume: {} holds no campaign (no scenario.toml)",
                dir.display()
            )));
        }
        load_scenario(&p)?
    } else if let Some(first) = cli.merge.first() {
        load_scenario(&first.join("scenario.toml"))?
    } else if let Some(p) = &cli.config {
        load_scenario(p)?
    } else {
        scenario::preset(cli.preset.as_deref().unwrap_or("paper"))
            .map_err(|e| bad(format!("--{e}")))?
    };
    if let Some(p) = &cli.imu_log {
        let text = std::fs::read_to_string(p)
            .map_err(|e| bad(format!("--imu-log = {}: cannot read: {e}", p.display())))?;
        let gyro = cli.gyro_unit.parse().map_err(|e| bad(format!("--{e}")))?;
        let accel = cli.accel_unit.parse().map_err(|e| bad(format!("--{e}")))?;
        let id = identify_log(&text, cli.imu_rate, gyro, accel)
            .map_err(|e| bad(format!("{}: {e}", p.display())))?;
        if !cli.quiet {
            eprintln!(
                "montecarlo: {}: {} samples at {} Hz identified:",
                p.display(),
                id.samples,
                id.rate_hz
            );
            eprintln!(
                "  gyro  N {:.3e} °/√h  B {:.3e} °/h  K {:.3e} °/h/√h   accel  N {:.3e} m/s/√h  B {:.3e} µg  K {:.3e} µg/√h",
                id.gyro.arw_deg_per_sqrt_h,
                id.gyro.bias_instability_deg_per_h,
                id.gyro.rrw_deg_per_h_per_sqrt_h,
                id.accel.vrw_m_per_s_per_sqrt_h,
                id.accel.bias_instability_ug,
                id.accel.accel_random_walk_ug_per_sqrt_h
            );
        }
        s.noise_cases = vec![NoiseCase {
            name: "imu_log".into(),
            gyro: id.gyro,
            accel: id.accel,
        }];
    }
    if let Some(r) = cli.runs {
        s.runs = r;
    }
    if let Some(seed) = cli.seed {
        s.seed = seed;
    }
    s.validate().map_err(|e| {
        bad(if cli.runs == Some(0) {
            format!("--{e}")
        } else {
            e.to_string()
        })
    })?;
    if cli.print_preset {
        print!("{}", s.to_toml());
        return Ok(());
    }
    let out = cli.out.clone().unwrap_or_else(|| {
        PathBuf::from("montecarlo-out").join(format!("{}-seed{}", s.name, s.seed))
    });
    let campaign = Campaign::new(s.clone()).map_err(|e| bad(e.to_string()))?;
    let jobs = campaign.jobs();

    if !cli.merge.is_empty() {
        prepare_out(&out)?;
        let mut all: Vec<RunRecord> = Vec::new();
        for d in &cli.merge {
            let other = load_scenario(&d.join("scenario.toml"))?;
            if other != s {
                return Err(bad(format!(
                    "--merge: {} holds a different scenario",
                    d.display()
                )));
            }
            all.extend(read_journal(d).map_err(|e| io_fail("cannot read the journal of", d, e))?);
        }
        all.sort_by_key(|r| r.job);
        all.dedup_by_key(|r| r.job);
        if all.len() as u64 != jobs || all.iter().enumerate().any(|(i, r)| r.job != i as u64) {
            return Err(bad(format!(
                "--merge: the shards hold {} of the campaign's {jobs} runs; run the missing shards (or --resume them) first",
                all.len()
            )));
        }
        write_atomic(&out.join("scenario.toml"), &s.to_toml())
            .map_err(|e| io_fail("cannot write", &out, e))?;
        return finish(&out, &s, &all, cli.quiet);
    }

    prepare_out(&out)?;
    let shard = cli.shard.as_deref().map(parse_shard).transpose()?;
    let shard_file = out.join("shard.toml");
    let shard = if cli.resume && shard_file.exists() {
        let text = std::fs::read_to_string(&shard_file)
            .map_err(|e| io_fail("cannot read", &shard_file, e))?;
        let t: toml::Table = text
            .parse()
            .map_err(|e| bad(format!("{}: {e}", shard_file.display())))?;
        let get = |k: &str| t.get(k).and_then(|v| v.as_integer()).map(|v| v as u64);
        Some((get("k").unwrap_or(1), get("n").unwrap_or(1)))
    } else {
        shard
    };
    let journal = read_journal(&out).map_err(|e| io_fail("cannot read the journal of", &out, e))?;
    if !cli.resume && !journal.is_empty() {
        return Err(bad(format!(
            "--out = {}: holds a campaign already ({} runs done); use --resume to finish it or choose another --out",
            out.display(),
            journal.len()
        )));
    }
    if !cli.resume {
        write_atomic(&out.join("scenario.toml"), &s.to_toml())
            .map_err(|e| io_fail("cannot write", &out, e))?;
        match shard {
            Some((k, n)) => write_atomic(&shard_file, &format!("k = {k}\nn = {n}\n")),
            None => std::fs::remove_file(&shard_file).or(Ok(())),
        }
        .map_err(|e| io_fail("cannot write", &shard_file, e))?;
    }
    let range = shard.map_or(0..jobs, |(k, n)| shard_range(jobs, k, n));
    let done: Vec<u64> = journal.iter().map(|r| r.job).collect();
    let todo = range
        .clone()
        .filter(|g| done.binary_search(g).is_err())
        .count() as u64;
    if !cli.quiet {
        eprintln!(
            "montecarlo: scenario {} seed {}: {} noise cases × {} algorithms × {} runs of {} s{}; {todo} runs to do, writing to {}",
            s.name,
            s.seed,
            s.case_names().len(),
            s.algorithms.len(),
            s.runs,
            s.duration_s,
            shard.map_or(String::new(), |(k, n)| format!(" (shard {k}/{n})")),
            out.display()
        );
    }
    let pb = progress_bar(todo, cli.quiet);
    let start = Instant::now();
    let mut sink = |recs: Vec<RunRecord>| -> std::io::Result<()> {
        append_journal(&out, &recs)?;
        write_traces(&out, &s, &recs)
    };
    campaign
        .run_range(range.clone(), &done, cli.chunk, &|n| pb.inc(n), &mut sink)
        .map_err(|e| io_fail("cannot write the journal in", &out, e))?;
    pb.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let recs: Vec<RunRecord> = read_journal(&out)
        .map_err(|e| io_fail("cannot read the journal of", &out, e))?
        .into_iter()
        .filter(|r| range.contains(&r.job))
        .collect();
    if !cli.quiet {
        let steps = todo as f64 * s.steps() as f64;
        eprintln!(
            "montecarlo: {todo} runs in {secs:.1} s ({:.3e} run-steps/s on {} threads)",
            steps / secs.max(1e-9),
            rayon::current_num_threads()
        );
    }
    if let Some((k, n)) = shard {
        let p = out.join("runs.csv");
        write_atomic(&p, &runs_csv(&s, &recs)).map_err(|e| io_fail("cannot write", &p, e))?;
        if !cli.quiet {
            println!(
                "shard {k}/{n} done ({} runs) in {}; merge all shards with --merge",
                recs.len(),
                out.display()
            );
        }
        return Ok(());
    }
    finish(&out, &s, &recs, cli.quiet)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match main_inner(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Fail(code, msg)) => {
            eprintln!("montecarlo: error: {msg}");
            ExitCode::from(code)
        }
    }
}
