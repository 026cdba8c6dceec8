//! The four algorithms by name, for configs and the Monte Carlo engine, and a scenario's
//! entry of one ([`AlgorithmSpec`]: an algorithm and the label its results go by).

use super::BoxedAlgorithm;
use super::analytic::{Analytic, AnalyticConfig};
use super::datasheet::Datasheet;
use super::kalman::{Kalman, KalmanConfig};
use super::optimization::{Optimization, OptimizationConfig};
use super::two_stage::{TwoStage, TwoStageConfig};
use crate::{AlignError, Result, Site};
use serde::de::{self, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// One algorithm with its parameters. In TOML, a table named after the algorithm:
/// `[two_stage]`, `[optimization]`, `[analytic]` or `[kalman]` (in a scenario, under
/// `[[algorithms]]`), every key optional (the defaults are the paper-calibrated ones).
///
/// ```
/// use gyroalign_align::{Algorithm, AlgorithmConfig, BetaRule, Datasheet, Site};
/// use gyroalign_platform::PlantConfig;
///
/// let plant = PlantConfig::default();
/// let (site, sheet) = (Site::from_plant(&plant), Datasheet::of(&plant, 600.0));
/// for (toml_text, name) in [
///     ("[two_stage]\ncoarse_exit_tilt_arcmin = 5.0", "two_stage"),
///     ("[optimization]\nbeta = \"fletcher_reeves\"\nwindow_s = 8.0", "optimization"),
///     ("[analytic]\nsolver = \"wahba\"", "analytic"),
///     ("[kalman]\ntwo_position = true", "kalman"),
/// ] {
///     let cfg: AlgorithmConfig = toml::from_str(toml_text).unwrap();
///     assert_eq!(cfg.name(), name);
///     cfg.validate(0.01).unwrap();
///     let mut alg = cfg.build(&site, &sheet).unwrap();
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

    /// The kinds of algorithm, as their TOML tables are named ([`Self::name`]).
    pub const KINDS: [&'static str; 4] = ["two_stage", "optimization", "analytic", "kalman"];

    /// The algorithm's kind, as its TOML table is named: `two_stage`, `optimization`,
    /// `analytic` or `kalman`. A scenario's results name an algorithm by its
    /// [`AlgorithmSpec::label`], which is this unless the entry gives one.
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

    /// The algorithm, ready to run at `site` with sensors as `sheet` tells them.
    pub fn build(&self, site: &Site, sheet: &Datasheet) -> Result<BoxedAlgorithm> {
        Ok(match self {
            AlgorithmConfig::TwoStage(c) => Box::new(TwoStage::new(site, c)?),
            AlgorithmConfig::Optimization(c) => Box::new(Optimization::new(site, c, sheet)?),
            AlgorithmConfig::Analytic(c) => Box::new(Analytic::new(site, c)?),
            AlgorithmConfig::Kalman(c) => Box::new(Kalman::new(site, c, sheet)?),
        })
    }
}

/// Longest [`AlgorithmSpec::label`] accepted.
pub const MAX_LABEL_LEN: usize = 64;

/// One entry of a scenario's `algorithms`: an algorithm with its parameters and the label
/// its results go by — the tables, summary.json's and the CSV files' `algorithm`, the trace
/// files' names, Python's keys. In TOML, an `[[algorithms]]` entry: an optional `label`
/// beside the algorithm's table (exactly one of them).
///
/// ```toml
/// [[algorithms]]
/// [algorithms.kalman]          # label "kalman", the kind's name
/// [[algorithms]]
/// label = "kalman_2pos"        # a second kalman needs a label of its own
/// [algorithms.kalman]
/// two_position = true
/// ```
///
/// A label is 1 to [`MAX_LABEL_LEN`] characters of `A-Z a-z 0-9 _ . -`, starting with a
/// letter, and unique within the scenario, ignoring case (labels name files); the
/// scenario's checks ([`crate::Campaign::new`]) refuse any other, naming
/// `algorithms[i].label`. An entry without a label writes none back, so a scenario
/// without labels reads and writes exactly as before labels existed.
///
/// ```
/// use gyroalign_align::{AlgorithmConfig, AlgorithmSpec, KalmanConfig};
///
/// #[derive(serde::Deserialize)]
/// struct File {
///     algorithms: Vec<AlgorithmSpec>,
/// }
/// let f: File = toml::from_str(
///     "[[algorithms]]\n[algorithms.kalman]\n\
///      [[algorithms]]\nlabel = \"kalman_2pos\"\n[algorithms.kalman]\ntwo_position = true",
/// )
/// .unwrap();
/// let labels: Vec<&str> = f.algorithms.iter().map(AlgorithmSpec::label).collect();
/// assert_eq!(labels, ["kalman", "kalman_2pos"]);
/// let two_position = KalmanConfig { two_position: true, ..KalmanConfig::default() };
/// assert_eq!(f.algorithms[1].config, AlgorithmConfig::Kalman(two_position));
/// // A label names files: letters, digits, `_`, `.`, `-` only.
/// let e = AlgorithmSpec::labelled("two position", f.algorithms[1].config.clone());
/// assert!(e.check_label().unwrap_err().to_string().starts_with("label = \"two position\": must be"));
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct AlgorithmSpec {
    /// The label; `None`: the kind's name ([`AlgorithmConfig::name`]). Read from TOML, a
    /// label equal to the kind's name is `None` (the same entry as without it).
    pub label: Option<String>,
    /// The algorithm and its parameters.
    pub config: AlgorithmConfig,
}

impl AlgorithmSpec {
    /// `config` without a label: it goes by its kind's name.
    pub fn new(config: AlgorithmConfig) -> Self {
        Self {
            label: None,
            config,
        }
    }

    /// `config` labelled `label` (checked with the scenario, or by [`Self::check_label`]).
    pub fn labelled(label: impl Into<String>, config: AlgorithmConfig) -> Self {
        Self {
            label: Some(label.into()),
            config,
        }
    }

    /// The label: the one given, or the kind's name.
    pub fn label(&self) -> &str {
        self.label.as_deref().unwrap_or(self.config.name())
    }

    /// Checks the label's form (`label = …: must be …`); uniqueness is the scenario's.
    pub fn check_label(&self) -> Result<()> {
        check_file_name(
            "label",
            self.label(),
            &['_', '.', '-'],
            "_, . and -",
            "labels name files and CSV cells",
        )
    }
}

/// `value`, which names files (an algorithm's label, a noise case's name), is 1 to
/// [`MAX_LABEL_LEN`] characters of ASCII letters, digits and `punct` (`listed` in words),
/// starting with a letter; else an error naming `field`, giving `why`.
pub(crate) fn check_file_name(
    field: &str,
    value: &str,
    punct: &[char],
    listed: &str,
    why: &str,
) -> Result<()> {
    let ok = (1..=MAX_LABEL_LEN).contains(&value.len())
        && value.starts_with(|c: char| c.is_ascii_alphabetic())
        && value
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || punct.contains(&c));
    if ok {
        return Ok(());
    }
    // A name far too long is shown in part.
    let shown: String = value.chars().take(MAX_LABEL_LEN + 1).collect();
    let value = if shown.len() < value.len() {
        format!("{shown:?}… ({} characters)", value.chars().count())
    } else {
        format!("{value:?}")
    };
    Err(AlignError::invalid(
        field,
        value,
        format!(
            "must be 1 to {MAX_LABEL_LEN} characters of A-Z, a-z, 0-9, {listed}, starting with a letter ({why})"
        ),
    ))
}

impl From<AlgorithmConfig> for AlgorithmSpec {
    fn from(config: AlgorithmConfig) -> Self {
        Self::new(config)
    }
}

impl Serialize for AlgorithmSpec {
    /// A map: `label` when it is not the kind's name, then the algorithm's table, as
    /// [`AlgorithmConfig`] writes it.
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let label = self.label.as_deref().filter(|l| *l != self.config.name());
        let mut m = s.serialize_map(Some(1 + usize::from(label.is_some())))?;
        if let Some(l) = label {
            m.serialize_entry("label", l)?;
        }
        let name = self.config.name();
        match &self.config {
            AlgorithmConfig::TwoStage(c) => m.serialize_entry(name, c)?,
            AlgorithmConfig::Optimization(c) => m.serialize_entry(name, c)?,
            AlgorithmConfig::Analytic(c) => m.serialize_entry(name, c)?,
            AlgorithmConfig::Kalman(c) => m.serialize_entry(name, c)?,
        }
        m.end()
    }
}

/// The keys of an `[[algorithms]]` entry: `label` and the kinds.
const SPEC_KEYS: [&str; 5] = ["label", "two_stage", "optimization", "analytic", "kalman"];

/// A key of an `[[algorithms]]` entry, read as an identifier: an unknown one is refused
/// as the key is read, so that its error's path is the entry's (as a derived struct's).
enum SpecKey {
    Label,
    Kind(&'static str),
}

impl<'de> Deserialize<'de> for SpecKey {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct KeyVisitor;
        impl Visitor<'_> for KeyVisitor {
            type Value = SpecKey;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("`label` or an algorithm's table")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<SpecKey, E> {
                if v == "label" {
                    return Ok(SpecKey::Label);
                }
                AlgorithmConfig::KINDS
                    .into_iter()
                    .find(|k| *k == v)
                    .map(SpecKey::Kind)
                    .ok_or_else(|| E::unknown_field(v, &SPEC_KEYS))
            }
        }
        d.deserialize_identifier(KeyVisitor)
    }
}

/// Reads an `[[algorithms]]` entry key by key: every value through its own type, so that
/// an error names its key path (`algorithms[1].kalman.update_s`).
struct SpecVisitor;

impl<'de> Visitor<'de> for SpecVisitor {
    type Value = AlgorithmSpec;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("an algorithm entry: an optional `label` and one table of two_stage, optimization, analytic or kalman")
    }

    fn visit_map<A: MapAccess<'de>>(
        self,
        mut map: A,
    ) -> std::result::Result<AlgorithmSpec, A::Error> {
        let mut label: Option<String> = None;
        let mut config: Option<AlgorithmConfig> = None;
        while let Some(key) = map.next_key::<SpecKey>()? {
            match key {
                SpecKey::Label if label.is_some() => {
                    return Err(de::Error::duplicate_field("label"));
                }
                SpecKey::Label => label = Some(map.next_value()?),
                SpecKey::Kind(kind) => {
                    if let Some(first) = &config {
                        return Err(de::Error::custom(format!(
                            "holds two algorithms, {} and {kind}: must hold one (one [[algorithms]] entry per algorithm)",
                            first.name()
                        )));
                    }
                    config = Some(match kind {
                        "two_stage" => AlgorithmConfig::TwoStage(map.next_value()?),
                        "optimization" => AlgorithmConfig::Optimization(map.next_value()?),
                        "analytic" => AlgorithmConfig::Analytic(map.next_value()?),
                        "kalman" => AlgorithmConfig::Kalman(map.next_value()?),
                        other => return Err(de::Error::unknown_field(other, &SPEC_KEYS)),
                    });
                }
            }
        }
        let config = config.ok_or_else(|| {
            de::Error::custom(
                "holds no algorithm: must hold one table of two_stage, optimization, analytic or kalman (e.g. [algorithms.kalman] after [[algorithms]])",
            )
        })?;
        let label = label.filter(|l| l != config.name());
        Ok(AlgorithmSpec { label, config })
    }
}

impl<'de> Deserialize<'de> for AlgorithmSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_map(SpecVisitor)
    }
}
