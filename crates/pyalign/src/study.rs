//! `study`: a study file (a scenario plus a `[study]` table) run in memory, point by point,
//! with the GIL released and Ctrl-C honoured → its results as tidy columns.

use crate::args;
use crate::error::{Error, Result};
use crate::memory;
use crate::sim::{run_jobs_interruptible, seed_arg, threads_arg};
use gyroalign_align::{AlignError, Study};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// A CSV table (the CLI's study.csv, budget.csv) as columns: the `point` index as int64;
/// float64 arrays where every cell is a number or empty (NaN); object arrays of `True`,
/// `False` and `None` (empty) where every cell is `true`, `false` or empty (the
/// requirement's `requirement_met`, empty off its channel); str arrays otherwise.
fn columns<'py>(py: Python<'py>, csv_text: &str) -> Result<Bound<'py, PyDict>> {
    let mut r = csv::ReaderBuilder::new().from_reader(csv_text.as_bytes());
    let header: Vec<String> = r
        .headers()
        .map_err(|e| AlignError::Config(e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for row in r.records() {
        let row = row.map_err(|e| AlignError::Config(e.to_string()))?;
        for (col, cell) in cells.iter_mut().zip(row.iter()) {
            col.push(cell.to_string());
        }
    }
    let out = PyDict::new(py);
    let np = py.import("numpy")?;
    for (name, col) in header.iter().zip(cells) {
        if name == "point"
            && let Some(v) = col
                .iter()
                .map(|c| c.parse::<i64>().ok())
                .collect::<Option<_>>()
        {
            out.set_item(name, PyArray1::<i64>::from_vec(py, v))?;
            continue;
        }
        let flags: Option<Vec<Option<bool>>> = col
            .iter()
            .map(|c| match c.as_str() {
                "true" => Some(Some(true)),
                "false" => Some(Some(false)),
                "" => Some(None),
                _ => None,
            })
            .collect();
        if let Some(flags) = flags.filter(|f| f.iter().any(Option::is_some)) {
            let list = PyList::new(py, flags)?;
            out.set_item(name, np.call_method1("array", (list, "object"))?)?;
            continue;
        }
        let numbers: Option<Vec<f64>> = col
            .iter()
            .map(|c| {
                if c.is_empty() {
                    Some(f64::NAN)
                } else {
                    c.parse().ok()
                }
            })
            .collect();
        match numbers {
            Some(v) if !name.ends_with("_name") => out.set_item(name, PyArray1::from_vec(py, v))?,
            _ => {
                let list = PyList::new(py, col)?;
                out.set_item(name, np.call_method1("array", (list, "str"))?)?;
            }
        }
    }
    Ok(out)
}

/// Runs a study → dict (see `pyalign.study`): "kind", "parameters", "requirement",
/// "solution", "points" and "budget" (columns of numpy arrays: the CLI's study.csv and
/// budget.csv), "result" (study.json as a dict) and "tables" (what the CLI prints).
#[pyfunction]
#[pyo3(signature = (config, runs=None, seed=None, threads=None))]
pub fn study<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyAny>,
    runs: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    threads: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyDict>> {
    let text = args::text(config, "config")?;
    let threads = threads_arg(threads)?;
    let (mut base, table) = Study::parse(&text)?;
    if let Some(r) = runs.filter(|r| !r.is_none()) {
        base.runs = args::usize_arg(
            r,
            "runs",
            1,
            gyroalign_align::MAX_RUNS,
            "must be None or an int in [1, 2**32]",
        )?;
    }
    if let Some(s) = seed.filter(|s| !s.is_none()) {
        base.seed = seed_arg(s, "seed")?;
    }
    let study = Study::new(base, table)?;
    // A point's failure as Python sees it (the study only learns that it stopped).
    let mut failure: Option<Error> = None;
    let result = py.detach(|| {
        study.run(&mut |_, _, c| {
            let ran = memory::check_campaign(c)
                .and_then(|()| run_jobs_interruptible(c, 0..c.jobs(), threads));
            ran.map_err(|e| {
                failure = Some(e);
                AlignError::Folder(String::new())
            })
        })
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let result = result?;
    let json = py.import("json")?;
    let parsed = json.call_method1("loads", (result.to_json(),))?;
    let out = PyDict::new(py);
    out.set_item("kind", &result.kind)?;
    out.set_item("parameters", result.parameters.clone())?;
    for key in ["requirement", "solution"] {
        out.set_item(key, parsed.get_item(key).ok())?;
    }
    out.set_item("points", columns(py, &result.to_csv())?)?;
    let budget = if result.budget.is_empty() {
        PyDict::new(py)
    } else {
        columns(py, &result.budget_csv())?
    };
    out.set_item("budget", budget)?;
    out.set_item("result", parsed)?;
    out.set_item("tables", result.tables())?;
    Ok(out)
}
