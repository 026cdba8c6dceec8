//! The Monte Carlo layer: a [`Scenario`](scenario::Scenario) (TOML or preset) becomes a
//! validated [`Campaign`](campaign::Campaign) of jobs `(case, run, algorithm)`, each run
//! stepped by the [`run`] loop with its [`metrics`] taken from the truth, its
//! [`RunRecord`](record::RunRecord) kept in a campaign [`folder`] (start, resume, shard,
//! merge) through one [`journal`] format.
//!
//! It uses the algorithms below it and nothing above it: summaries and tables are
//! `crate::report`'s.

pub mod campaign;
pub mod folder;
pub mod imu_log;
pub mod job;
pub mod journal;
pub mod metrics;
pub mod record;
pub mod run;
pub mod scenario;
pub mod trace;
