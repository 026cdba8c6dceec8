//! The Monte Carlo engine: jobs, their random streams, parallel execution.
//!
//! A campaign of `C` noise cases × `R` runs × `A` algorithms is the list of jobs
//! `g = (c·R + r)·A + a` (case outer, then run, then algorithm). Job `g` draws everything
//! — the plant's per-run errors, every noise sample — from one RNG stream keyed by
//! `(seed, c, r)`: a ChaCha8 generator seeded from the campaign seed, on stream
//! `c·2³² + r`, seeds the Xoshiro256++ that the simulation loop draws from (ChaCha for
//! independent, portable streams; Xoshiro for speed). The algorithms of one case and run
//! therefore see the *same* sensors and noise (common random numbers: their differences
//! are not drowned by run-to-run scatter), and a job's result depends on nothing but its
//! index — not on the thread that runs it, the thread count, or the shard — and run `r`
//! is the same whatever the number of runs, so a longer campaign extends a shorter one.
//!
//! The jobs of one case and run that are run together (adjacent in the job order, so any
//! range of jobs holds whole runs but at its ends) are stepped side by side with their
//! noise drawn once ([`super::run::run_together`]): bit for bit what each gives alone,
//! for a fraction of the noise generation. A case whose plant has no random source at all
//! ([`Plant::is_random`]: no noise, no per-run sigma — the paper's `none` case) has one
//! run, whatever its RNG stream: it is computed once and its records stand for every run
//! of the case (bit for bit what each would give). Results are collected in job order and every
//! reduction (the [`crate::report::summary`]) is sequential over that order, so campaigns are
//! bit-for-bit reproducible.

use super::job::{Job, JobOrder};
use super::record::RunRecord;
use super::run::{LaneMember, Member, RunOutcome, run_lockstep, run_together, run_until};
use super::scenario::Scenario;
use super::trace::Trace;
use crate::{Algorithm, AlignError, BoxedAlgorithm, Datasheet};
use crate::{Result, Site};
use gyroalign_platform::{LANES, Plant, ValidPlantConfig};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{OnceLock, mpsc};

/// The memory a campaign's records need \[bytes\]: every job's record (the front ends keep
/// them all to summarise) and the traced runs' samples.
pub fn memory_estimate(s: &Scenario) -> f64 {
    let cases = s.case_names().len() as f64;
    let algs = s.algorithms.len() as f64;
    let jobs = cases * algs * s.runs as f64;
    let samples = (s.duration_s / s.plant.dt_s) / TRACE_EVERY as f64 + 1.0;
    let traced = cases * algs * s.trace_runs as f64;
    jobs * std::mem::size_of::<RunRecord>() as f64
        + traced * samples * (super::trace::TRACE_WIDTH * 8) as f64
}

/// Memory this machine has available \[bytes\] (Linux's `MemAvailable`; `None` elsewhere).
pub fn available_memory() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Refuses a campaign whose records would not fit in the memory available, before it
/// allocates anything.
fn check_memory(s: &Scenario) -> Result<()> {
    let need = memory_estimate(s);
    match available_memory() {
        Some(have) if need > have => Err(AlignError::invalid(
            "runs",
            s.runs,
            format!(
                "the campaign's records need about {:.1} GB in memory (cases × algorithms × runs records, and the traces), more than the {:.1} GB this machine has available: fewer runs, cases or trace_runs",
                need / 1e9,
                have / 1e9
            ),
        )),
        _ => Ok(()),
    }
}

/// Record a trajectory sample every this many steps (0.1 s at 100 Hz).
pub const TRACE_EVERY: usize = 10;

/// The most plant steps a campaign may take in all (cases × algorithms × runs × steps):
/// about a month of this 2-core machine's ~3·10⁷ run-steps/s. Beyond it a campaign is
/// surely a typo (`runs = 10**9`), and would not finish.
pub const MAX_RUN_STEPS: f64 = 1e14;

/// Refuses a campaign of more than [`MAX_RUN_STEPS`], saying how long it would take.
fn check_work(s: &Scenario) -> Result<()> {
    let jobs = (s.case_names().len() * s.algorithms.len()) as f64 * s.runs as f64;
    let work = jobs * (s.duration_s / s.plant.dt_s);
    if work <= MAX_RUN_STEPS {
        return Ok(());
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    // ~1.5·10⁷ run-steps/s per core: docs/README speed table, two-stage with white noise.
    let days = work / (1.5e7 * cores) / 86_400.0;
    Err(AlignError::invalid(
        "runs",
        s.runs,
        format!(
            "the campaign would take {work:.2e} plant steps (cases × algorithms × runs × duration_s / plant.dt_s), about {days:.0} days on this machine's {cores} cores; at most {MAX_RUN_STEPS:e}: fewer runs, cases or algorithms, or a shorter duration_s"
        ),
    ))
}

/// A validated scenario, ready to run.
#[derive(Clone)]
pub struct Campaign {
    scenario: Scenario,
    steps: usize,
    order: JobOrder,
    /// The site the algorithms are told.
    site: Site,
    /// Per case: the plant config with the case's noise, validated.
    plants: Vec<ValidPlantConfig>,
    /// Per case, each algorithm built once for the case's sensors (cloned for every run).
    algorithms: Vec<Vec<BoxedAlgorithm>>,
    /// Per case: `Some` when its runs are all the same run (no random source), holding
    /// the records of its run 0, all algorithms, once computed.
    same_runs: Vec<Option<OnceLock<Vec<RunRecord>>>>,
    /// Whether runs are stepped four at a time ([`Self::with_lockstep`]).
    lockstep: bool,
}

impl std::fmt::Debug for Campaign {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Campaign")
            .field("scenario", &self.scenario.name)
            .field("order", &self.order)
            .field("steps", &self.steps)
            .finish_non_exhaustive()
    }
}

impl Campaign {
    /// Validates `scenario` — once: nothing downstream checks it again — and prepares its
    /// jobs: each case's plant config, each algorithm built for each case's sensors (and
    /// cloned for every run).
    ///
    /// ```
    /// let mut s = gyroalign_align::preset("paper").unwrap();
    /// s.runs = 2;
    /// s.duration_s = 10.0;
    /// let c = gyroalign_align::Campaign::new(s).unwrap();
    /// assert_eq!(c.jobs(), 6 * 2 * 5); // cases × runs × algorithms
    /// let records = c.run_all();
    /// assert!(records.iter().all(|r| r.failure.is_none()));
    /// ```
    pub fn new(scenario: Scenario) -> Result<Self> {
        scenario.check_run_keys()?;
        let plant =
            (scenario.plant.clone().checked()).map_err(|e| AlignError::from(e).at("plant"))?;
        scenario.check_steps()?;
        scenario.check_case_names()?;
        let plants = if scenario.noise_cases.is_empty() {
            vec![plant]
        } else {
            scenario
                .noise_cases
                .iter()
                .enumerate()
                .map(|(i, c)| {
                    plant
                        .with_noise(&c.gyro, &c.accel)
                        .map_err(|e| AlignError::from(e).at(&format!("noise_cases[{i}]")))
                })
                .collect::<Result<Vec<_>>>()?
        };
        scenario.check_algorithms()?;
        check_memory(&scenario)?;
        check_work(&scenario)?;
        let site = Site::from_plant(&scenario.plant);
        let cases = plants.len();
        let algorithms = (0..cases)
            .map(|c| {
                let sheet = Datasheet::of(&scenario.plant_for_case(c), scenario.duration_s);
                (scenario.algorithms.iter())
                    // Configs are valid here: only the site can fail (too close to a pole).
                    .map(|a| a.config.build(&site, &sheet).map_err(|e| e.at("plant")))
                    .collect::<Result<Vec<_>>>()
            })
            .collect::<Result<Vec<_>>>()?;
        let mut me = Self {
            steps: scenario.steps(),
            order: JobOrder::new(cases, scenario.runs, scenario.algorithms.len()),
            scenario,
            site,
            plants,
            algorithms,
            same_runs: Vec::new(),
            lockstep: true,
        };
        // A plant that cannot be built (gimbal lock at the start, a noise band the sample
        // rate cannot carry) fails each of its runs, as a run that locks later does.
        me.same_runs = (0..cases)
            .map(|c| {
                let random = Plant::from_valid(&me.plants[c], &mut me.rng(c, 0))
                    .map_or(true, |p| p.is_random());
                (!random).then(OnceLock::new)
            })
            .collect();
        Ok(me)
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The job order.
    pub fn order(&self) -> &JobOrder {
        &self.order
    }

    /// Number of jobs `C·R·A`.
    pub fn jobs(&self) -> u64 {
        self.order.jobs()
    }

    /// The job of index `g`.
    pub fn job(&self, g: u64) -> Job {
        self.order.job(g)
    }

    /// The site the algorithms are told.
    pub fn site(&self) -> &Site {
        &self.site
    }

    /// Steps per run.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The campaign with its runs stepped four at a time in lockstep (`true`, the default)
    /// or one at a time (`false`): the same records bit for bit either way
    /// (`docs/lockstep.md`); the switch is there to measure and test the engine.
    pub fn with_lockstep(mut self, on: bool) -> Self {
        self.lockstep = on;
        self
    }

    /// The RNG of run `run` of case `case`: ChaCha8 keyed by the campaign seed on stream
    /// `case·2³² + run` (`runs ≤ 2³²`), seeding a Xoshiro256++.
    pub fn rng(&self, case: usize, run: usize) -> Xoshiro256PlusPlus {
        let mut key = ChaCha8Rng::seed_from_u64(self.scenario.seed);
        key.set_stream(((case as u64) << 32) | run as u64);
        Xoshiro256PlusPlus::from_rng(&mut key)
    }

    /// The record of job `(case, algorithm, r)` before it runs (with an empty trace if
    /// the run is traced).
    fn blank(&self, case: usize, algorithm: usize, r: usize) -> RunRecord {
        RunRecord {
            job: self.order.index(Job {
                case,
                run: r,
                algorithm,
            }),
            case,
            algorithm,
            run: r,
            metrics: None,
            failure: None,
            aligned_at: None,
            reported_sigma_arcmin: None,
            trace: (r < self.scenario.trace_runs).then(|| Trace::every(TRACE_EVERY)),
        }
    }

    /// Runs job `g` alone (deterministic: the same record whoever runs it, and the same
    /// as when it runs together with the other algorithms of its run).
    pub fn run_job(&self, g: u64) -> RunRecord {
        let job = self.job(g);
        let mut rec = self.blank(job.case, job.algorithm, job.run);
        let outcome = self.run_one(job, rec.trace.as_mut());
        rec.finish(outcome);
        rec
    }

    /// Runs `job` alone, recording its trajectory into `trace` if given (any sampling):
    /// the same outcome as the job's record in the campaign, bit for bit.
    pub fn run_one(&self, job: Job, trace: Option<&mut Trace>) -> Result<RunOutcome> {
        self.run_one_until(job, trace, &mut || true)
    }

    /// [`Self::run_one`], asking `keep_going` every few thousand steps whether to go on
    /// ([`run_until`]): `false` stops the run with [`AlignError::Interrupted`].
    pub fn run_one_until(
        &self,
        job: Job,
        trace: Option<&mut Trace>,
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Result<RunOutcome> {
        let mut rng = self.rng(job.case, job.run);
        let mut plant = Plant::from_valid(&self.plants[job.case], &mut rng)?;
        let mut alg = self.algorithms[job.case][job.algorithm].clone();
        run_until(
            &mut plant,
            alg.as_mut(),
            self.steps,
            self.scenario.tolerance_arcmin,
            &mut rng,
            trace,
            keep_going,
        )
    }

    /// Runs the algorithms `algorithms` of run `r` of case `case` side by side on one
    /// noise realisation ([`run_together`]); their records, in the order given.
    fn run_together(&self, case: usize, r: usize, algorithms: &[usize]) -> Vec<RunRecord> {
        if let Some(once) = &self.same_runs[case] {
            let all: Vec<usize> = (0..self.scenario.algorithms.len()).collect();
            let run0 = once.get_or_init(|| self.run_realisation(case, 0, &all));
            return algorithms
                .iter()
                .map(|&a| {
                    let mut rec = self.blank(case, a, r);
                    if rec.trace.is_some() {
                        rec.trace = run0[a].trace.clone();
                    }
                    RunRecord {
                        metrics: run0[a].metrics,
                        failure: run0[a].failure.clone(),
                        aligned_at: run0[a].aligned_at,
                        reported_sigma_arcmin: run0[a].reported_sigma_arcmin,
                        ..rec
                    }
                })
                .collect();
        }
        self.run_realisation(case, r, algorithms)
    }

    /// [`Self::run_together`] by stepping the runs.
    fn run_realisation(&self, case: usize, r: usize, algorithms: &[usize]) -> Vec<RunRecord> {
        let mut recs: Vec<RunRecord> = algorithms
            .iter()
            .map(|&algorithm| self.blank(case, algorithm, r))
            .collect();
        // Every plant would be built from the same RNG state, so they are the same plant:
        // built once and cloned; the source draws for all, from the RNG where the build
        // left it.
        let mut rng = self.rng(case, r);
        let mut source = match Plant::from_valid(&self.plants[case], &mut rng) {
            Ok(p) => p,
            Err(e) => {
                let e = AlignError::from(e);
                for rec in &mut recs {
                    rec.finish(Err(e.clone()));
                }
                return recs;
            }
        };
        let mut plants = vec![source.clone(); recs.len()];
        let mut algs: Vec<BoxedAlgorithm> = algorithms
            .iter()
            .map(|&a| self.algorithms[case][a].clone())
            .collect();
        let members: Vec<Member<'_>> = plants
            .iter_mut()
            .zip(algs.iter_mut())
            .zip(recs.iter_mut())
            .map(|((plant, alg), rec)| {
                (
                    plant,
                    alg.as_mut() as &mut dyn Algorithm,
                    rec.trace.as_mut(),
                )
            })
            .collect();
        let outcomes = run_together(
            &mut source,
            members,
            self.steps,
            self.scenario.tolerance_arcmin,
            &mut rng,
        );
        for (rec, outcome) in recs.iter_mut().zip(outcomes) {
            rec.finish(outcome);
        }
        recs
    }

    /// [`Self::run_realisation`] of the runs `runs` of case `case` at once, in lockstep
    /// ([`run_lockstep`]); the records in job order (run, then algorithm), bit for bit
    /// those of the runs one by one. Should a lane's plant fail to build, the runs are
    /// run one by one (each then records its own failure).
    fn run_lanes(&self, case: usize, runs: [usize; LANES], algorithms: &[usize]) -> Vec<RunRecord> {
        let one_by_one = || {
            runs.iter()
                .flat_map(|&r| self.run_realisation(case, r, algorithms))
                .collect()
        };
        let mut rngs = runs.map(|r| self.rng(case, r));
        let built: Option<Vec<Plant>> = rngs
            .iter_mut()
            .map(|rng| Plant::from_valid(&self.plants[case], rng).ok())
            .collect();
        let Some(Ok(mut sources)) = built.map(<[Plant; LANES]>::try_from) else {
            return one_by_one();
        };
        let mut recs: Vec<[RunRecord; LANES]> = algorithms
            .iter()
            .map(|&a| runs.map(|r| self.blank(case, a, r)))
            .collect();
        let mut algs: Vec<[BoxedAlgorithm; LANES]> = algorithms
            .iter()
            .map(|&a| std::array::from_fn(|_| self.algorithms[case][a].clone()))
            .collect();
        let members: Vec<LaneMember<'_>> = algs
            .iter_mut()
            .zip(recs.iter_mut())
            .map(|(alg, rec)| {
                let mut lanes = alg.iter_mut().zip(rec.iter_mut()).zip(&sources);
                std::array::from_fn(|_| {
                    let ((alg, rec), source) = lanes.next().expect("LANES of each");
                    (
                        source.clone(),
                        alg.as_mut() as &mut dyn Algorithm,
                        rec.trace.as_mut(),
                    )
                })
            })
            .collect();
        let outcomes = run_lockstep(
            &mut sources,
            members,
            self.steps,
            self.scenario.tolerance_arcmin,
            &mut rngs,
        );
        for (rec, outcome) in recs.iter_mut().zip(outcomes) {
            for (rec, outcome) in rec.iter_mut().zip(outcome) {
                rec.finish(outcome);
            }
        }
        let mut by_run: Vec<std::array::IntoIter<RunRecord, LANES>> =
            recs.into_iter().map(|r| r.into_iter()).collect();
        (0..LANES)
            .flat_map(|_| {
                by_run
                    .iter_mut()
                    .filter_map(Iterator::next)
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// The runs `realisations` (in job order) as the tasks that compute them: [`LANES`]
    /// consecutive runs of a case with the same algorithms to do stepped in lockstep, each
    /// other run alone (a case computed once, the runs left over).
    fn tasks(&self, realisations: &[(usize, usize, Vec<usize>)]) -> Vec<Task> {
        let mut out = Vec::new();
        let mut i = 0;
        while i < realisations.len() {
            let (case, run, algs) = &realisations[i];
            let group = realisations.get(i..i + LANES).filter(|g| {
                self.lockstep
                    && self.same_runs[*case].is_none()
                    && g.iter().all(|(c, _, a)| c == case && a == algs)
            });
            match group {
                Some(g) => {
                    out.push(Task::Lanes(
                        *case,
                        std::array::from_fn(|l| g[l].1),
                        algs.clone(),
                    ));
                    i += LANES;
                }
                None => {
                    out.push(Task::One(*case, *run, algs.clone()));
                    i += 1;
                }
            }
        }
        out
    }

    /// The jobs `jobs` (in job order) as the runs they belong to: `(case, run, algorithms)`
    /// for each run of consecutive jobs sharing a case and a run.
    fn realisations(&self, jobs: &[u64]) -> Vec<(usize, usize, Vec<usize>)> {
        let mut out: Vec<(usize, usize, Vec<usize>)> = Vec::new();
        for &g in jobs {
            let Job {
                case,
                run,
                algorithm,
            } = self.job(g);
            match out.last_mut() {
                Some((c, r, algs)) if *c == case && *r == run => algs.push(algorithm),
                _ => out.push((case, run, vec![algorithm])),
            }
        }
        out
    }

    /// Runs the jobs of `range` not in `done` (sorted), in parallel on the current rayon
    /// pool, and hands their records to `sink` in job order, about `chunk` jobs at a time
    /// (whole runs: the algorithms of a run run together).
    ///
    /// The tasks (a lockstep group of [`LANES`] runs, or a run alone) are taken in job
    /// order by each worker as it becomes free, and `sink` runs on a thread of its own
    /// while the workers go on: no worker waits for another at a chunk's end or for a
    /// database commit (docs/lockstep.md, "Threads"). `progress` is told how many jobs
    /// each task finished. Once `stop` is set, or `sink` fails, no new task starts; the
    /// tasks under way finish, and (after a stop) their records still reach `sink`, so
    /// what it received is every job of a prefix of the order.
    pub fn run_range(
        &self,
        range: Range<u64>,
        done: &[u64],
        chunk: usize,
        stop: &AtomicBool,
        progress: &(dyn Fn(u64) + Sync),
        sink: &mut (dyn FnMut(Vec<RunRecord>) -> Result<()> + Send),
    ) -> Result<()> {
        let todo: Vec<u64> = range.filter(|g| done.binary_search(g).is_err()).collect();
        let tasks = self.tasks(&self.realisations(&todo));
        let per_sink = chunk.div_ceil(self.scenario.algorithms.len()).max(1);
        let next = AtomicUsize::new(0);
        let failed = AtomicBool::new(false);
        let workers = rayon::current_num_threads();
        // Bounded: should `sink` fall behind, the workers wait rather than pile up records.
        let (tx, rx) = mpsc::sync_channel::<(usize, Vec<RunRecord>)>(2 * workers);
        std::thread::scope(|scope| {
            let sinking = scope.spawn(|| {
                let sunk = sink_in_order(&tasks, rx, per_sink, sink);
                if sunk.is_err() {
                    failed.store(true, Ordering::Relaxed);
                }
                sunk
            });
            rayon::scope(|s| {
                for _ in 0..workers {
                    let tx = tx.clone();
                    let (next, failed, tasks) = (&next, &failed, &tasks);
                    s.spawn(move |_| {
                        work(tasks, next, [stop, failed], tx, |task| {
                            let records = self.run_task(task);
                            progress(records.len() as u64);
                            records
                        })
                    });
                }
            });
            drop(tx);
            sinking
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
        })
    }

    /// The records of one task, in job order.
    fn run_task(&self, task: &Task) -> Vec<RunRecord> {
        match task {
            Task::One(case, run, algs) => self.run_together(*case, *run, algs),
            Task::Lanes(case, runs, algs) => self.run_lanes(*case, *runs, algs),
        }
    }

    /// Runs the jobs of `range` in parallel on the current rayon pool; the records in job
    /// order.
    pub fn run_jobs(&self, range: Range<u64>) -> Vec<RunRecord> {
        self.run_jobs_until(range, &AtomicBool::new(false), &|_| {})
    }

    /// [`Self::run_jobs`] with `progress` told how many jobs each task finished; once
    /// `stop` is set no new task starts, and the records are those of a prefix of the
    /// order ([`Self::run_range`]).
    pub fn run_jobs_until(
        &self,
        range: Range<u64>,
        stop: &AtomicBool,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Vec<RunRecord> {
        // Handed over 2¹⁶ jobs at a time: a bounded transient copy, not a second one of all.
        const BATCH_JOBS: usize = 1 << 16;
        let mut all = Vec::with_capacity((range.end - range.start) as usize);
        self.run_range(range, &[], BATCH_JOBS, stop, progress, &mut |r| {
            all.extend(r);
            Ok(())
        })
        .expect("the in-memory sink cannot fail");
        all
    }

    /// Runs every job in memory and returns the records in job order.
    pub fn run_all(&self) -> Vec<RunRecord> {
        self.run_jobs(0..self.jobs())
    }
}

/// One worker of [`Campaign::run_range`]: the next task of `tasks` (counted by `next`) run
/// and sent with its index, until none is left, a flag of `halts` is set or the sink is
/// gone. A panic sets the last flag (`failed`): the other workers start no new task, and
/// the panic surfaces as soon as theirs end.
fn work<T>(
    tasks: &[T],
    next: &AtomicUsize,
    halts: [&AtomicBool; 2],
    out: mpsc::SyncSender<(usize, Vec<RunRecord>)>,
    run: impl Fn(&T) -> Vec<RunRecord>,
) {
    struct FailOnPanic<'a>(&'a AtomicBool);
    impl Drop for FailOnPanic<'_> {
        fn drop(&mut self) {
            if std::thread::panicking() {
                self.0.store(true, Ordering::Relaxed);
            }
        }
    }
    let _fail_on_panic = FailOnPanic(halts[1]);
    while !halts.iter().any(|h| h.load(Ordering::Relaxed)) {
        let i = next.fetch_add(1, Ordering::Relaxed);
        let Some(task) = tasks.get(i) else { break };
        if out.send((i, run(task))).is_err() {
            break;
        }
    }
}

/// [`Campaign::run_range`]'s sink thread: the tasks' records as they arrive (`(task index,
/// records)`, in any order) put back in task order and handed to `sink` once they make
/// `per_sink` runs, the rest at the end; the first error of `sink` ends it.
fn sink_in_order(
    tasks: &[Task],
    arrivals: mpsc::Receiver<(usize, Vec<RunRecord>)>,
    per_sink: usize,
    sink: &mut (dyn FnMut(Vec<RunRecord>) -> Result<()> + Send),
) -> Result<()> {
    let mut early: BTreeMap<usize, Vec<RunRecord>> = BTreeMap::new();
    let (mut next, mut batch, mut runs) = (0, Vec::new(), 0);
    for (i, records) in arrivals {
        early.insert(i, records);
        while let Some(records) = early.remove(&next) {
            batch.extend(records);
            runs += tasks[next].runs();
            next += 1;
            if runs >= per_sink {
                sink(std::mem::take(&mut batch))?;
                runs = 0;
            }
        }
    }
    if batch.is_empty() {
        Ok(())
    } else {
        sink(batch)
    }
}

/// The unit of parallel work of [`Campaign::run_range`]: `(case, run, algorithms)` of one
/// run, or of [`LANES`] runs in lockstep.
enum Task {
    One(usize, usize, Vec<usize>),
    Lanes(usize, [usize; LANES], Vec<usize>),
}

impl Task {
    /// The runs it computes.
    fn runs(&self) -> usize {
        match self {
            Task::One(..) => 1,
            Task::Lanes(..) => LANES,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_task_stops_the_other_workers() {
        // 10 000 tasks of 5 ms on two workers, task 100 panics: without the stop the other
        // worker would go on through the ~9 900 left (25 s) before the panic surfaces.
        let tasks: Vec<usize> = (0..10_000).collect();
        let next = AtomicUsize::new(0);
        let (stop, failed) = (AtomicBool::new(false), AtomicBool::new(false));
        let ran = AtomicUsize::new(0);
        let (tx, _rx) = mpsc::sync_channel(tasks.len());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| {
                rayon::scope(|s| {
                    for _ in 0..2 {
                        let tx = tx.clone();
                        let (tasks, next, stop, failed, ran) =
                            (&tasks, &next, &stop, &failed, &ran);
                        s.spawn(move |_| {
                            work(tasks, next, [stop, failed], tx, |&t| {
                                ran.fetch_add(1, Ordering::Relaxed);
                                assert_ne!(t, 100, "task 100 fails");
                                std::thread::sleep(std::time::Duration::from_millis(5));
                                Vec::new()
                            })
                        });
                    }
                })
            })
        }));
        assert!(outcome.is_err());
        assert!(failed.load(Ordering::Relaxed) && !stop.load(Ordering::Relaxed));
        // Tasks 0..=100, and the other worker's while the panic hook prints (~170 ms with
        // RUST_BACKTRACE=1 on this machine: ~35 tasks; 2000 would take ~9.5 s).
        let ran = ran.load(Ordering::Relaxed);
        assert!((101..2000).contains(&ran), "{ran} tasks ran");
    }

    #[test]
    fn streams_are_shared_by_the_algorithms_of_a_run() {
        let mut s = crate::montecarlo::scenario::paper();
        s.runs = 3;
        let c = Campaign::new(s).unwrap();
        assert_eq!(c.jobs(), 6 * 5 * 3);
        use rand::Rng;
        // Same case and run: same stream whatever the algorithm; different runs differ.
        assert_eq!(c.rng(2, 1).next_u64(), c.rng(2, 1).next_u64());
        assert_ne!(c.rng(2, 1).next_u64(), c.rng(2, 2).next_u64());
        assert_ne!(c.rng(1, 1).next_u64(), c.rng(2, 1).next_u64());
    }

    #[test]
    fn runs_stepped_together_are_the_runs_alone_bit_for_bit() {
        // Every random source on (per-run errors, colored noise, random and sinusoidal
        // sway, angle-sensor noise), the default job's algorithms, a trace: the records of runs
        // stepped together (one draw for all) must equal each job run alone, bit for
        // bit, and a range cut inside a run must change nothing.
        let mut s = crate::montecarlo::scenario::navigation_grade();
        s.runs = 2;
        s.duration_s = 120.0;
        s.trace_runs = 1;
        s.algorithms = crate::montecarlo::scenario::paper().algorithms;
        let sway = &mut s.plant.base.sway;
        sway.amplitude_deg = [0.01, 0.0, 0.02];
        sway.frequency_hz = [0.3, 0.0, 0.5];
        sway.random_sigma_deg = [0.005, 0.005, 0.0];
        s.noise_cases[0].gyro.bias_instability_deg_per_h = 0.01;
        let c = Campaign::new(s).unwrap();
        let together = c.run_all();
        let alone: Vec<RunRecord> = (0..c.jobs()).map(|g| c.run_job(g)).collect();
        assert_eq!(together.len(), 10);
        assert!(together.iter().all(|r| r.failure.is_none()), "{together:?}");
        let bits = |r: &RunRecord| {
            format!(
                "{r:?} {:?}",
                r.trace.as_ref().map(|t| t
                    .rows()
                    .iter()
                    .map(|row| row.map(f64::to_bits))
                    .collect::<Vec<_>>())
            )
        };
        for (t, a) in together.iter().zip(&alone) {
            assert_eq!(bits(t), bits(a), "job {}", t.job);
        }
        // Jobs 3..6: the end of run 0 and the start of run 1, each run partly.
        let cut = c.run_jobs(3..6);
        for (t, a) in cut.iter().zip(&alone[3..6]) {
            assert_eq!(bits(t), bits(a), "job {}", t.job);
        }
        // The runs differ (each has its own stream), the algorithms of a run too.
        assert_ne!(together[0].metrics, together[4].metrics);
        assert_ne!(together[0].metrics, together[1].metrics);
    }

    #[test]
    fn a_case_without_random_sources_is_run_once_for_all_its_runs() {
        let mut s = crate::montecarlo::scenario::paper();
        s.runs = 3;
        s.duration_s = 60.0;
        s.trace_runs = 2;
        s.noise_cases.truncate(2); // none, white
        s.algorithms.truncate(2);
        let c = Campaign::new(s).unwrap();
        assert!(c.same_runs[0].is_some() && c.same_runs[1].is_none());
        let all = c.run_all();
        let bits = |r: &RunRecord| format!("{r:?}");
        for (g, rec) in all.iter().enumerate() {
            // Each record is the job run alone (which never takes the shortcut).
            assert_eq!(bits(rec), bits(&c.run_job(g as u64)), "job {g}");
        }
        // Traces for runs 0 and 1 only; the none runs are one run, the white ones not.
        assert!(all.iter().all(|r| r.trace.is_some() == (r.run < 2)));
        assert_eq!(all[0].metrics, all[4].metrics);
        assert_ne!(all[6].metrics, all[10].metrics);
    }
}
