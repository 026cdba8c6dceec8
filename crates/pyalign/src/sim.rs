//! Scenarios, single runs and Monte Carlo campaigns.

use crate::args;
use crate::error::{Error, Result, invalid};
use crate::memory;
use crate::toml_py;
use gyroalign_align::montecarlo::campaign::{available_memory, memory_estimate};
use gyroalign_align::montecarlo::scenario;
use gyroalign_align::{
    AlignError, Campaign, Job, MAX_RUNS, METRIC_COLUMNS, NoiseCase, RunRecord, TRACE_GROUPS, Trace,
    metric_row, summarize,
};
use gyroalign_noise::NoiseModel;
use gyroalign_platform::sensor::{AccelNoiseConfig, GyroNoiseConfig};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyMemoryError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

/// A Monte Carlo scenario: site, initial errors, sensors, plant, noise cases, algorithms,
/// run length and tolerance (a preset, or a TOML file as the montecarlo CLI reads).
///
/// Immutable: replace() returns a modified copy. Every constructor validates the scenario
/// (unknown TOML keys and out-of-range values raise ValueError naming the key by its path;
/// a campaign whose records would not fit in the memory available, MemoryError).
#[pyclass(frozen, eq, module = "pyalign._pyalign")]
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The validated campaign (a scenario is validated once, as it becomes one).
    campaign: Arc<Campaign>,
}

impl PartialEq for Scenario {
    fn eq(&self, other: &Self) -> bool {
        self.campaign.scenario() == other.campaign.scenario()
    }
}

impl Scenario {
    /// The validated campaign of this scenario.
    pub(crate) fn campaign(&self) -> &Campaign {
        &self.campaign
    }

    fn inner(&self) -> &scenario::Scenario {
        self.campaign.scenario()
    }
}

fn validated(s: scenario::Scenario) -> Result<Scenario> {
    // A copy, to tell the engine's memory refusal from its other refusals of `runs`.
    match Campaign::new(s.clone()) {
        Ok(c) => Ok(Scenario {
            campaign: Arc::new(c),
        }),
        Err(e) if is_memory_refusal(&e, &s) => {
            Err(Error::from(PyMemoryError::new_err(e.to_string())))
        }
        Err(e) => Err(Error::from(e)),
    }
}

/// Whether `e`, an error of `Campaign::new(s)`, is its refusal of a campaign whose records
/// would not fit in memory (a `runs` error while `runs` is in range and the records do need
/// more than is available).
fn is_memory_refusal(e: &AlignError, s: &scenario::Scenario) -> bool {
    matches!(e, AlignError::InvalidParameter { field, .. } if field == "runs")
        && (1..=MAX_RUNS).contains(&s.runs)
        && available_memory().is_some_and(|have| memory_estimate(s) > have)
}

/// A seed: an int in `[0, 2**63)` (what a scenario's TOML can hold).
pub(crate) fn seed_arg(obj: &Bound<'_, PyAny>, name: &str) -> Result<u64> {
    let v = args::int_arg(
        obj,
        name,
        0,
        gyroalign_align::MAX_SEED as i128,
        "must be an int in [0, 2**63)",
    )?;
    // In range by the check above.
    Ok(v as u64)
}

/// The items of a `cases` / `algorithms` argument, if given.
fn picks<'py>(
    obj: Option<&Bound<'py, PyAny>>,
    name: &str,
) -> Result<Option<Vec<Bound<'py, PyAny>>>> {
    let what = "a sequence of indices (int) or names (str)";
    obj.map(|o| args::items(o, name, what, args::MAX_ITEMS, |_, item| Ok(item)))
        .transpose()
}

/// Selects items of `all` (whose names are `names`) by index or name, in the order given.
fn select<T: Clone>(
    picks: &[Bound<'_, PyAny>],
    what: &str,
    names: &[String],
    all: &[T],
) -> Result<Vec<T>> {
    if picks.is_empty() {
        return Err(invalid(what, "[]", "must select at least one"));
    }
    picks
        .iter()
        .map(|p| args::index_or_name(p, what, names).map(|i| all[i].clone()))
        .collect()
}

#[pymethods]
impl Scenario {
    /// A built-in scenario: "paper" (the paper's experiment: 52° N, six noise cases none,
    /// white, pink, red, blue, violet, four algorithms, 100 runs of 600 s at 100 Hz) or
    /// "navigation_grade" (every sensor error at once, one case).
    #[staticmethod]
    #[pyo3(signature = (name="paper"))]
    fn preset(#[pyo3(from_py_with = args::named::preset)] name: &'static str) -> Result<Self> {
        validated(scenario::preset(name)?)
    }

    /// A scenario from TOML text (the montecarlo CLI's --config format).
    #[staticmethod]
    fn from_toml(text: &Bound<'_, PyAny>) -> Result<Self> {
        let text = args::text(text, "text")?;
        validated(scenario::Scenario::from_toml(&text)?)
    }

    /// A scenario from a TOML file (str, bytes or os.PathLike). A missing or unreadable
    /// file raises the matching OSError; a path holding a NUL byte, ValueError.
    #[staticmethod]
    fn from_file(path: &Bound<'_, PyAny>) -> Result<Self> {
        let path = args::path(path, "path")?;
        let text = std::fs::read_to_string(&path).map_err(|e| {
            PyErr::from(std::io::Error::new(
                e.kind(),
                format!("path = {}: cannot read: {e}", path.display()),
            ))
        })?;
        scenario::Scenario::from_toml(&text)
            .map_err(|e| match e {
                AlignError::Config(m) => AlignError::Config(format!("{}: {m}", path.display())),
                other => other,
            })
            .map_err(Error::from)
            .and_then(validated)
    }

    /// The scenario as TOML (reads back to an equal scenario).
    fn to_toml(&self) -> String {
        self.inner().to_toml()
    }

    /// The scenario as a dict: its TOML document (tables → dicts, arrays → lists);
    /// from_dict reads it back to an equal scenario.
    fn to_dict<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        toml_py::table_to_py(py, &self.inner().to_table())
    }

    /// A scenario from a dict shaped as its TOML document (what to_dict gives), read as
    /// from_toml reads the text: unknown keys and bad values raise ValueError naming the
    /// key's path; a value that no TOML holds, TypeError.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> Result<Self> {
        let table = toml_py::table_from_py(d, "d")?;
        validated(toml_py::scenario_of(&table)?)
    }

    /// A validated copy with every number the dotted path addresses set to value: the
    /// studies' parameter paths ("plant.site.latitude_deg", "noise_cases.*.gyro.
    /// arw_deg_per_sqrt_h", "algorithms.kalman.update_s", a last segment "scale" to
    /// multiply a noise case's levels). A path that addresses no number raises ValueError
    /// naming it and what is there.
    fn set(&self, path: &Bound<'_, PyAny>, value: &Bound<'_, PyAny>) -> Result<Self> {
        let path = args::text(path, "path")?;
        let value = args::float(value, "value")?;
        let mut table = self.inner().to_table();
        toml_py::set_path(&mut table, &path, value)?;
        validated(toml_py::scenario_of(&table)?)
    }

    /// A validated copy with the noise case `name` made of SI noise models (gyro in rad/s,
    /// accelerometer in m/s²; e.g. `identify(...).model`; None: that sensor noiseless):
    /// it replaces the case of that name, or is added after the others. Run it alone with
    /// `.replace(cases=[name])`.
    #[pyo3(signature = (name, gyro=None, accel=None))]
    fn with_noise_case(
        &self,
        name: &Bound<'_, PyAny>,
        gyro: Option<&Bound<'_, PyAny>>,
        accel: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        let name = args::text(name, "name")?;
        let model = |obj: Option<&Bound<'_, PyAny>>, what: &str| -> Result<NoiseModel> {
            match obj.filter(|o| !o.is_none()) {
                None => Ok(NoiseModel::none()),
                Some(o) => Ok(o
                    .cast::<crate::noise::NoiseModel>()
                    .map_err(|_| args::wrong_type(o, what, "a pyalign.NoiseModel or None"))?
                    .get()
                    .inner
                    .clone()),
            }
        };
        let case = NoiseCase {
            name,
            gyro: GyroNoiseConfig::from_model(&model(gyro, "gyro")?),
            accel: AccelNoiseConfig::from_model(&model(accel, "accel")?),
        };
        let mut s = self.inner().clone();
        match s.noise_cases.iter_mut().find(|c| c.name == case.name) {
            Some(c) => *c = case,
            None => s.noise_cases.push(case),
        }
        validated(s)
    }

    /// Pickling (multiprocessing, joblib, dask): through the TOML text, which reads back
    /// to an equal scenario.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> Result<(Bound<'py, PyAny>, (String,))> {
        let from_toml = slf.get_type().getattr("from_toml")?;
        Ok((from_toml, (slf.get().inner().to_toml(),)))
    }

    /// A validated copy with the given fields replaced.
    ///
    /// cases / algorithms: the noise cases / algorithms to keep, each by index or name
    /// (an algorithm's label), in the order given. Other arguments: as the TOML keys of
    /// the same name (duration_s [s], tolerance_arcmin [arcmin]).
    #[pyo3(signature = (*, name=None, seed=None, runs=None, duration_s=None, tolerance_arcmin=None, trace_runs=None, cases=None, algorithms=None))]
    #[allow(clippy::too_many_arguments)]
    fn replace(
        &self,
        name: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        runs: Option<&Bound<'_, PyAny>>,
        duration_s: Option<&Bound<'_, PyAny>>,
        tolerance_arcmin: Option<&Bound<'_, PyAny>>,
        trace_runs: Option<&Bound<'_, PyAny>>,
        cases: Option<&Bound<'_, PyAny>>,
        algorithms: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        let mut s = self.inner().clone();
        if let Some(n) = name {
            s.name = args::text(n, "name")?;
        }
        if let Some(v) = seed {
            s.seed = seed_arg(v, "seed")?;
        }
        let allowed_runs = format!("must be an int in [1, {MAX_RUNS}]");
        if let Some(v) = runs {
            s.runs = args::usize_arg(v, "runs", 1, MAX_RUNS, &allowed_runs)?;
        }
        if let Some(v) = duration_s {
            s.duration_s = args::float(v, "duration_s")?;
        }
        if let Some(v) = tolerance_arcmin {
            s.tolerance_arcmin = args::float(v, "tolerance_arcmin")?;
        }
        if let Some(v) = trace_runs {
            s.trace_runs =
                args::usize_arg(v, "trace_runs", 0, MAX_RUNS, "must be an int in [0, runs]")?;
        }
        if let Some(picks) = picks(cases, "cases")? {
            let names = s.case_names();
            if s.noise_cases.is_empty() {
                // The one implicit case ("plant"): only it can be chosen.
                select(&picks, "cases", &names, &names)?;
            } else {
                s.noise_cases = select(&picks, "cases", &names, &s.noise_cases)?;
            }
        }
        if let Some(picks) = picks(algorithms, "algorithms")? {
            let names: Vec<String> = s.algorithms.iter().map(|a| a.label().to_string()).collect();
            s.algorithms = select(&picks, "algorithms", &names, &s.algorithms)?;
        }
        validated(s)
    }

    /// Scenario name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner().name
    }

    /// Campaign seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner().seed
    }

    /// Runs per noise case and algorithm.
    #[getter]
    fn runs(&self) -> usize {
        self.inner().runs
    }

    /// Length of each run [s].
    #[getter]
    fn duration_s(&self) -> f64 {
        self.inner().duration_s
    }

    /// Settling band ± [arcmin].
    #[getter]
    fn tolerance_arcmin(&self) -> f64 {
        self.inner().tolerance_arcmin
    }

    /// Whole trajectories are kept for the first this many runs of each case and algorithm.
    #[getter]
    fn trace_runs(&self) -> usize {
        self.inner().trace_runs
    }

    /// Plant time step [s].
    #[getter]
    fn dt_s(&self) -> f64 {
        self.inner().plant.dt_s
    }

    /// Steps per run (duration_s / dt_s).
    #[getter]
    fn steps(&self) -> usize {
        self.inner().steps()
    }

    /// Noise case names, in order ("plant" alone when the scenario lists none).
    #[getter]
    fn case_names(&self) -> Vec<String> {
        self.inner().case_names()
    }

    /// Algorithm labels, in order: what results call each (by default its kind's name,
    /// "two_stage", "optimization", "analytic", "kalman"; `label` in its TOML entry).
    #[getter]
    fn algorithm_names(&self) -> Vec<String> {
        self.inner()
            .algorithms
            .iter()
            .map(|a| a.label().to_string())
            .collect()
    }

    /// Number of jobs: cases × algorithms × runs.
    #[getter]
    fn jobs(&self) -> u64 {
        self.campaign.jobs()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, seed={}, runs={}, duration_s={}, cases={:?}, algorithms={:?})",
            self.inner().name,
            self.inner().seed,
            self.inner().runs,
            self.inner().duration_s,
            self.inner().case_names(),
            self.algorithm_names()
        )
    }
}

fn names(stages: &[&str]) -> Vec<String> {
    stages.iter().map(|n| n.to_string()).collect()
}

/// The metric columns of a run ([`METRIC_COLUMNS`], as in the CLI's runs.csv).
fn metric_columns(row: [Option<f64>; 16]) -> Vec<(String, Option<f64>)> {
    METRIC_COLUMNS
        .iter()
        .map(|k| k.to_string())
        .zip(row)
        .collect()
}

/// The time series of one alignment run, sampled every `every` plant steps (and at t = 0).
///
/// Arrays are read-only numpy arrays, one row per sample; (N, 3) arrays have the columns
/// x, y, z of the platform frame (error_arcmin: pitch, roll, heading; gimbal: outer,
/// middle, inner).
#[pyclass(frozen, module = "pyalign._pyalign")]
pub struct Trajectory {
    t: Py<PyArray1<f64>>,
    error_arcmin: Py<PyArray2<f64>>,
    pitch_arcmin: Py<PyArray1<f64>>,
    roll_arcmin: Py<PyArray1<f64>>,
    heading_arcmin: Py<PyArray1<f64>>,
    gyro: Py<PyArray2<f64>>,
    accel: Py<PyArray2<f64>>,
    gimbal: Py<PyArray2<f64>>,
    command: Py<PyArray2<f64>>,
    servo: Py<PyArray1<bool>>,
    stage: Py<PyArray1<u8>>,
    iteration: Py<PyArray1<u32>>,
    stage_names: Vec<String>,
    case: String,
    algorithm: String,
    run: usize,
    every: usize,
    metrics: Vec<(String, Option<f64>)>,
}

fn read_only<'py, T>(a: Bound<'py, T>) -> Result<Py<T>> {
    a.as_any().getattr("flags")?.setattr("writeable", false)?;
    Ok(a.unbind())
}

/// The columns of trace group `name` ([`TRACE_GROUPS`]).
fn group(name: &str) -> std::ops::Range<usize> {
    TRACE_GROUPS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, r)| r.clone())
        .expect("a trace group of the engine's list")
}

/// Trace group `name` (three columns) as an (N, 3) array.
fn rows3(py: Python<'_>, tr: &Trace, name: &str) -> Result<Py<PyArray2<f64>>> {
    let cols = group(name);
    let flat: Vec<f64> = tr
        .rows()
        .iter()
        .flat_map(|r| r[cols.clone()].to_vec())
        .collect();
    read_only(PyArray1::from_vec(py, flat).reshape([tr.len(), 3])?)
}

/// Column `i` of the trace rows, converted.
fn column<T: numpy::Element>(
    py: Python<'_>,
    tr: &Trace,
    i: usize,
    f: fn(f64) -> T,
) -> Result<Py<PyArray1<T>>> {
    read_only(PyArray1::from_vec(
        py,
        tr.rows().iter().map(|r| f(r[i])).collect(),
    ))
}

struct Labels {
    stage_names: Vec<String>,
    case: String,
    algorithm: String,
    run: usize,
    metrics: Vec<(String, Option<f64>)>,
}

fn trajectory(py: Python<'_>, tr: Trace, labels: Labels) -> Result<Trajectory> {
    let e = group("error_arcmin").start;
    let id = |v: f64| v;
    Ok(Trajectory {
        t: column(py, &tr, group("t").start, id)?,
        error_arcmin: rows3(py, &tr, "error_arcmin")?,
        pitch_arcmin: column(py, &tr, e, id)?,
        roll_arcmin: column(py, &tr, e + 1, id)?,
        heading_arcmin: column(py, &tr, e + 2, id)?,
        gyro: rows3(py, &tr, "gyro")?,
        accel: rows3(py, &tr, "accel")?,
        gimbal: rows3(py, &tr, "gimbal")?,
        command: rows3(py, &tr, "command")?,
        servo: column(py, &tr, group("servo").start, |v| v != 0.0)?,
        // Stage indices and iteration counters, stored exactly as f64.
        stage: column(py, &tr, group("stage").start, |v| v as u8)?,
        iteration: column(py, &tr, group("iteration").start, |v| v as u32)?,
        stage_names: labels.stage_names,
        case: labels.case,
        algorithm: labels.algorithm,
        run: labels.run,
        every: tr.every,
        metrics: labels.metrics,
    })
}

#[pymethods]
impl Trajectory {
    /// Time [s] (float64, shape (N,)).
    #[getter]
    fn t(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.t.clone_ref(py)
    }

    /// True misalignment (pitch, roll, heading) [arcmin] (float64, shape (N, 3)).
    #[getter]
    fn error_arcmin(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.error_arcmin.clone_ref(py)
    }

    /// Pitch error φ_E [arcmin] (float64, shape (N,)).
    #[getter]
    fn pitch_arcmin(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.pitch_arcmin.clone_ref(py)
    }

    /// Roll error φ_N [arcmin] (float64, shape (N,)).
    #[getter]
    fn roll_arcmin(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.roll_arcmin.clone_ref(py)
    }

    /// Heading error φ_U [arcmin] (float64, shape (N,)).
    #[getter]
    fn heading_arcmin(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.heading_arcmin.clone_ref(py)
    }

    /// Gyro outputs [rad/s] (float64, shape (N, 3); NaN at t = 0).
    #[getter]
    fn gyro(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.gyro.clone_ref(py)
    }

    /// Accelerometer outputs [m/s²] (float64, shape (N, 3); NaN at t = 0).
    #[getter]
    fn accel(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.accel.clone_ref(py)
    }

    /// Gimbal angle readings outer, middle, inner [rad] (float64, shape (N, 3); NaN at
    /// t = 0).
    #[getter]
    fn gimbal(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.gimbal.clone_ref(py)
    }

    /// The command sent after each sample: a platform rate [rad/s] where servo is False,
    /// gimbal angles [rad] where it is True (float64, shape (N, 3)).
    #[getter]
    fn command(&self, py: Python<'_>) -> Py<PyArray2<f64>> {
        self.command.clone_ref(py)
    }

    /// True where the command is a servo (gimbal angle) command (bool, shape (N,)).
    #[getter]
    fn servo(&self, py: Python<'_>) -> Py<PyArray1<bool>> {
        self.servo.clone_ref(py)
    }

    /// The algorithm's stage index, into stage_names (uint8, shape (N,)).
    #[getter]
    fn stage(&self, py: Python<'_>) -> Py<PyArray1<u8>> {
        self.stage.clone_ref(py)
    }

    /// The algorithm's iteration (optimization, analytic) or filter update (kalman)
    /// counter (uint32, shape (N,)).
    #[getter]
    fn iteration(&self, py: Python<'_>) -> Py<PyArray1<u32>> {
        self.iteration.clone_ref(py)
    }

    /// The algorithm's stage names, indexed by stage.
    #[getter]
    fn stage_names(&self) -> Vec<String> {
        self.stage_names.clone()
    }

    /// Noise case name.
    #[getter]
    fn case(&self) -> &str {
        &self.case
    }

    /// Algorithm name.
    #[getter]
    fn algorithm(&self) -> &str {
        &self.algorithm
    }

    /// Run index.
    #[getter]
    fn run(&self) -> usize {
        self.run
    }

    /// Plant steps per sample.
    #[getter]
    fn every(&self) -> usize {
        self.every
    }

    /// The run's metrics, keyed as the columns of the CLI's runs.csv: aligned_at_s [s] and,
    /// for each of pitch, roll, heading, {ch}_settle_s [s], {ch}_steady_mean_arcmin,
    /// {ch}_steady_std_arcmin, {ch}_final_arcmin, {ch}_reported_sigma_arcmin [arcmin];
    /// None where there is no value (never settled, no own estimate).
    #[getter]
    fn metrics<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in &self.metrics {
            d.set_item(k, *v)?;
        }
        Ok(d)
    }

    /// The arrays by attribute name (t, error_arcmin, pitch_arcmin, roll_arcmin,
    /// heading_arcmin, gyro, accel, gimbal, command, servo, stage, iteration).
    fn to_dict<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("t", self.t(py))?;
        d.set_item("error_arcmin", self.error_arcmin(py))?;
        d.set_item("pitch_arcmin", self.pitch_arcmin(py))?;
        d.set_item("roll_arcmin", self.roll_arcmin(py))?;
        d.set_item("heading_arcmin", self.heading_arcmin(py))?;
        d.set_item("gyro", self.gyro(py))?;
        d.set_item("accel", self.accel(py))?;
        d.set_item("gimbal", self.gimbal(py))?;
        d.set_item("command", self.command(py))?;
        d.set_item("servo", self.servo(py))?;
        d.set_item("stage", self.stage(py))?;
        d.set_item("iteration", self.iteration(py))?;
        Ok(d)
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Trajectory(case={:?}, algorithm={:?}, run={}, samples={}, every={})",
            self.case,
            self.algorithm,
            self.run,
            self.t.bind(py).len(),
            self.every
        )
    }
}

fn every_arg(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    Ok(args::usize_arg(
        obj,
        "every",
        1,
        usize::MAX >> 1,
        "must be an int >= 1",
    )?)
}

fn run_arg(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    Ok(args::usize_arg(
        obj,
        "run",
        0,
        MAX_RUNS - 1,
        "must be an int in [0, 2**32)",
    )?)
}

/// One run of one algorithm on one noise case → its Trajectory.
///
/// Exactly job (case, algorithm, run) of the scenario's Monte Carlo campaign: the same
/// random stream (seed, case, run), plant and algorithm, hence the same metrics as
/// montecarlo() reports for it, whatever `every` (which only thins the recorded samples).
///
/// case, algorithm: index or name (see Scenario.case_names, Scenario.algorithm_names: an
/// algorithm's label).
/// run: run index in [0, 2**32) (run r is the same whatever the scenario's runs).
/// every: record every this many plant steps (1: every step; the CLI's traces use 10).
/// A domain failure (gimbal lock) raises AlignmentError; a trajectory that would not fit
/// in the memory available (a long run, a small every), MemoryError before the run starts.
///
/// Ctrl-C (KeyboardInterrupt) stops the run within about a tenth of a second.
#[pyfunction]
#[pyo3(signature = (scenario, case, algorithm, run=0, every=1))]
pub fn simulate(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    case: &Bound<'_, PyAny>,
    algorithm: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = run_arg)] run: usize,
    #[pyo3(from_py_with = every_arg)] every: usize,
) -> Result<Trajectory> {
    let scenario = args::instance::<Scenario>(scenario, "scenario", "Scenario")?.get();
    let campaign = scenario.campaign();
    let s = campaign.scenario();
    let cases = s.case_names();
    let algs: Vec<String> = s.algorithms.iter().map(|a| a.label().to_string()).collect();
    let c = args::index_or_name(case, "case", &cases)?;
    let a = args::index_or_name(algorithm, "algorithm", &algs)?;
    let job = Job {
        case: c,
        run,
        algorithm: a,
    };
    memory::check_trajectory(campaign.steps(), every)?;
    let mut trace = Trace::every(every);
    let o = py.detach(|| {
        interruptible(|keep_going| campaign.run_one_until(job, Some(&mut trace), keep_going))
    })?;
    let labels = Labels {
        stage_names: names(s.algorithms[a].config.stages()),
        case: cases[c].clone(),
        algorithm: algs[a].clone(),
        run,
        metrics: metric_columns(metric_row(
            Some(&o.metrics),
            o.aligned_at,
            o.reported_sigma_arcmin,
        )),
    };
    trajectory(py, trace, labels)
}

/// How often a long run or campaign checks for Ctrl-C (each check takes the GIL a moment).
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(50);

/// Runs `work` (with the GIL released), handing it a `keep_going` that checks for Ctrl-C
/// (Python's signal handlers, taking the GIL) at most every [`SIGNAL_CHECK_INTERVAL`] and
/// says stop on a KeyboardInterrupt, which is then the result.
fn interruptible<T>(
    work: impl FnOnce(&mut dyn FnMut() -> bool) -> gyroalign_align::Result<T>,
) -> Result<T> {
    let mut last = Instant::now();
    let mut interrupt: Option<PyErr> = None;
    let out = work(&mut || {
        if last.elapsed() < SIGNAL_CHECK_INTERVAL {
            return true;
        }
        last = Instant::now();
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => true,
            Err(e) => {
                interrupt = Some(e);
                false
            }
        }
    });
    match interrupt {
        Some(e) => Err(Error::from(e)),
        None => Ok(out?),
    }
}

/// A numpy array of str (dtype "<U…") from Rust strings.
fn str_array<'py>(py: Python<'py>, v: Vec<String>) -> Result<Bound<'py, PyAny>> {
    let list = PyList::new(py, v)?;
    Ok(py.import("numpy")?.call_method1("array", (list, "str"))?)
}

/// The `threads` argument of the campaign functions: None, or a thread count.
pub(crate) fn threads_arg(threads: Option<&Bound<'_, PyAny>>) -> Result<Option<usize>> {
    threads
        .filter(|t| !t.is_none())
        .map(|t| args::usize_arg(t, "threads", 1, 4096, "must be None or an int in [1, 4096]"))
        .transpose()
}

/// A rayon pool of `threads` workers (None: one per core).
pub(crate) fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| {
            Error::from(PyRuntimeError::new_err(format!(
                "cannot start the worker threads: {e}"
            )))
        })
}

/// Runs a whole Monte Carlo campaign (every job of the scenario, in parallel, with the GIL
/// released) → dict:
///
/// "summary": the campaign summary (the CLI's summary.json as a dict: per case and
///     algorithm, per channel settle-time, steady-state and final-error statistics;
///     times in s, angles in arcmin).
/// "summary_csv": the CLI's summary.csv (its text: one row per case, algorithm, channel).
/// "tables": the text the CLI prints (the paper's Tables 2–5 beside ours).
/// "runs": the CLI's runs.csv as columns of numpy arrays, one entry per job in job order:
///     job, case_index, algorithm_index, run (int64), case, algorithm, failure (str; "" when
///     the run did not fail), aligned_at_s and per channel {ch}_settle_s [s],
///     {ch}_steady_mean_arcmin, {ch}_steady_std_arcmin, {ch}_final_arcmin,
///     {ch}_reported_sigma_arcmin [arcmin] (float64, NaN where there is no value).
/// "traces": the trajectories of the first scenario.trace_runs runs of each case and
///     algorithm (sampled every TRACE_EVERY steps), keyed "case-algorithm-run" like the
///     CLI's traces/ files.
///
/// threads: worker threads (None: one per core). The result does not depend on it.
///
/// A campaign whose result would not fit in the memory available raises MemoryError before
/// it starts. Ctrl-C (KeyboardInterrupt) stops the campaign as soon as the runs in
/// progress end (a tenth of a second for the paper's runs of 600 s).
///
/// progress: None, or a callable progress(done) called with the number of runs done (about
/// every 50 ms while the campaign runs, and once at the end with scenario.jobs); what it
/// raises stops the campaign. pyalign.montecarlo(progress=True) draws a bar with it.
#[pyfunction]
#[pyo3(signature = (scenario, threads=None, progress=None))]
pub fn montecarlo<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    threads: Option<&Bound<'py, PyAny>>,
    progress: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyDict>> {
    let scenario = args::instance::<Scenario>(scenario, "scenario", "Scenario")?.get();
    let threads = threads_arg(threads)?;
    let progress = progress
        .filter(|p| !p.is_none())
        .map(|p| {
            if p.is_callable() {
                Ok(p.clone().unbind())
            } else {
                Err(args::wrong_type(p, "progress", "None or a callable"))
            }
        })
        .transpose()?;
    let campaign = scenario.campaign();
    memory::check_campaign(campaign)?;
    let records =
        py.detach(|| run_jobs_reporting(campaign, 0..campaign.jobs(), threads, progress.as_ref()))?;
    campaign_result(py, campaign, records)
}

/// Runs the jobs `range` of `campaign` in parallel on a pool of `threads` workers (None: one
/// per core), on the engine the command line uses ([`Campaign::run_jobs_until`]: lockstep
/// groups, no worker waiting for another) → their records in job order. Call it with the
/// GIL released.
///
/// Ctrl-C: the work runs on a helper thread while this (the calling) thread takes the GIL
/// every [`SIGNAL_CHECK_INTERVAL`] to run Python's signal handlers (they run only on the
/// main thread, never inside the pool). On a KeyboardInterrupt the workers start no new
/// task and the interrupt is the result as soon as the tasks in progress end.
pub(crate) fn run_jobs_interruptible(
    campaign: &Campaign,
    range: Range<u64>,
    threads: Option<usize>,
) -> Result<Vec<RunRecord>> {
    run_jobs_reporting(campaign, range, threads, None)
}

/// [`run_jobs_interruptible`], calling `progress(done)` (if given) with the jobs done so far
/// whenever it checks for Ctrl-C, and once with them all at the end.
fn run_jobs_reporting(
    campaign: &Campaign,
    range: Range<u64>,
    threads: Option<usize>,
    progress: Option<&Py<PyAny>>,
) -> Result<Vec<RunRecord>> {
    let pool = thread_pool(threads)?;
    let stop = AtomicBool::new(false);
    let done = AtomicU64::new(0);
    let report = |n: u64| -> Result<()> {
        match progress {
            Some(p) => Python::attach(|py| p.call1(py, (n,)).map(drop).map_err(Error::from)),
            None => Ok(()),
        }
    };
    let (tx, rx) = mpsc::channel();
    let records = std::thread::scope(|scope| {
        scope.spawn(|| {
            let count = |n| {
                done.fetch_add(n, Ordering::Relaxed);
            };
            let records = pool.install(|| campaign.run_jobs_until(range.clone(), &stop, &count));
            // The receiver waits for this unless it returned on a panic of its own.
            let _ = tx.send(records);
        });
        loop {
            match rx.recv_timeout(SIGNAL_CHECK_INTERVAL) {
                Ok(records) => return Ok(records),
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    let checked = Python::attach(|py| py.check_signals())
                        .map_err(Error::from)
                        .and_then(|()| report(done.load(Ordering::Relaxed)));
                    if let Err(e) = checked {
                        stop.store(true, Ordering::Relaxed);
                        return Err(e);
                    }
                }
                Err(mpsc::RecvTimeoutError::Disconnected) => {
                    return Err(Error::from(PyRuntimeError::new_err(
                        "the campaign's worker thread stopped without its results",
                    )));
                }
            }
        }
    })?;
    report(done.load(Ordering::Relaxed))?;
    Ok(records)
}

/// The dict montecarlo() returns, from every record of `campaign` in job order (the
/// summary is computed with the GIL released).
pub(crate) fn campaign_result<'py>(
    py: Python<'py>,
    campaign: &Campaign,
    mut records: Vec<RunRecord>,
) -> Result<Bound<'py, PyDict>> {
    let (json, csv, tables) = py.detach(|| {
        let summary = summarize(campaign, &records);
        (
            summary.to_json(),
            summary.to_csv(),
            summary.paper_tables(campaign.scenario()),
        )
    });
    let s = campaign.scenario();
    let cases = s.case_names();
    let algs: Vec<String> = s.algorithms.iter().map(|a| a.label().to_string()).collect();

    let out = PyDict::new(py);
    out.set_item(
        "summary",
        py.import("json")?.call_method1("loads", (json,))?,
    )?;
    out.set_item("summary_csv", csv)?;
    out.set_item("tables", tables)?;

    let runs = PyDict::new(py);
    let ints = |f: &dyn Fn(&RunRecord) -> i64| {
        PyArray1::from_vec(py, records.iter().map(f).collect::<Vec<i64>>())
    };
    // Job indices and counts are far below i64::MAX.
    runs.set_item("job", ints(&|r| r.job as i64))?;
    runs.set_item("case_index", ints(&|r| r.case as i64))?;
    runs.set_item("algorithm_index", ints(&|r| r.algorithm as i64))?;
    runs.set_item("run", ints(&|r| r.run as i64))?;
    runs.set_item(
        "case",
        str_array(py, records.iter().map(|r| cases[r.case].clone()).collect())?,
    )?;
    runs.set_item(
        "algorithm",
        str_array(
            py,
            records.iter().map(|r| algs[r.algorithm].clone()).collect(),
        )?,
    )?;
    runs.set_item(
        "failure",
        str_array(
            py,
            records
                .iter()
                .map(|r| r.failure.clone().unwrap_or_default())
                .collect(),
        )?,
    )?;
    let table: Vec<[Option<f64>; 16]> = records.iter().map(RunRecord::metric_row).collect();
    for (j, key) in METRIC_COLUMNS.iter().enumerate() {
        let col: Vec<f64> = table.iter().map(|row| row[j].unwrap_or(f64::NAN)).collect();
        runs.set_item(key, PyArray1::from_vec(py, col))?;
    }
    out.set_item("runs", runs)?;

    let traces = PyDict::new(py);
    for (rec, row) in records.iter_mut().zip(table) {
        if let Some(tr) = rec.trace.take() {
            let key = format!("{}-{}-{}", cases[rec.case], algs[rec.algorithm], rec.run);
            let labels = Labels {
                stage_names: names(s.algorithms[rec.algorithm].config.stages()),
                case: cases[rec.case].clone(),
                algorithm: algs[rec.algorithm].clone(),
                run: rec.run,
                metrics: metric_columns(row),
            };
            traces.set_item(key, trajectory(py, tr, labels)?)?;
        }
    }
    out.set_item("traces", traces)?;
    Ok(out)
}
