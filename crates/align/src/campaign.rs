//! The Monte Carlo engine: jobs, their random streams, parallel execution.
//!
//! A campaign of `C` noise cases × `A` algorithms × `R` runs is the list of jobs
//! `g = (c·A + a)·R + r`. Job `g` draws everything — the plant's per-run errors, every
//! noise sample — from one RNG stream keyed by `(seed, c, r)`: a ChaCha8 generator
//! seeded from the campaign seed, on stream `c·2³² + r`, seeds the Xoshiro256++ that the
//! simulation loop draws from (ChaCha for independent, portable streams; Xoshiro for
//! speed). The algorithms of one case and run therefore see the *same* sensors and noise
//! (common random numbers: their differences are not drowned by run-to-run scatter), and
//! a job's result depends on nothing but its index — not on the thread that runs it, the
//! thread count, or the shard — and run `r` is the same whatever the number of runs, so a
//! longer campaign extends a shorter one. Results are collected in job order and every reduction
//! (the [`crate::summary`]) is sequential over that order, so campaigns are bit-for-bit
//! reproducible.

use crate::metrics::RunMetrics;
use crate::run::{Trace, run};
use crate::scenario::Scenario;
use crate::{Result, Site};
use gyroalign_platform::Plant;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// What one job leaves behind (its trajectory only when asked for).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Global job index.
    pub job: u64,
    /// Noise case index.
    pub case: usize,
    /// Algorithm index.
    pub algorithm: usize,
    /// Run index within the case and algorithm.
    pub run: usize,
    /// Metrics; `None` if the run failed.
    pub metrics: Option<RunMetrics>,
    /// Why the run failed (e.g. gimbal lock), if it did.
    pub failure: Option<String>,
    /// When the algorithm declared itself aligned \[s\].
    pub aligned_at: Option<f64>,
    /// The algorithm's own final 1-σ \[arcmin\].
    pub reported_sigma_arcmin: Option<[f64; 3]>,
    /// The run's trajectory, for the first `trace_runs` runs of a group only.
    #[serde(skip)]
    pub trace: Option<Trace>,
}

/// Record a trajectory sample every this many steps (0.1 s at 100 Hz).
pub const TRACE_EVERY: usize = 10;

/// A validated scenario, ready to run.
#[derive(Debug, Clone)]
pub struct Campaign {
    scenario: Scenario,
    steps: usize,
    cases: usize,
}

impl Campaign {
    /// Validates `scenario` and prepares its jobs.
    pub fn new(scenario: Scenario) -> Result<Self> {
        scenario.validate()?;
        Ok(Self {
            steps: scenario.steps(),
            cases: scenario.case_names().len(),
            scenario,
        })
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Number of jobs `C·A·R`.
    pub fn jobs(&self) -> u64 {
        (self.cases * self.scenario.algorithms.len() * self.scenario.runs) as u64
    }

    /// `(case, algorithm, run)` of job `g`.
    pub fn job(&self, g: u64) -> (usize, usize, usize) {
        let runs = self.scenario.runs as u64;
        let algs = self.scenario.algorithms.len() as u64;
        let run = g % runs;
        let group = g / runs;
        (
            (group / algs) as usize,
            (group % algs) as usize,
            run as usize,
        )
    }

    /// The RNG of run `run` of case `case`: ChaCha8 keyed by the campaign seed on stream
    /// `case·2³² + run` (`runs ≤ 2³²`), seeding a Xoshiro256++.
    pub fn rng(&self, case: usize, run: usize) -> Xoshiro256PlusPlus {
        let mut key = ChaCha8Rng::seed_from_u64(self.scenario.seed);
        key.set_stream(((case as u64) << 32) | run as u64);
        Xoshiro256PlusPlus::from_rng(&mut key)
    }

    /// Runs job `g` (deterministic: the same record whoever runs it).
    pub fn run_job(&self, g: u64) -> RunRecord {
        let (case, algorithm, r) = self.job(g);
        let mut rec = RunRecord {
            job: g,
            case,
            algorithm,
            run: r,
            metrics: None,
            failure: None,
            aligned_at: None,
            reported_sigma_arcmin: None,
            trace: None,
        };
        let pc = self.scenario.plant_for_case(case);
        let mut rng = self.rng(case, r);
        let mut trace = (r < self.scenario.trace_runs).then(|| Trace::every(TRACE_EVERY));
        let outcome = Plant::new(&pc, &mut rng)
            .map_err(crate::AlignError::from)
            .and_then(|mut plant| {
                let mut alg = self.scenario.algorithms[algorithm].build(&Site::from_plant(&pc))?;
                run(
                    &mut plant,
                    alg.as_mut(),
                    self.steps,
                    self.scenario.tolerance_arcmin,
                    &mut rng,
                    trace.as_mut(),
                )
            });
        match outcome {
            Ok(o) => {
                rec.metrics = Some(o.metrics);
                rec.aligned_at = o.aligned_at;
                rec.reported_sigma_arcmin = o.reported_sigma_arcmin;
            }
            Err(e) => rec.failure = Some(e.to_string()),
        }
        rec.trace = trace;
        rec
    }

    /// Runs the jobs of `range` not in `done` (sorted), in parallel on the current rayon
    /// pool, in chunks of `chunk` jobs; after each chunk, `sink` receives its records in
    /// job order (to store them) and `progress` is told how many jobs finished.
    pub fn run_range(
        &self,
        range: Range<u64>,
        done: &[u64],
        chunk: usize,
        progress: &(dyn Fn(u64) + Sync),
        sink: &mut dyn FnMut(Vec<RunRecord>) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        let todo: Vec<u64> = range.filter(|g| done.binary_search(g).is_err()).collect();
        for part in todo.chunks(chunk.max(1)) {
            let recs: Vec<RunRecord> = part
                .par_iter()
                .map(|&g| {
                    let r = self.run_job(g);
                    progress(1);
                    r
                })
                .collect();
            sink(recs)?;
        }
        Ok(())
    }

    /// Runs the jobs of `range` in parallel on the current rayon pool; the records in job
    /// order.
    pub fn run_jobs(&self, range: Range<u64>) -> Vec<RunRecord> {
        range.into_par_iter().map(|g| self.run_job(g)).collect()
    }

    /// Runs every job in memory and returns the records in job order.
    pub fn run_all(&self) -> Vec<RunRecord> {
        let mut all = Vec::with_capacity(self.jobs() as usize);
        self.run_range(0..self.jobs(), &[], 1024, &|_| {}, &mut |r| {
            all.extend(r);
            Ok(())
        })
        .expect("the in-memory sink cannot fail");
        all
    }
}

/// The contiguous job range of shard `k` of `n` (1-based `k`): jobs split as evenly as
/// possible, in order.
pub fn shard_range(jobs: u64, k: u64, n: u64) -> Range<u64> {
    let lo = jobs * (k - 1) / n;
    let hi = jobs * k / n;
    lo..hi
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_tile_the_jobs() {
        for jobs in [0u64, 1, 7, 100, 1001] {
            for n in 1..6 {
                let mut next = 0;
                for k in 1..=n {
                    let r = shard_range(jobs, k, n);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, jobs);
            }
        }
    }

    #[test]
    fn job_index_round_trips_and_streams_are_shared_by_algorithms() {
        let mut s = crate::scenario::paper();
        s.runs = 3;
        let c = Campaign::new(s).unwrap();
        assert_eq!(c.jobs(), 6 * 4 * 3);
        for g in 0..c.jobs() {
            let (case, alg, run) = c.job(g);
            assert_eq!(((case * 4 + alg) * 3 + run) as u64, g);
        }
        use rand::Rng;
        // Same case and run: same stream whatever the algorithm; different runs differ.
        assert_eq!(c.rng(2, 1).next_u64(), c.rng(2, 1).next_u64());
        assert_ne!(c.rng(2, 1).next_u64(), c.rng(2, 2).next_u64());
        assert_ne!(c.rng(1, 1).next_u64(), c.rng(2, 1).next_u64());
    }
}
