//! A Monte Carlo scenario: site, initial errors, sensors, plant, noise cases, algorithms,
//! run length, tolerance — a TOML file or a preset.
//!
//! ```toml
//! name = "paper"
//! runs = 100                 # per noise case and algorithm
//! duration_s = 600.0
//! [plant]                    # gyroalign_platform::PlantConfig: dt, site, base, errors …
//! dt_s = 0.01
//!
//! [[noise_cases]]            # each replaces the gyro and accelerometer noise of [plant]
//! name = "white"
//! gyro = { arw_deg_per_sqrt_h = 1.0e-3 }
//! accel = { vrw_m_per_s_per_sqrt_h = 1.0e-3 }
//! [[algorithms]]
//! [algorithms.two_stage]     # or optimization, analytic, kalman, with their parameters
//! [[algorithms]]
//! label = "kalman_2pos"      # what results call it (default: the kind, "kalman")
//! [algorithms.kalman]
//! two_position = true
//! ```
//!
//! Unknown keys are errors (every table is `deny_unknown_fields`); [`crate::Campaign::new`]
//! range-checks every value, once, naming it by its TOML path. The whole schema: the
//! README's scenario section and `montecarlo --print-preset`.

use crate::error::{AlignError, Result};
use crate::{AlgorithmConfig, AlgorithmSpec, CAROUSEL_RATE_DEG_PER_S};
use gyroalign_noise::{Color, NoiseModel};
use gyroalign_platform::PlantConfig;
use gyroalign_platform::check::positive;
use gyroalign_platform::sensor::{AccelNoiseConfig, GyroNoiseConfig};
use serde::{Deserialize, Serialize};

/// One noise case: the random part of all six sensors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseCase {
    /// Name, as in the tables ("none", "white", …).
    pub name: String,
    /// Gyro noise (each axis).
    #[serde(default)]
    pub gyro: GyroNoiseConfig,
    /// Accelerometer noise (each axis).
    #[serde(default)]
    pub accel: AccelNoiseConfig,
}

/// A whole Monte Carlo campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// Name (used in the default output folder).
    pub name: String,
    /// Campaign seed: run `r` of noise case `c` draws from the stream `(seed, c·runs + r)`.
    pub seed: u64,
    /// Runs per noise case and algorithm.
    pub runs: usize,
    /// Length of each run \[s\].
    pub duration_s: f64,
    /// Settling band ± \[arcmin\].
    pub tolerance_arcmin: f64,
    /// Keep the whole trajectory of the first this many runs of each case and algorithm.
    pub trace_runs: usize,
    /// Plant, sensors (their noise is replaced by each case's), site, initial errors.
    pub plant: PlantConfig,
    /// The noise cases, run one at a time. Empty: one case, the plant's own noise.
    pub noise_cases: Vec<NoiseCase>,
    /// The algorithms compared, each with its label ([`AlgorithmSpec`]).
    pub algorithms: Vec<AlgorithmSpec>,
    /// In a file only: the scenario this one is based on, a preset name or a path to a
    /// scenario file (its own base followed too); omitted keys take its values, table by
    /// table. Without it the base is the default preset, `paper`. Resolved as read.
    #[serde(skip_serializing)]
    pub extends: Option<String>,
}

impl Default for Scenario {
    fn default() -> Self {
        paper()
    }
}

/// Largest number of runs per group accepted (the job index must fit comfortably).
pub const MAX_RUNS: usize = 1 << 32;

/// Largest seed accepted: a TOML integer is a signed 64-bit one, and a scenario must read
/// back from its TOML (a campaign folder keeps it so).
pub const MAX_SEED: u64 = i64::MAX as u64;

/// Largest number of plant steps per run accepted (10⁸: 11.6 days at 100 Hz).
pub const MAX_STEPS: usize = 100_000_000;

/// The preset names, for `--preset` and the error that lists them.
pub const PRESETS: [&str; 3] = ["paper", "navigation_grade", "paper_matched"];

/// A preset by name.
pub fn preset(name: &str) -> Result<Scenario> {
    match name {
        "paper" => Ok(paper()),
        "navigation_grade" => Ok(navigation_grade()),
        "paper_matched" => Ok(paper_matched()),
        other => Err(AlignError::invalid(
            "preset",
            other,
            format!("must be one of: {}", PRESETS.join(", ")),
        )),
    }
}

/// The levels of the paper preset's noise cases: the Allan deviation at τ = 1 s of each
/// colour on each sensor, gyro \[°/h\] and accelerometer \[m/s²\]. The paper says its noises
/// do not exceed 10⁻³ °/h and 10⁻⁵ m/s², red ten times the others ("0.1 … for the others,
/// 1 for red"): red at those maxima, the others a tenth of them.
pub const PAPER_LEVELS: [(Color, f64, f64); 5] = [
    (Color::White, 1e-4, 1e-6),
    (Color::Pink, 1e-4, 1e-6),
    (Color::Red, 1e-3, 1e-5),
    (Color::Blue, 1e-4, 1e-6),
    (Color::Violet, 1e-4, 1e-6),
];

/// The paper's experiment (the default job): 52° N, gravity 9.81 m/s² as in the paper,
/// initial errors pitch 3°, roll 2°, heading 1°, ±3′, 600 s at 100 Hz, calibrated sensors
/// (paper eq. 4: no systematic errors left), noise cases none, white, pink, red, blue,
/// violet at [`PAPER_LEVELS`], the two paper algorithms and our three (analytic, kalman,
/// carousel).
pub fn paper() -> Scenario {
    let mut plant = PlantConfig::default();
    plant.site.latitude_deg = 52.0;
    plant.site.gravity = gyroalign_platform::earth::GravityModel::Fixed(9.81);
    let fs = 1.0 / plant.dt_s;
    let mut cases = vec![NoiseCase {
        name: "none".into(),
        gyro: GyroNoiseConfig::default(),
        accel: AccelNoiseConfig::default(),
    }];
    for (color, gyro_deg_per_h, accel_m_per_s2) in PAPER_LEVELS {
        let g = NoiseModel::color_with_allan_deviation(
            color,
            gyro_deg_per_h * gyroalign_platform::units::DEG_PER_H,
            1.0,
            fs,
        )
        .expect("preset levels are valid");
        let a = NoiseModel::color_with_allan_deviation(color, accel_m_per_s2, 1.0, fs)
            .expect("preset levels are valid");
        cases.push(NoiseCase {
            name: color.name().into(),
            gyro: GyroNoiseConfig::from_model(&g),
            accel: AccelNoiseConfig::from_model(&a),
        });
    }
    Scenario {
        name: "paper".into(),
        seed: 2022,
        runs: 100,
        duration_s: 600.0,
        tolerance_arcmin: 3.0,
        trace_runs: 0,
        plant,
        noise_cases: cases,
        // The paper's experiment runs the paper's criterion.
        algorithms: AlgorithmConfig::defaults()
            .into_iter()
            .map(|a| match a {
                AlgorithmConfig::Optimization(o) => {
                    AlgorithmConfig::Optimization(crate::OptimizationConfig {
                        criterion: crate::algorithms::optimization::Criterion::Paper,
                        ..o
                    })
                }
                other => other,
            })
            .map(AlgorithmSpec::new)
            .chain([carousel()])
            .collect(),
        extends: None,
    }
}

/// The default job's `carousel` row: the Kalman filter turning the platform about its
/// vertical at [`CAROUSEL_RATE_DEG_PER_S`] (the rate chosen in `docs/carousel.md`).
pub fn carousel() -> AlgorithmSpec {
    AlgorithmSpec::labelled(
        "carousel",
        AlgorithmConfig::Kalman(crate::KalmanConfig {
            carousel_rate_deg_per_s: CAROUSEL_RATE_DEG_PER_S,
            ..crate::KalmanConfig::default()
        }),
    )
}

/// A navigation-grade platform (FOG and vibrating-string accelerometers, typical
/// datasheet values) with every error term at once, one case, the default job's algorithms.
pub fn navigation_grade() -> Scenario {
    let mut s = paper();
    s.name = "navigation_grade".into();
    s.plant.site.gravity = gyroalign_platform::earth::GravityModel::Wgs84;
    let g = &mut s.plant.gyro;
    g.scale_factor_sigma_ppm = 10.0;
    g.turn_on_bias_sigma_deg_per_h = 0.005;
    g.noise = GyroNoiseConfig {
        arw_deg_per_sqrt_h: 0.002,
        bias_instability_deg_per_h: 0.003,
        rrw_deg_per_h_per_sqrt_h: 0.001,
        angle_quantization_arcsec: 0.05,
        ..GyroNoiseConfig::default()
    };
    let a = &mut s.plant.accel;
    a.scale_factor_sigma_ppm = 20.0;
    a.turn_on_bias_sigma_ug = 30.0;
    a.noise = AccelNoiseConfig {
        vrw_m_per_s_per_sqrt_h: 0.005,
        bias_instability_ug: 5.0,
        ..AccelNoiseConfig::default()
    };
    s.plant.gimbal.angle_sensor.noise_arcsec = 1.0;
    s.noise_cases = vec![NoiseCase {
        name: "navigation_grade".into(),
        gyro: s.plant.gyro.noise.clone(),
        accel: s.plant.accel.noise.clone(),
    }];
    // A datasheet to weight by: the weighted criterion (`OptimizationConfig`'s default).
    for a in &mut s.algorithms {
        if let AlgorithmConfig::Optimization(o) = &mut a.config {
            o.criterion = crate::algorithms::optimization::Criterion::Weighted;
        }
    }
    s
}

/// The scale on each colour's noise case of [`paper`] (every level of its gyro and
/// accelerometer noise alike) at which the two-stage algorithm's heading steady-state std
/// equals the paper's Table 3 value, to 3 significant digits: solved with the study engine
/// (`studies/paper_matched_*.toml`, 100 runs, seed 2022, settling band widened to ±600′);
/// the method, the 95 % intervals and what they say: `docs/paper_matched.md`.
pub const PAPER_MATCHED_SCALES: [(Color, f64); 5] = [
    (Color::White, 39.7),
    (Color::Pink, 11.3),
    (Color::Red, 1.26),
    (Color::Blue, 444.0),
    (Color::Violet, 9580.0),
];

/// The paper's experiment ([`paper`]) with each colour's noise case scaled by its
/// [`PAPER_MATCHED_SCALES`] entry: the levels at which our two-stage heading scatters in
/// steady state as much as the paper's Table 3 says.
pub fn paper_matched() -> Scenario {
    let mut s = paper();
    s.name = "paper_matched".into();
    for case in &mut s.noise_cases {
        if let Some((_, k)) = PAPER_MATCHED_SCALES
            .iter()
            .find(|(c, _)| c.name() == case.name)
        {
            case.gyro = case.gyro.scaled(*k);
            case.accel = case.accel.scaled(*k);
        }
    }
    s
}

/// `over` merged into `base` key by key: tables recursively, anything else replaced.
fn deep_merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => deep_merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// A TOML error as the user reads it: where (line, column), which key (its path, when
/// known), what.
fn config_error(text: &str, e: &toml::de::Error, path: &str) -> AlignError {
    let at = e.span().map_or(String::new(), |sp| {
        let before = &text[..sp.start.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        format!("line {line}, column {col}: ")
    });
    // An unknown key's path ends in the key itself, which the message names: its table's.
    let path = if e.message().starts_with("unknown field") {
        path.rsplit_once('.').map_or("", |(table, _)| table)
    } else {
        path
    };
    let key = if path.is_empty() || path == "." {
        String::new()
    } else {
        format!("{path}: ")
    };
    AlignError::Config(crate::error::clip(
        &format!("{at}{key}{}", e.message()),
        400,
    ))
}

impl Scenario {
    /// Reads a scenario from TOML; unknown keys and type errors are reported by the TOML
    /// parser with their line. Values are range-checked once, as the scenario becomes a
    /// [`crate::Campaign`].
    pub fn from_toml(text: &str) -> Result<Self> {
        match Self::from_toml_within(text, 0)? {
            (s, None) => Ok(s),
            (_, Some(_)) => Err(AlignError::Config(
                "study: this file is a study (it has a [study] table): run it with `montecarlo study FILE` or pyalign.study(text)".into(),
            )),
        }
    }

    /// A study file: its base scenario (the file without its `[study]` table, read as
    /// [`Self::from_toml`] reads a scenario) and that table, if it has one.
    pub(crate) fn from_study_toml(text: &str) -> Result<(Self, Option<toml::Table>)> {
        Self::from_toml_within(text, 0)
    }

    /// [`Self::from_study_toml`] `depth` bases deep (a chain of `extends` stops at 8; a base
    /// must be a scenario, not a study).
    fn from_toml_within(text: &str, depth: usize) -> Result<(Self, Option<toml::Table>)> {
        // Typed first, against the text: type errors and unknown keys with line and path.
        let mut doc = toml::de::DeTable::parse(text).map_err(|e| config_error(text, &e, ""))?;
        // (Keys compare by their text only, not their span.)
        let study_key = toml::Spanned::new(0..0, std::borrow::Cow::Borrowed("study"));
        doc.get_mut().remove(&study_key);
        let typed: Scenario = serde_path_to_error::deserialize(toml::de::Deserializer::from(doc))
            .map_err(|e| {
            let path = e.path().to_string();
            config_error(text, e.inner(), &path)
        })?;

        let base = match typed.extends.as_deref() {
            None => paper(),
            Some(_) if depth >= 8 => {
                return Err(AlignError::invalid(
                    "extends",
                    "a chain of 8 bases",
                    "must end within 8 files (is it a cycle?)",
                ));
            }
            Some(name) if PRESETS.contains(&name) => preset(name)?,
            Some(path) => {
                let base_text = std::fs::read_to_string(path).map_err(|e| {
                    AlignError::invalid(
                        "extends",
                        format!("{path:?}"),
                        format!(
                            "must be a preset ({}) or a readable scenario file: {e}",
                            PRESETS.join(", ")
                        ),
                    )
                })?;
                match Self::from_toml_within(&base_text, depth + 1) {
                    Ok((base, None)) => base,
                    Ok((_, Some(_))) => Err(AlignError::invalid(
                        "extends",
                        format!("{path:?}"),
                        "is a study (it has a [study] table); a base must be a scenario",
                    ))?,
                    Err(e) => Err(AlignError::Config(format!("extends = {path:?}: {e}")))?,
                }
            }
        };
        // Then key by key over the base: a table the file gives in part keeps the base's
        // other keys (arrays, such as noise_cases and algorithms, are replaced whole).
        let mut over: toml::Table = toml::from_str(text).map_err(|e| config_error(text, &e, ""))?;
        let study = match over.remove("study") {
            None => None,
            Some(toml::Value::Table(t)) => Some(t),
            Some(other) => Err(AlignError::invalid(
                "study",
                crate::error::clip(&other.to_string(), 80),
                "must be a table ([study] with kind = \"sweep\", \"solve\" or \"budget\")",
            ))?,
        };
        let mut merged = base.to_table();
        deep_merge(&mut merged, over);
        merged.remove("extends");
        let scenario = toml::Value::Table(merged)
            .try_into()
            .map_err(|e: toml::de::Error| {
                AlignError::Config(crate::error::clip(e.message(), 400))
            })?;
        Ok((scenario, study))
    }

    /// The scenario as TOML (what `--print-preset` prints; reads back to the same
    /// scenario).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serialises")
    }

    /// The scenario as its TOML tree (what [`to_toml`](Self::to_toml) writes, read back):
    /// for edits by key path (`extends`, study points, Python's dicts).
    pub fn to_table(&self) -> toml::Table {
        toml::from_str(&self.to_toml()).expect("a scenario's TOML reads back")
    }

    /// The plant config of noise case `i` (its noise on the sensors).
    pub fn plant_for_case(&self, i: usize) -> PlantConfig {
        let mut p = self.plant.clone();
        if let Some(c) = self.noise_cases.get(i) {
            p.gyro.noise = c.gyro.clone();
            p.accel.noise = c.accel.clone();
        }
        p
    }

    /// The case names (one, "plant", when `noise_cases` is empty).
    pub fn case_names(&self) -> Vec<String> {
        if self.noise_cases.is_empty() {
            vec!["plant".into()]
        } else {
            self.noise_cases.iter().map(|c| c.name.clone()).collect()
        }
    }

    /// Steps per run.
    pub fn steps(&self) -> usize {
        (self.duration_s / self.plant.dt_s).round() as usize
    }

    /// Noise case names: well-formed, as they name trace files
    /// (`traces/<case>-<label>-<run>.csv`: without `-` in the case, the first `-` ends it, so
    /// no two groups share a file), and unique ignoring case (some file systems do).
    pub(crate) fn check_case_names(&self) -> Result<()> {
        // Lower-cased name → the first case of it.
        let mut seen = std::collections::HashMap::new();
        for (i, c) in self.noise_cases.iter().enumerate() {
            let field = format!("noise_cases[{i}].name");
            crate::algorithms::check_file_name(
                &field,
                &c.name,
                &['_', '.'],
                "_ and .",
                "case names name trace files, in which - ends them",
            )?;
            if let Some(j) = seen.insert(c.name.to_ascii_lowercase(), i) {
                return Err(AlignError::invalid(
                    field,
                    format!("{:?}", c.name),
                    format!(
                        "must be unique (ignoring case): noise_cases[{j}] is already {:?}",
                        self.noise_cases[j].name
                    ),
                ));
            }
        }
        Ok(())
    }

    /// At least one algorithm, each config valid and each label well-formed and unique,
    /// ignoring case (under `algorithms[i]`).
    pub(crate) fn check_algorithms(&self) -> Result<()> {
        if self.algorithms.is_empty() {
            return Err(AlignError::invalid(
                "algorithms",
                "[]",
                "must list at least one algorithm",
            ));
        }
        // Lower-cased label → the first entry of it: labels name files, and some file
        // systems ignore case.
        let mut seen: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
        for (i, a) in self.algorithms.iter().enumerate() {
            let at = |e: AlignError| e.at(&format!("algorithms[{i}]"));
            a.check_label().map_err(at)?;
            if let Some(&j) = seen.get(&a.label().to_ascii_lowercase()) {
                let value = match a.label {
                    Some(_) => format!("{:?}", a.label()),
                    None => format!("{:?} (no label: the kind's name)", a.label()),
                };
                return Err(AlignError::invalid(
                    format!("algorithms[{i}].label"),
                    value,
                    format!(
                        "must be unique (ignoring case): algorithms[{j}] is already {:?}; give one of them a label = \"...\" of its own",
                        self.algorithms[j].label()
                    ),
                ));
            }
            seen.insert(a.label().to_ascii_lowercase(), i);
            a.config.validate(self.plant.dt_s).map_err(at)?;
        }
        Ok(())
    }

    /// The keys of the campaign itself: name, runs, duration, tolerance, traces.
    pub(crate) fn check_run_keys(&self) -> Result<()> {
        if self.name.is_empty() || self.name.contains(['/', '\\']) {
            return Err(AlignError::invalid(
                "name",
                format!("{:?}", self.name),
                "must be non-empty and contain no path separator",
            ));
        }
        if self.seed > MAX_SEED {
            return Err(AlignError::invalid(
                "seed",
                self.seed,
                format!("must be in 0..={MAX_SEED} (a TOML integer is signed 64-bit)"),
            ));
        }
        if self.runs == 0 || self.runs > MAX_RUNS {
            return Err(AlignError::invalid(
                "runs",
                self.runs,
                format!("must be in 1..={MAX_RUNS}"),
            ));
        }
        positive("duration_s", self.duration_s)?;
        positive("tolerance_arcmin", self.tolerance_arcmin)?;
        if self.trace_runs > self.runs {
            return Err(AlignError::invalid(
                "trace_runs",
                self.trace_runs,
                format!("must be <= runs = {}", self.runs),
            ));
        }
        Ok(())
    }

    /// The run length: a whole number of plant steps, at most [`MAX_STEPS`].
    pub(crate) fn check_steps(&self) -> Result<()> {
        let steps = self.duration_s / self.plant.dt_s;
        if steps > MAX_STEPS as f64 {
            return Err(AlignError::invalid(
                "duration_s",
                self.duration_s,
                format!(
                    "must be at most {MAX_STEPS} plant steps of plant.dt_s = {} s",
                    self.plant.dt_s
                ),
            ));
        }
        if steps < 1.0 || (steps - steps.round()).abs() > 1e-6 {
            return Err(AlignError::invalid(
                "duration_s",
                self.duration_s,
                format!(
                    "must be a whole number (>= 1) of plant.dt_s = {} s",
                    self.plant.dt_s
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid_and_round_trip_through_toml() {
        for name in PRESETS {
            let s = preset(name).unwrap();
            crate::Campaign::new(s.clone()).unwrap();
            let back = Scenario::from_toml(&s.to_toml()).unwrap();
            assert_eq!(back, s, "{name}");
        }
        let e = preset("moon").unwrap_err().to_string();
        assert_eq!(
            e,
            "preset = moon: must be one of: paper, navigation_grade, paper_matched"
        );
    }

    #[test]
    fn the_readme_example_is_a_valid_scenario() {
        let readme = include_str!("../../../../README.md");
        let start = readme
            .find("```toml\nname = \"my_sensors\"")
            .expect("the README example")
            + 8;
        let end = start + readme[start..].find("```").unwrap();
        let s = Scenario::from_toml(&readme[start..end]).unwrap();
        assert_eq!(
            (
                s.runs,
                s.trace_runs,
                s.noise_cases.len(),
                s.algorithms.len()
            ),
            (500, 2, 1, 2)
        );
    }

    #[test]
    fn paper_levels_are_allan_deviations_at_one_second() {
        let s = paper();
        let fs = 1.0 / s.plant.dt_s;
        for (case, (color, g, a)) in s.noise_cases[1..].iter().zip(PAPER_LEVELS) {
            assert_eq!(case.name, color.name());
            let gm = case.gyro.to_model();
            let got = gm.allan_variance(1.0, fs).sqrt() / gyroalign_platform::units::DEG_PER_H;
            assert!((got / g - 1.0).abs() < 1e-9, "{color} gyro {got}");
            let am = case.accel.to_model();
            assert!(
                (am.allan_variance(1.0, fs).sqrt() / a - 1.0).abs() < 1e-9,
                "{color} accel"
            );
        }
    }

    #[test]
    fn bad_values_are_named_by_their_path() {
        let cases: [(&str, &str); 9] = [
            ("runs = 0", "runs = 0: must be in 1..="),
            (
                "duration_s = -5.0",
                "duration_s = -5: must be finite and > 0",
            ),
            (
                "duration_s = 600.005",
                "duration_s = 600.005: must be a whole number",
            ),
            (
                "[plant]\ndt_s = 0.0",
                "plant.dt_s = 0: must be finite and > 0",
            ),
            (
                "[plant.site]\nlatitude_deg = 95.0",
                "plant.site.latitude_deg = 95",
            ),
            (
                "[plant.site]\nlatitude_deg = 85.0",
                "plant.site.latitude_deg = 85: two_stage needs gyrocompassing",
            ),
            (
                "duration_s = 1e12",
                "duration_s = 1000000000000: must be at most 100000000 plant steps",
            ),
            (
                "[[noise_cases]]\nname = \"w\"\ngyro = { arw_deg_per_sqrt_h = -1.0 }",
                "noise_cases[0].gyro.arw_deg_per_sqrt_h = -1: must be finite and >= 0",
            ),
            (
                "[[algorithms]]\n[algorithms.kalman]\nupdate_s = -1.0",
                "algorithms[0].kalman.update_s = -1: must be finite and > 0",
            ),
        ];
        for (toml_text, want) in cases {
            let e = Scenario::from_toml(toml_text)
                .and_then(crate::Campaign::new)
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(want), "{toml_text:?}: {e}");
        }
        let e = Scenario::from_toml("runz = 5").unwrap_err().to_string();
        assert!(e.contains("unknown field `runz`"), "{e}");
        let e = Scenario::from_toml("[plant.gyro.noise]\narw = 1.0")
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `arw`"), "{e}");
    }

    #[test]
    fn errors_name_the_key_path_and_bases_fill_what_a_file_omits() {
        for (text, want) in [
            (
                "[plant.gyro.noise]\narw_deg_per_sqrt_h = \"abc\"",
                "line 2, column 22: plant.gyro.noise.arw_deg_per_sqrt_h: invalid type: string \"abc\", expected f64",
            ),
            (
                "[[algorithms]]\n[algorithms.kalman]\nupdate_z = 1.0",
                "algorithms[0].kalman",
            ),
            ("runs = 1\nruns = 2", "line 2, column 1: duplicate key"),
        ] {
            let e = Scenario::from_toml(text).unwrap_err().to_string();
            assert!(e.contains(want), "{text:?}: {e}");
        }
        // A partial table keeps the base's other keys; `extends` picks the base.
        let s = Scenario::from_toml("[plant]\ndt_s = 0.02\nduration_s = 60.0").unwrap_err();
        assert!(s.to_string().contains("unknown field `duration_s`"), "{s}");
        let s = Scenario::from_toml("[plant]\ndt_s = 0.02").unwrap();
        assert_eq!(s.plant.dt_s, 0.02);
        assert_eq!(
            s.plant.site,
            paper().plant.site,
            "gravity 9.81 and 52° N kept"
        );
        let s = Scenario::from_toml("extends = \"navigation_grade\"\nruns = 7").unwrap();
        let mut want = navigation_grade();
        want.runs = 7;
        assert_eq!(s, want);
        let e = Scenario::from_toml("extends = \"/no/such.toml\"")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("extends = \"/no/such.toml\": must be a preset"),
            "{e}"
        );
    }
}
