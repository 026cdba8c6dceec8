//! `montecarlo`: run an alignment Monte Carlo campaign (by default the paper's experiment)
//! and write its tables. `montecarlo --help` explains every option.

use clap::Parser;
use gyroalign_align::clip;
use gyroalign_align::montecarlo::folder;
use gyroalign_align::study::folder::StudyFolder;
use gyroalign_align::{
    AlignError, Campaign, CampaignFolder, LogUnits, NoiseCase, RunRecord, Scenario, Shard, Study,
    identify_log, outputs, preset, summarize,
};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Monte Carlo simulation of the autonomous initial alignment of a gimbaled inertial platform
///
/// With no arguments it runs the paper's experiment (noise cases none, white, pink, red,
/// blue, violet; the paper's two algorithms and our three), prints tables shaped like the
/// paper's Tables 2–5 with the paper's values beside ours, and writes summary.json,
/// summary.csv and runs.csv into the output folder.
#[derive(Parser, Debug)]
#[command(name = "montecarlo", version, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// Scenario file (TOML; unknown keys are errors). Default: the preset.
    #[arg(long, value_name = "FILE", conflicts_with = "preset")]
    config: Option<PathBuf>,
    /// Built-in scenario: paper (the default), navigation_grade, or paper_matched (the paper
    /// at the noise levels that reproduce its Table 3 heading scatter; docs/paper_matched.md).
    #[arg(long, value_name = "NAME")]
    preset: Option<String>,
    /// Print the scenario (preset or config, with --runs/--seed applied) as TOML and exit;
    /// edit it and pass it back with --config.
    #[arg(long)]
    print_preset: bool,
    #[command(flatten)]
    run: RunArgs,
    /// Output folder (default: montecarlo-out/NAME-seedSEED-runsRUNS, NAME the scenario's,
    /// with -LOG for an --imu-log). Rerunning the same campaign there prints its tables
    /// again (finishing it first if it was interrupted); another campaign needs --force.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Run only shard K of N (contiguous ranges of the job list); merge the shards'
    /// folders afterwards with --merge to get exactly the unsharded result.
    #[arg(long, value_name = "K/N", conflicts_with = "merge")]
    shard: Option<String>,
    /// Merge finished shards into --out (summary identical to an unsharded campaign): their
    /// folders, or journal files (e.g. pyalign.run_shard's bytes saved to a file).
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with_all = ["config", "preset", "resume"])]
    merge: Vec<PathBuf>,
    /// Finish the interrupted campaign in --out (default: the folder the same --config,
    /// --preset, --runs, --seed and --imu-log would use), keeping every run already done.
    /// A plain rerun of the same campaign does the same.
    #[arg(long, conflicts_with_all = ["force", "print_preset"])]
    resume: bool,
    /// Replace the campaign the output folder holds (its scenario, journal and results) by
    /// this one. Without it a folder of another campaign is refused.
    #[arg(long, conflicts_with = "merge")]
    force: bool,
    /// Static log of your own IMU (CSV: t, gx, gy, gz, ax, ay, az, or the six sensor
    /// columns with --imu-rate): its noise is identified (Allan deviation, five-term IEEE
    /// fit) and replaces the scenario's noise cases by one case, "imu_log".
    #[arg(long, value_name = "FILE", conflicts_with = "merge")]
    imu_log: Option<PathBuf>,
    /// Unit of the --imu-log time column: s, ms, us or ns (the rate it gives must be
    /// 0.1 Hz..100 kHz).
    #[arg(long, value_name = "UNIT", default_value = "s", requires = "imu_log")]
    time_unit: String,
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
}

/// The options of a campaign and a study alike.
#[derive(clap::Args, Debug)]
struct RunArgs {
    /// Runs per noise case and algorithm (a study: at every point; overrides the
    /// scenario's `runs`).
    #[arg(long, value_name = "N")]
    runs: Option<usize>,
    /// Seed (a study: of every point; overrides the scenario's `seed`).
    #[arg(long, value_name = "S")]
    seed: Option<u64>,
    /// Worker threads (default: every core). Results do not depend on it.
    #[arg(long, value_name = "T")]
    threads: Option<usize>,
    /// Jobs (runs of one algorithm) per database commit, rounded up to whole runs of all the
    /// algorithms, which run together: a kill loses at most that much work (default 256).
    #[arg(long, value_name = "N", default_value_t = 256)]
    chunk: usize,
    /// No progress bar and no tables on the terminal.
    #[arg(long)]
    quiet: bool,
}

impl RunArgs {
    /// `s` with the `--runs` and `--seed` given.
    fn apply(&self, s: &mut Scenario) {
        if let Some(r) = self.runs {
            s.runs = r;
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
    }

    /// Whether `e` is about a value given by `--runs` or `--seed` (the flag's, not the
    /// file's).
    fn is_flags(&self, e: &AlignError) -> bool {
        matches!(e, AlignError::InvalidParameter { field, .. }
            if (field == "runs" && self.runs.is_some()) || (field == "seed" && self.seed.is_some()))
    }
}

#[derive(clap::Subcommand, Debug)]
enum Command {
    /// Run a study: a sweep over parameters, the solve for the value that just meets a
    /// requirement, or an error budget (a scenario file with a [study] table; the README's
    /// "Studies"). Writes study.json, study.csv and a campaign folder per point.
    Study(StudyArgs),
    /// Print the completion script of SHELL (bash, zsh, fish, elvish or powershell), e.g.
    /// `montecarlo completions bash > ~/.local/share/bash-completion/completions/montecarlo`.
    Completions {
        /// The shell.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff), e.g. `montecarlo man > ~/.local/share/man/man1/montecarlo.1`;
    /// with --dir, write it and one page per subcommand into DIR instead.
    Man {
        /// Folder for montecarlo.1 and montecarlo-SUBCOMMAND.1 (created if missing).
        #[arg(long, value_name = "DIR")]
        dir: Option<PathBuf>,
    },
}

#[derive(clap::Args, Debug)]
struct StudyArgs {
    /// Study file (TOML: a scenario, `extends` as usual, and one [study] table).
    #[arg(
        value_name = "FILE",
        required_unless_present = "merge",
        conflicts_with = "merge"
    )]
    file: Option<PathBuf>,
    #[command(flatten)]
    run: RunArgs,
    /// Output folder (default: montecarlo-out/study-NAME-KIND-seedSEED-runsRUNS). Rerunning the
    /// same study there goes on where it stopped; another study needs --force.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Run only shard K of N of every point (a sweep or a budget); merge the shards'
    /// folders afterwards with --merge.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Merge the folders of a study's finished shards into --out and finish the study.
    #[arg(long, value_name = "DIR", num_args = 1..)]
    merge: Vec<PathBuf>,
    /// Replace the study the output folder holds by this one.
    #[arg(long, conflicts_with = "merge")]
    force: bool,
}

/// A failure with its exit status: 2 for bad input, 1 for a failure while running.
struct Fail(u8, String);

fn bad(msg: impl Into<String>) -> Fail {
    Fail(2, msg.into())
}

impl From<AlignError> for Fail {
    fn from(e: AlignError) -> Self {
        let code = match e {
            AlignError::Io { .. } => 1,
            _ => 2,
        };
        Fail(code, e.to_string())
    }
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

/// The default output folder of a campaign: what tells the README's commands apart.
fn default_out(s: &Scenario, imu_log: Option<&Path>) -> PathBuf {
    let log = imu_log
        .and_then(|p| p.file_stem())
        .map_or(String::new(), |n| format!("-{}", n.to_string_lossy()));
    PathBuf::from("montecarlo-out").join(format!("{}-seed{}-runs{}{log}", s.name, s.seed, s.runs))
}

/// Set by Ctrl-C: the campaign stops at its next commit (the runs under way finish and are
/// committed).
static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// The first Ctrl-C stops at the next commit; a second one at once.
fn on_ctrl_c() {
    use std::sync::atomic::Ordering;
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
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

/// Replaces the scenario's noise cases by the one identified from `--imu-log`, read as a
/// stream; unless `--quiet`, prints each triad's coefficients with their σ and one line
/// per term dropped (within 2σ of zero).
fn apply_imu_log(cli: &Cli, path: &Path, s: &mut Scenario) -> Result<(), Fail> {
    let file = std::fs::File::open(path)
        .map_err(|e| bad(format!("--imu-log = {}: cannot open: {e}", path.display())))?;
    let flag = |e: AlignError| bad(format!("--{}", e.to_string().replacen('_', "-", 1)));
    let units = LogUnits {
        rate_hz: cli.imu_rate,
        time: cli.time_unit.parse().map_err(flag)?,
        gyro: cli.gyro_unit.parse().map_err(flag)?,
        accel: cli.accel_unit.parse().map_err(flag)?,
    };
    let id = identify_log(std::io::BufReader::new(file), &units)
        .map_err(|e| bad(format!("{}: {e}", path.display())))?;
    if !cli.run.quiet {
        eprintln!(
            "montecarlo: {}: {} samples at {} Hz identified (± 1σ):",
            path.display(),
            id.samples,
            id.rate_hz
        );
        for t in [&id.gyro_fit, &id.accel_fit] {
            let terms: Vec<String> = t.coefficients.iter().map(ToString::to_string).collect();
            eprintln!("  {:<5} {}", t.triad, terms.join(", "));
        }
        for t in [&id.gyro_fit, &id.accel_fit] {
            for c in t.dropped() {
                eprintln!("montecarlo: dropped {} {c} (within 2σ of zero)", t.triad);
            }
        }
    }
    s.noise_cases = vec![NoiseCase {
        name: "imu_log".into(),
        gyro: id.gyro,
        accel: id.accel,
    }];
    Ok(())
}

/// The campaign asked for: a file or a preset, an IMU log's noise, `--runs` and `--seed`.
fn resolve_campaign(cli: &Cli) -> Result<Campaign, Fail> {
    let mut s = match &cli.config {
        Some(p) => load_scenario(p)?,
        None => {
            preset(cli.preset.as_deref().unwrap_or("paper")).map_err(|e| bad(format!("--{e}")))?
        }
    };
    if let Some(p) = &cli.imu_log {
        apply_imu_log(cli, p, &mut s)?;
    }
    cli.run.apply(&mut s);
    Campaign::new(s).map_err(|e| {
        bad(if cli.run.is_flags(&e) {
            format!("--{e}")
        } else {
            e.to_string()
        })
    })
}

/// Runs what is left of the folder's campaign, with a progress bar and a rate at the end;
/// on Ctrl-C, `resume` is the command that finishes it.
fn run(folder: &mut CampaignFolder, chunk: usize, quiet: bool, resume: &str) -> Result<(), Fail> {
    let c = folder.campaign();
    let s = c.scenario();
    let todo = folder.todo();
    if !quiet {
        if folder.dropped() > 0 {
            eprintln!(
                "montecarlo: {} run records failed their checksum or were not of this campaign; their runs are done again",
                folder.dropped()
            );
        }
        eprintln!(
            "montecarlo: scenario {} seed {}: {} noise cases × {} algorithms × {} runs of {} s{}; {todo} runs to do, writing to {}",
            s.name,
            s.seed,
            s.case_names().len(),
            s.algorithms.len(),
            s.runs,
            s.duration_s,
            folder
                .shard()
                .map_or(String::new(), |k| format!(" (shard {k})")),
            folder.dir().display()
        );
    }
    let steps = todo as f64 * c.steps() as f64;
    let pb = progress_bar(todo, quiet);
    let start = std::time::Instant::now();
    let interrupted = || INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst);
    match folder.run(chunk, &|n| pb.inc(n), &interrupted) {
        Err(AlignError::Interrupted { kept, total }) => {
            pb.abandon();
            let dir = folder.dir().display();
            return Err(Fail(
                130,
                format!("interrupted: {kept} of {total} runs are kept in {dir}; {resume}"),
            ));
        }
        other => other?,
    }
    pb.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    if !quiet && todo > 0 {
        eprintln!(
            "montecarlo: {todo} runs in {secs:.1} s ({:.3e} run-steps/s on {} threads)",
            steps / secs.max(1e-9),
            rayon::current_num_threads()
        );
    }
    Ok(())
}

/// Writes the folder's result files and prints the tables (a shard: its runs and traces,
/// and how to merge).
fn finish(folder: &CampaignFolder, quiet: bool) -> Result<(), Fail> {
    let (c, recs) = (folder.campaign(), folder.records());
    let whole = folder.shard().is_none();
    folder.finish(&outputs(c, recs, whole))?;
    if quiet {
        return Ok(());
    }
    match folder.shard() {
        Some(k) => println!(
            "shard {k} done ({} runs) in {}; merge all shards with --merge",
            recs.len(),
            folder.dir().display()
        ),
        None => {
            println!("{}", summarize(c, recs).paper_tables(c.scenario()));
            println!("\nresults in {}", folder.dir().display());
        }
    }
    Ok(())
}

/// `--merge`: the shards into one complete folder.
fn merge(cli: &Cli) -> Result<(), Fail> {
    let (campaign, records) = folder::merge_parts(&cli.merge).map_err(|e| {
        let Fail(code, m) = Fail::from(e);
        Fail(code.max(2), format!("--merge: {m}"))
    })?;
    let out = cli
        .out
        .clone()
        .unwrap_or_else(|| default_out(campaign.scenario(), None));
    prepare_out(&out)?;
    finish(
        &CampaignFolder::merged(&out, campaign, records)?,
        cli.run.quiet,
    )
}

/// The folder to run: the one `--resume` names, or the campaign asked for started in its
/// folder (or resumed there, or replacing what is there with `--force`).
fn open_folder(cli: &Cli) -> Result<CampaignFolder, Fail> {
    if let (true, Some(out)) = (cli.resume, &cli.out) {
        return Ok(CampaignFolder::resume(out)?);
    }
    let shard: Option<Shard> = cli
        .shard
        .as_deref()
        .map(|s| s.parse().map_err(|e| bad(format!("--{e}"))))
        .transpose()?;
    let campaign = resolve_campaign(cli)?;
    let out = cli
        .out
        .clone()
        .unwrap_or_else(|| default_out(campaign.scenario(), cli.imu_log.as_deref()));
    if cli.resume {
        return Ok(CampaignFolder::resume(&out)?);
    }
    prepare_out(&out)?;
    if cli.force {
        return Ok(CampaignFolder::replace(&out, campaign, shard)?);
    }
    CampaignFolder::start_or_resume(&out, campaign, shard).map_err(|e| match e {
        AlignError::Folder(m) => bad(format!(
            "--out = {m}: choose another --out, or --force to replace it"
        )),
        other => other.into(),
    })
}

/// The study asked for, in its folder: the file's study (with `--runs`, `--seed`) started or
/// resumed in `--out`, or the `--merge`d shards.
fn open_study(args: &StudyArgs) -> Result<StudyFolder, Fail> {
    let folder_error = |e: AlignError| match e {
        AlignError::Folder(m) => bad(format!(
            "--out = {m}: choose another --out, or --force to replace it"
        )),
        AlignError::InvalidParameter { ref field, .. } if field == "shard" => bad(format!("--{e}")),
        other => other.into(),
    };
    let Some(path) = &args.file else {
        let out = args
            .out
            .clone()
            .ok_or_else(|| bad("--merge needs --out DIR: the folder of the merged study"))?;
        prepare_out(&out)?;
        return StudyFolder::merge(&out, &args.merge).map_err(|e| {
            let Fail(code, m) = Fail::from(e);
            Fail(code.max(2), format!("--merge: {m}"))
        });
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| bad(format!("FILE = {}: cannot read: {e}", path.display())))?;
    let named = |e: AlignError| bad(format!("{}: {e}", path.display()));
    let (mut base, table) = Study::parse(&text).map_err(named)?;
    args.run.apply(&mut base);
    let study = Study::new(base, table).map_err(|e| {
        if args.run.is_flags(&e) {
            bad(format!("--{e}"))
        } else {
            named(e)
        }
    })?;
    let shard: Option<Shard> = (args.shard.as_deref())
        .map(|s| s.parse().map_err(|e| bad(format!("--{e}"))))
        .transpose()?;
    let b = study.base();
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from("montecarlo-out").join(format!(
            "study-{}-{}-seed{}-runs{}",
            b.name,
            study.kind(),
            b.seed,
            b.runs
        ))
    });
    prepare_out(&out)?;
    StudyFolder::open(&out, study, shard, args.force).map_err(folder_error)
}

/// `montecarlo study`: each point's campaign in its folder, then the study's files and
/// tables (a shard: its points' shards, and how to merge).
fn study(args: &StudyArgs) -> Result<(), Fail> {
    setup(args.run.chunk, args.run.threads)?;
    on_ctrl_c();
    let folder = open_study(args)?;
    let dir = folder.dir().display().to_string();
    let resume = match &args.file {
        Some(f) => format!(
            "finish the study with: {} study {} --out {dir}",
            program(),
            f.display()
        ),
        None => "run the same --merge again to finish it".to_string(),
    };
    // A point's failure as the CLI reports it (the study only learns that it stopped).
    let mut failure: Option<Fail> = None;
    let mut point = |i: usize, name: &str, c: &Campaign| -> Result<Vec<RunRecord>, AlignError> {
        let mut f = folder.point(i, c)?;
        if !args.run.quiet && f.todo() > 0 {
            eprintln!("montecarlo: study point {i}: {name}");
        }
        if let Err(fail) = run(&mut f, args.run.chunk, args.run.quiet, &resume) {
            failure = Some(fail);
            return Err(AlignError::Folder(String::new()));
        }
        f.finish(&outputs(c, f.records(), f.shard().is_none()))?;
        Ok(f.records().to_vec())
    };
    if let Some(k) = folder.shard() {
        let campaigns = folder.study().campaigns()?.unwrap_or_default();
        let n = campaigns.len();
        // Each point's campaign dropped once it has run (with what its filters keep).
        for (i, (name, c)) in campaigns.into_iter().enumerate() {
            if let Err(e) = point(i, &name, &c) {
                return Err(failure.take().unwrap_or_else(|| e.into()));
            }
        }
        if !args.run.quiet {
            println!(
                "study shard {k} done ({n} points) in {dir}; merge all shards with: {} study --merge DIR... --out DIR",
                program()
            );
        }
        return Ok(());
    }
    let result = folder.study().run(&mut point);
    let result = match (result, failure) {
        (_, Some(fail)) => return Err(fail),
        (r, None) => r?,
    };
    folder.finish(&result)?;
    if !args.run.quiet {
        println!("{}", result.tables());
        println!("results in {dir}");
    }
    Ok(())
}

/// The program's name as it was called.
fn program() -> String {
    std::env::args()
        .next()
        .unwrap_or_else(|| "montecarlo".into())
}

/// `--chunk` and `--threads` checked; the global pool sized.
fn setup(chunk: usize, threads: Option<usize>) -> Result<(), Fail> {
    if chunk == 0 {
        return Err(bad("--chunk = 0: must be >= 1"));
    }
    if let Some(t) = threads {
        // More threads than this only add overhead (and a huge count never starts).
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let max = 64 * cores;
        if t == 0 || t > max {
            return Err(bad(format!(
                "--threads = {t}: must be in 1..={max} (64 per core of this machine's {cores})"
            )));
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| Fail(1, format!("cannot start {t} threads: {e}")))?;
    }
    Ok(())
}

/// `montecarlo completions SHELL`, generated from the same clap definition as `--help`.
fn completions(shell: clap_complete::Shell) -> Result<(), Fail> {
    let mut cmd = <Cli as clap::CommandFactory>::command();
    clap_complete::generate(shell, &mut cmd, "montecarlo", &mut std::io::stdout());
    Ok(())
}

/// `montecarlo man [--dir DIR]`: the manual page(s), from the clap definition too.
fn man(dir: Option<&Path>) -> Result<(), Fail> {
    let cmd = <Cli as clap::CommandFactory>::command();
    let written = match dir {
        None => clap_mangen::Man::new(cmd).render(&mut std::io::stdout()),
        Some(dir) => std::fs::create_dir_all(dir).and_then(|()| clap_mangen::generate_to(cmd, dir)),
    };
    written.map_err(|e| match dir {
        None => Fail(1, format!("cannot write the manual page: {e}")),
        Some(d) => Fail(
            2,
            format!("--dir {}: cannot write the manual pages: {e}", d.display()),
        ),
    })
}

fn main_inner(cli: Cli) -> Result<(), Fail> {
    match &cli.command {
        Some(Command::Study(args)) => return study(args),
        Some(Command::Completions { shell }) => return completions(*shell),
        Some(Command::Man { dir }) => return man(dir.as_deref()),
        None => {}
    }
    setup(cli.run.chunk, cli.run.threads)?;
    if !cli.merge.is_empty() {
        return merge(&cli);
    }
    if cli.print_preset {
        print!("{}", resolve_campaign(&cli)?.scenario().to_toml());
        return Ok(());
    }
    on_ctrl_c();
    let mut folder = open_folder(&cli)?;
    let exe = program();
    let resume = format!(
        "finish the campaign with: {exe} --resume --out {}",
        folder.dir().display()
    );
    run(&mut folder, cli.run.chunk, cli.run.quiet, &resume)?;
    finish(&folder, cli.run.quiet)
}

/// A command-line error in one line: clap's message and tip, without its usage block.
fn one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let parts: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more"))
        .collect();
    let msg = parts.join("; ");
    format!(
        "{} (see --help)",
        msg.strip_prefix("error: ").unwrap_or(&msg)
    )
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            let _ = e.print(); // --help, --version
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("montecarlo: error: {}", clip(&one_line(&e), 2000));
            return ExitCode::from(2);
        }
    };
    match main_inner(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Fail(code, msg)) => {
            eprintln!("montecarlo: error: {}", clip(&msg, 2000));
            ExitCode::from(code)
        }
    }
}
