//! The four algorithms by name, for configs and the Monte Carlo engine.

use super::BoxedAlgorithm;
use super::analytic::{Analytic, AnalyticConfig};
use super::kalman::{Kalman, KalmanConfig};
use super::optimization::{Optimization, OptimizationConfig};
use super::two_stage::{TwoStage, TwoStageConfig};
use crate::{Result, Site};
use serde::{Deserialize, Serialize};

/// One algorithm with its parameters. In TOML, a table named after the algorithm:
/// `[two_stage]`, `[optimization]`, `[analytic]` or `[kalman]` (in a scenario, under
/// `[[algorithms]]`), every key optional (the defaults are the paper-calibrated ones).
///
/// ```
/// use gyroalign_align::{Algorithm, AlgorithmConfig, BetaRule, Site};
/// use gyroalign_platform::PlantConfig;
///
/// let site = Site::from_plant(&PlantConfig::default());
/// for (toml_text, name) in [
///     ("[two_stage]\ncoarse_exit_tilt_arcmin = 5.0", "two_stage"),
///     ("[optimization]\nbeta = \"fletcher_reeves\"\nwindow_s = 8.0", "optimization"),
///     ("[analytic]\nsolver = \"wahba\"", "analytic"),
///     ("[kalman]\ntwo_position = true", "kalman"),
/// ] {
///     let cfg: AlgorithmConfig = toml::from_str(toml_text).unwrap();
///     assert_eq!(cfg.name(), name);
///     cfg.validate(0.01).unwrap();
///     let mut alg = cfg.build(&site).unwrap();
///     alg.start(); // the first command, before any measurement
///     assert_eq!(alg.stages(), cfg.stages());
/// }
/// if let AlgorithmConfig::Optimization(o) = toml::from_str("[optimization]").unwrap() {
///     assert_eq!(o.beta, BetaRule::PolakRibierePlus); // the default
/// }
/// // Out of range: the error names the key.
/// let bad: AlgorithmConfig = toml::from_str("[kalman]\nupdate_s = -1.0").unwrap();
/// assert!(bad.validate(0.01).unwrap_err().to_string().starts_with("kalman.update_s = -1"));
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum AlgorithmConfig {
    /// The paper's classical algorithm ([`super::two_stage`]).
    TwoStage(TwoStageConfig),
    /// The paper's optimization algorithm ([`super::optimization`]).
    Optimization(OptimizationConfig),
    /// One-shot attitude solution and refinement ([`super::analytic`]).
    Analytic(AnalyticConfig),
    /// Zero-velocity Kalman filter ([`super::kalman`]).
    Kalman(KalmanConfig),
}

impl AlgorithmConfig {
    /// Each algorithm with its default (paper-calibrated) parameters, in the order of the
    /// paper's tables and then ours.
    pub fn defaults() -> [AlgorithmConfig; 4] {
        [
            AlgorithmConfig::TwoStage(TwoStageConfig::default()),
            AlgorithmConfig::Optimization(OptimizationConfig::default()),
            AlgorithmConfig::Analytic(AnalyticConfig::default()),
            AlgorithmConfig::Kalman(KalmanConfig::default()),
        ]
    }

    /// The algorithm's name as in configs and tables.
    pub fn name(&self) -> &'static str {
        match self {
            AlgorithmConfig::TwoStage(_) => "two_stage",
            AlgorithmConfig::Optimization(_) => "optimization",
            AlgorithmConfig::Analytic(_) => "analytic",
            AlgorithmConfig::Kalman(_) => "kalman",
        }
    }

    /// The algorithm's stage names, indexed by [`crate::Marker::stage`].
    pub fn stages(&self) -> &'static [&'static str] {
        match self {
            AlgorithmConfig::TwoStage(_) => super::two_stage::STAGES,
            AlgorithmConfig::Optimization(_) => super::optimization::STAGES,
            AlgorithmConfig::Analytic(_) => super::analytic::STAGES,
            AlgorithmConfig::Kalman(_) => super::kalman::STAGES,
        }
    }

    /// Checks the parameters for a plant step of `dt` \[s\].
    pub fn validate(&self, dt: f64) -> Result<()> {
        match self {
            AlgorithmConfig::TwoStage(c) => c.validate(),
            AlgorithmConfig::Optimization(c) => c.validate(),
            AlgorithmConfig::Analytic(c) => c.validate(),
            AlgorithmConfig::Kalman(c) => c.validate(dt),
        }
    }

    /// The algorithm, ready to run at `site`.
    pub fn build(&self, site: &Site) -> Result<BoxedAlgorithm> {
        Ok(match self {
            AlgorithmConfig::TwoStage(c) => Box::new(TwoStage::new(site, c)?),
            AlgorithmConfig::Optimization(c) => Box::new(Optimization::new(site, c)?),
            AlgorithmConfig::Analytic(c) => Box::new(Analytic::new(site, c)?),
            AlgorithmConfig::Kalman(c) => Box::new(Kalman::new(site, c)?),
        })
    }
}
