//! Argument conversion: Python objects in, owned Rust values out (copied, so that the work
//! can run with the GIL released), each failure a `ValueError` naming the parameter.

use crate::error::{Error, Result, invalid};
use gyroalign_noise::Color;
use gyroalign_noise::allan::{DataType, Taus};
use gyroalign_noise::batch::Method;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

/// The `repr()` of `obj`, for messages (a placeholder if even that fails).
pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<object>".into())
}

/// A copy of a 1-D array-like of numbers as `f64` (`numpy.asarray(obj, dtype=float64)`).
///
/// Fails with `ValueError` naming `name` when the object is not numeric or not 1-D. Values
/// are not checked here (the Rust functions reject NaN, too short or empty data by name).
pub fn float_vec(obj: &Bound<'_, PyAny>, name: &str) -> Result<Vec<f64>> {
    let py = obj.py();
    let converted;
    let arr = match obj.cast::<PyArray1<f64>>() {
        Ok(a) => a,
        Err(_) => {
            let np = py.import("numpy")?;
            let float64 = np.getattr("float64")?;
            converted = np.call_method1("asarray", (obj, float64)).map_err(|e| {
                invalid(
                    name,
                    short_repr(obj),
                    &format!("must be a 1-D array of numbers ({e})"),
                )
            })?;
            converted.cast::<PyArray1<f64>>().map_err(|_| {
                let shape = converted
                    .getattr("shape")
                    .map(|s| repr(&s))
                    .unwrap_or_default();
                invalid(
                    name,
                    format!("an array of shape {shape}"),
                    "must be a 1-D array of numbers",
                )
            })?
        }
    };
    let ro = arr
        .try_readonly()
        .map_err(|e| invalid(name, "an array", &format!("cannot be read: {e}")))?;
    // One element of spare capacity: the Allan functions integrate rate data into phase
    // (one point more) in this buffer instead of a new one.
    let mut v = Vec::with_capacity(ro.as_array().len() + 1);
    match ro.as_slice() {
        Ok(s) => v.extend_from_slice(s),
        Err(_) => v.extend(ro.as_array().iter().copied()),
    }
    Ok(v)
}

/// `repr()` cut to a length fit for a message.
fn short_repr(obj: &Bound<'_, PyAny>) -> String {
    let r = repr(obj);
    if r.chars().count() > 60 {
        let head: String = r.chars().take(57).collect();
        format!("{head}...")
    } else {
        r
    }
}

/// An integer argument in `lo..=hi` (Python int or anything with `__index__`); `allowed`
/// phrases the range for the message. A non-integer is a `TypeError`, an out-of-range one
/// (however large) a `ValueError`.
pub fn int_arg(
    obj: &Bound<'_, PyAny>,
    name: &str,
    lo: i128,
    hi: i128,
    allowed: &str,
) -> Result<i128> {
    let py = obj.py();
    match obj.extract::<i128>() {
        Ok(v) if (lo..=hi).contains(&v) => Ok(v),
        Ok(v) => Err(invalid(name, v, allowed)),
        Err(e) if e.is_instance_of::<PyOverflowError>(py) => Err(invalid(name, repr(obj), allowed)),
        Err(_) => Err(Error::from(PyTypeError::new_err(format!(
            "{name} must be an int, not {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        )))),
    }
}

/// An integer argument that must fit `usize` and lie in `lo..=hi`.
pub fn usize_arg(
    obj: &Bound<'_, PyAny>,
    name: &str,
    lo: usize,
    hi: usize,
    allowed: &str,
) -> Result<usize> {
    // Both bounds fit usize, so the checked value does too.
    let v = int_arg(obj, name, lo as i128, hi as i128, allowed)?;
    usize::try_from(v).map_err(|_| invalid(name, v, allowed))
}

/// A string argument that must be one of `choices` (exactly; the message lists them).
pub fn choice<'a>(value: &str, name: &str, choices: &[&'a str]) -> Result<&'a str> {
    choices
        .iter()
        .find(|c| **c == value)
        .copied()
        .ok_or_else(|| {
            invalid(
                name,
                format!("{value:?}"),
                &format!(
                    "must be one of {}",
                    choices
                        .iter()
                        .map(|c| format!("{c:?}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })
}

/// `data_type`: AllanTools' `"freq"` (rate samples) or `"phase"` (their integral).
pub fn data_type(value: &str) -> Result<DataType> {
    Ok(match choice(value, "data_type", &["freq", "phase"])? {
        "freq" => DataType::Rate,
        _ => DataType::Phase,
    })
}

/// `taus`: `"octave"`, `"decade"`, `"log10"`, `"all"`, `None` (octave, as AllanTools) or a
/// sequence of averaging times in seconds.
pub fn taus(obj: Option<&Bound<'_, PyAny>>) -> Result<Taus> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Taus::Octave);
    };
    if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        let s: &str = &s;
        return match s {
            "octave" => Ok(Taus::Octave),
            "decade" => Ok(Taus::Decade),
            "log10" => Ok(Taus::Log10),
            "all" => Ok(Taus::All),
            other => Err(invalid(
                "taus",
                format!("{other:?}"),
                "must be \"octave\", \"decade\", \"log10\", \"all\", None or a sequence of averaging times in seconds",
            )),
        };
    }
    Ok(Taus::List(float_vec(obj, "taus")?))
}

/// `method`: `"spectral"` (Timmer & König, the default) or `"fractional_difference"`
/// (Kasdin & Walter).
pub fn method(value: &str) -> Result<Method> {
    Ok(
        match choice(value, "method", &["spectral", "fractional_difference"])? {
            "spectral" => Method::Spectral,
            _ => Method::FractionalDifference,
        },
    )
}

/// `color`: violet, blue, white, pink, red (or brown).
pub fn color(value: &str) -> Result<Color> {
    Ok(value.parse::<Color>()?)
}

/// The RNG of a `seed` argument: Xoshiro256++ seeded by `seed_from_u64(seed)`, or from the
/// operating system's entropy when `seed` is `None`.
pub fn rng(seed: Option<&Bound<'_, PyAny>>) -> Result<Xoshiro256PlusPlus> {
    match seed.filter(|s| !s.is_none()) {
        None => Ok(rand::make_rng::<Xoshiro256PlusPlus>()),
        Some(s) => {
            let v = int_arg(
                s,
                "seed",
                0,
                u64::MAX as i128,
                "must be an int in [0, 2**64)",
            )?;
            // In range by the check above.
            Ok(Xoshiro256PlusPlus::seed_from_u64(v as u64))
        }
    }
}

/// Most samples a generator is asked for (2⁴⁰ ≈ 1.1·10¹²: far beyond any memory, but small
/// enough that no length arithmetic can overflow).
pub const MAX_SAMPLES: usize = 1 << 40;

/// `n`: a sample count in `1..=MAX_SAMPLES`.
pub fn samples(obj: &Bound<'_, PyAny>) -> Result<usize> {
    usize_arg(obj, "n", 1, MAX_SAMPLES, "must be an int in [1, 2**40]")
}

/// Index or name of an item of `names` (`what` names the parameter).
pub fn index_or_name(obj: &Bound<'_, PyAny>, what: &str, names: &[String]) -> Result<usize> {
    let allowed = || {
        format!(
            "must be an index in [0, {}) or one of {}",
            names.len(),
            names
                .iter()
                .map(|n| format!("{n:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        let s: &str = &s;
        return names
            .iter()
            .position(|n| n == s)
            .ok_or_else(|| invalid(what, format!("{s:?}"), &allowed()));
    }
    if names.is_empty() {
        return Err(invalid(what, repr(obj), "there is nothing to choose from"));
    }
    usize_arg(obj, what, 0, names.len() - 1, &allowed())
}

/// A tuple of Python objects, for building results.
pub fn tuple<'py>(
    py: Python<'py>,
    items: impl IntoIterator<Item = Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyTuple>> {
    let items: Vec<Bound<'py, PyAny>> = items.into_iter().collect();
    Ok(PyTuple::new(py, items)?)
}
