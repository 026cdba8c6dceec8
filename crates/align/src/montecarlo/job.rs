//! Jobs and their order: a campaign of `C` noise cases × `R` runs × `A` algorithms is the
//! list of jobs `g = (c·R + r)·A + a` — case outer, then run, then algorithm, so that the
//! algorithms of one run (which share its noise) are adjacent. [`JobOrder`] is the one
//! place that formula is written; shards are contiguous ranges of it ([`Shard`]).

use crate::{AlignError, Result};
use std::ops::Range;

/// One job: run `run` of noise case `case`, with algorithm `algorithm` (indices into the
/// scenario's lists).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Job {
    /// Noise case index.
    pub case: usize,
    /// Run index within the case (the random stream is `(seed, case, run)`).
    pub run: usize,
    /// Algorithm index.
    pub algorithm: usize,
}

/// The job order of a campaign.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JobOrder {
    cases: usize,
    runs: usize,
    algorithms: usize,
}

impl JobOrder {
    /// The order of `cases × runs × algorithms` jobs.
    pub fn new(cases: usize, runs: usize, algorithms: usize) -> Self {
        Self {
            cases,
            runs,
            algorithms,
        }
    }

    /// Number of jobs `C·R·A`.
    pub fn jobs(&self) -> u64 {
        (self.cases as u64) * (self.runs as u64) * (self.algorithms as u64)
    }

    /// The job of index `g`.
    pub fn job(&self, g: u64) -> Job {
        let (runs, algs) = (self.runs as u64, self.algorithms as u64);
        let realisation = g / algs;
        Job {
            case: (realisation / runs) as usize,
            run: (realisation % runs) as usize,
            algorithm: (g % algs) as usize,
        }
    }

    /// The index of `job`.
    pub fn index(&self, job: Job) -> u64 {
        ((job.case as u64 * self.runs as u64) + job.run as u64) * self.algorithms as u64
            + job.algorithm as u64
    }

    /// The jobs of case `case` and algorithm `algorithm`, in run order.
    pub fn group(&self, case: usize, algorithm: usize) -> impl Iterator<Item = u64> + '_ {
        (0..self.runs).map(move |run| {
            self.index(Job {
                case,
                run,
                algorithm,
            })
        })
    }
}

/// Shard `k` of `n` (1-based): the `k`-th of `n` contiguous, as even as possible ranges of
/// the job list (the CLI's `--shard K/N`, pyalign's `shard_range`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    k: u64,
    n: u64,
}

impl Shard {
    /// Shard `k` of `n`; errors unless `1 ≤ k ≤ n`.
    pub fn new(k: u64, n: u64) -> Result<Self> {
        if k == 0 || k > n {
            return Err(AlignError::invalid(
                "shard",
                format!("{k}/{n}"),
                "must be K/N with 1 <= K <= N, e.g. 2/3",
            ));
        }
        Ok(Self { k, n })
    }

    /// `k`, `n`.
    pub fn parts(&self) -> (u64, u64) {
        (self.k, self.n)
    }

    /// Its jobs out of `jobs` (`jobs·n` computed without overflow).
    pub fn range(&self, jobs: u64) -> Range<u64> {
        let at = |k: u64| (u128::from(jobs) * u128::from(k) / u128::from(self.n)) as u64;
        at(self.k - 1)..at(self.k)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl std::str::FromStr for Shard {
    type Err = AlignError;
    fn from_str(s: &str) -> Result<Self> {
        let err = || AlignError::invalid("shard", s, "must be K/N with 1 <= K <= N, e.g. 2/3");
        let (k, n) = s.split_once('/').ok_or_else(err)?;
        let k = k.trim().parse().map_err(|_| err())?;
        let n = n.trim().parse().map_err(|_| err())?;
        Shard::new(k, n).map_err(|_| err())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_tile_the_jobs() {
        for jobs in [0u64, 1, 7, 100, 1001, u64::MAX] {
            for n in 1..6 {
                let mut next = 0;
                for k in 1..=n {
                    let r = Shard::new(k, n).unwrap().range(jobs);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, jobs);
            }
        }
        assert!(Shard::new(0, 3).is_err() && Shard::new(4, 3).is_err());
        assert_eq!("2/3".parse::<Shard>().unwrap(), Shard::new(2, 3).unwrap());
        for bad in ["", "2", "0/3", "4/3", "a/b", "1/0"] {
            let e = bad.parse::<Shard>().unwrap_err().to_string();
            assert!(e.starts_with(&format!("shard = {bad}: must be K/N")), "{e}");
        }
    }

    #[test]
    fn job_index_round_trips_cases_outer_algorithms_inner() {
        let o = JobOrder::new(6, 3, 4);
        assert_eq!(o.jobs(), 72);
        for g in 0..o.jobs() {
            let j = o.job(g);
            assert_eq!(((j.case * 3 + j.run) * 4 + j.algorithm) as u64, g);
            assert_eq!(o.index(j), g);
        }
        let g: Vec<u64> = o.group(1, 2).collect();
        assert_eq!(g, vec![14, 18, 22]);
    }
}
