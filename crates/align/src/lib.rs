//! Alignment algorithms for a gimbaled inertial platform, the Monte Carlo engine that runs
//! them, and the reports of its campaigns.
//!
//! The crate is cut in three layers, each a folder; a layer imports only from the layers
//! below it (and from `gyroalign_platform`, `gyroalign_noise`):
//!
//! | layer | what lives there |
//! |---|---|
//! | [`algorithms`] | the [`Algorithm`] trait, the [`Site`] an algorithm is told, [`Marker`], the four algorithms and their configs ([`AlgorithmConfig`]; a scenario's labelled entry of one, [`AlgorithmSpec`]) |
//! | [`montecarlo`] | [`Scenario`], [`Campaign`] and its jobs, the run loop, metrics, run records, the campaign folder |
//! | [`report`] | [`Summary`] statistics, the paper's Tables 2–5, the CSV and JSON files |
//! | [`study`] | [`Study`]: sweeps, requirement solving and error budgets over many campaigns |
//!
//! The `montecarlo` binary (feature `cli`, on by default) sits on top; `pyalign` is the
//! other front end, over the same API. Every public item is re-exported here, flat, so
//! that a file moving between layers is not an API break.
//!
//! Every algorithm sees only what a real one sees — the plant's [`Measurement`]s, its own
//! clock and the [`Site`] — and answers with a [`Command`]; the truth (the misalignment φ)
//! is seen only by the metrics. Conventions are those of `gyroalign_platform::frames`:
//! n = ENU, `C_p^n = exp([φ×])`, pitch = φ_E, roll = φ_N, heading = φ_U.

#![warn(missing_docs)]

pub mod algorithms;
mod error;
pub mod montecarlo;
pub mod report;
pub mod study;

pub use algorithms::analytic::{Analytic, AnalyticConfig, Solver};
pub use algorithms::cg::BetaRule;
pub use algorithms::datasheet::Datasheet;
pub use algorithms::kalman::{
    CAROUSEL_RATE_DEG_PER_S, Kalman, KalmanConfig, KalmanSensors, SensorSource,
};
pub use algorithms::optimization::{JacobianForm, Optimization, OptimizationConfig};
pub use algorithms::two_stage::{GyrocompassGains, LevelingGains, TwoStage, TwoStageConfig};
pub use algorithms::{
    Algorithm, AlgorithmConfig, AlgorithmSpec, BoxedAlgorithm, CloneAlgorithm, EARTH_RADIUS,
    MAX_GYROCOMPASS_LATITUDE_DEG, MAX_LABEL_LEN, Marker, Site,
};
pub use error::{AlignError, Result, clip};
pub use gyroalign_platform::{Command, Measurement};
pub use montecarlo::campaign::{Campaign, TRACE_EVERY};
pub use montecarlo::folder::CampaignFolder;
pub use montecarlo::imu_log::{AccelUnit, GyroUnit, LogNoise, LogUnits, TimeUnit, identify_log};
pub use montecarlo::job::{Job, JobOrder, Shard};
pub use montecarlo::journal::{Journal, merge};
pub use montecarlo::metrics::{
    CHANNELS, ChannelMetrics, MetricsTracker, RunMetrics, Steady, white_noise_bound,
};
pub use montecarlo::record::{METRIC_COLUMNS, RUN_ID_COLUMNS, RunRecord, metric_row, run_columns};
pub use montecarlo::run::{ARCMIN_PER_RAD, RunOutcome, error_arcmin, run, run_together};
pub use montecarlo::scenario::{
    MAX_RUNS, MAX_SEED, MAX_STEPS, NoiseCase, PAPER_LEVELS, PAPER_MATCHED_SCALES, PRESETS,
    Scenario, preset,
};
pub use montecarlo::trace::{TRACE_COLUMNS, TRACE_GROUPS, TRACE_WIDTH, Trace};
pub use report::files::{outputs, runs_csv, trace_csv};
pub use report::summary::{ChannelSummary, GroupSummary, Stats, Summary, summarize};
pub use study::{Study, StudyResult};
