//! A scenario's TOML tree to and from Python dicts (`Scenario.to_dict`, `from_dict`), and
//! its dotted-path edits (`Scenario.set`, the studies' `study::path::set`).
//!
//! A dict is read as the TOML document it stands for and then read as TOML text is, so
//! unknown keys and bad values are refused by the same checks, naming the key's path.

use crate::args;
use crate::error::{Error, Result};
use gyroalign_align::AlignError;
use gyroalign_align::montecarlo::scenario::Scenario;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::{Table, Value};

/// The scenario that `table` (from a dict, or an edited tree) stands for, read as
/// `Scenario::from_toml` reads its text; the messages without their "line …, column …: "
/// position, which is in text the user never saw (the key's path stays).
pub fn scenario_of(table: &Table) -> Result<Scenario> {
    let text = toml::to_string(table).map_err(|e| {
        Error::from(PyValueError::new_err(format!(
            "the dict cannot be written as TOML: {e}"
        )))
    })?;
    Scenario::from_toml(&text).map_err(|e| match e {
        AlignError::Config(m) => {
            let at = m.strip_prefix("line ").and_then(|r| r.split_once(": "));
            let positioned = at.is_some_and(|(pos, _)| {
                pos.split_once(", column ")
                    .is_some_and(|(l, c)| l.parse::<usize>().is_ok() && c.parse::<usize>().is_ok())
            });
            match at {
                Some((_, rest)) if positioned => Error::from(AlignError::Config(rest.to_string())),
                _ => Error::from(AlignError::Config(m)),
            }
        }
        other => Error::from(other),
    })
}

/// A TOML value as Python: tables → dict, arrays → list, datetimes → their text.
pub fn to_py<'py>(py: Python<'py>, v: &Value) -> Result<Bound<'py, PyAny>> {
    Ok(match v {
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Integer(i) => PyInt::new(py, *i).into_any(),
        Value::Float(f) => PyFloat::new(py, *f).into_any(),
        Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        Value::Array(a) => {
            let items = a.iter().map(|x| to_py(py, x)).collect::<Result<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Table(t) => table_to_py(py, t)?.into_any(),
    })
}

/// A TOML table as a Python dict.
pub fn table_to_py<'py>(py: Python<'py>, t: &Table) -> Result<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in t {
        d.set_item(k, to_py(py, v)?)?;
    }
    Ok(d)
}

/// A Python dict (named `at` in messages) as a TOML table: str keys; values str, bool,
/// int, float, list/tuple or dict. Anything else is a `TypeError` naming the key.
pub fn table_from_py(obj: &Bound<'_, PyAny>, at: &str) -> Result<Table> {
    table_at_depth(obj, at, 0)
}

/// Deepest nesting a dict may have: a scenario's is 4; a deeper (or self-containing) dict
/// is refused before the recursion could exhaust the stack.
const MAX_DEPTH: usize = 32;

fn table_at_depth(obj: &Bound<'_, PyAny>, at: &str, depth: usize) -> Result<Table> {
    let d = obj
        .cast::<PyDict>()
        .map_err(|_| args::wrong_type(obj, at, "a dict"))?;
    let mut t = Table::new();
    for (k, v) in d.iter() {
        let key: String = k
            .extract()
            .map_err(|_| args::wrong_type(&k, &format!("a key of {at}"), "a str"))?;
        let value = from_py(&v, &format!("{at}[{key:?}]"), depth + 1)?;
        t.insert(key, value);
    }
    Ok(t)
}

fn from_py(obj: &Bound<'_, PyAny>, at: &str, depth: usize) -> Result<Value> {
    let what = "a str, bool, int, float, list or dict";
    if depth > MAX_DEPTH {
        return Err(Error::from(PyValueError::new_err(format!(
            "{}: nested deeper than {MAX_DEPTH} levels (does it contain itself?)",
            args::clip(at)
        ))));
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        let v = args::int_arg(
            obj,
            at,
            i64::MIN.into(),
            i64::MAX.into(),
            "must fit a TOML integer (64 bits)",
        )?;
        // In range by the check above.
        return Ok(Value::Integer(v as i64));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::String(args::text(obj, at)?));
    }
    if obj.is_instance_of::<PyDict>() {
        return Ok(Value::Table(table_at_depth(obj, at, depth)?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = args::items(obj, at, what, usize::MAX, |i, item| {
            from_py(&item, &format!("{at}[{i}]"), depth + 1)
        })?;
        return Ok(Value::Array(items));
    }
    Err(args::wrong_type(obj, at, what))
}

/// `table` with every number `path` addresses set to `value` (the studies' dotted paths);
/// a `ValueError` naming the path and why it is not one.
pub fn set_path(table: &mut Table, path: &str, value: f64) -> Result<()> {
    gyroalign_align::study::path::set(table, path, value).map_err(|why| {
        Error::from(PyValueError::new_err(format!(
            "path = {:?}: {why}",
            args::clip(path)
        )))
    })
}
