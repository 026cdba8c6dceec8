//! Argument conversion: Python objects in, owned Rust values out (copied, so that the work
//! can run with the GIL released), each failure naming the parameter: a value of the wrong
//! type is a `TypeError` ("rate must be a real number, not str"), a value out of range a
//! `ValueError` ("rate = -1: must be finite and > 0").
//!
//! pyo3's own extraction errors (of a parameter typed `f64`, `&str`, a class) do not name
//! the parameter in their message (pyo3 0.30 puts it in a note), so every parameter that is
//! not an integer read by [`int_arg`] is converted here: by the `from_py_with` converters of
//! [`named`], or in the function's body.

use crate::error::{Error, Result, invalid};
use gyroalign_noise::Color;
use gyroalign_noise::allan::{DataType, Taus};
use gyroalign_noise::batch::Method;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyOverflowError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList, PyString, PyTuple};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::path::PathBuf;

/// The `repr()` of `obj`, for messages (a placeholder if even that fails).
pub fn repr(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "<object>".into())
}

/// A copy of a 1-D array-like of numbers as `f64` (`numpy.asarray(obj, dtype=float64)`).
///
/// Fails with `TypeError` naming `name` for `None` (numpy would make it a 0-d array of
/// NaN), with `ValueError` naming it when the object is not numeric or not 1-D. Values are
/// not checked here (the Rust functions reject NaN, too short or empty data by name).
pub fn float_vec(obj: &Bound<'_, PyAny>, name: &str) -> Result<Vec<f64>> {
    if obj.is_none() {
        return Err(wrong_type(obj, name, "a 1-D array of numbers"));
    }
    let py = obj.py();
    let converted;
    let arr = match obj.cast::<PyArray1<f64>>() {
        Ok(a) => a,
        Err(_) => {
            let np = py.import("numpy")?;
            let float64 = np.getattr("float64")?;
            // numpy would keep the real part of complex values (with a warning only).
            if let Ok(dtype) = obj.getattr("dtype")
                && dtype
                    .getattr("kind")
                    .is_ok_and(|k| k.eq("c").unwrap_or(false))
            {
                return Err(invalid(
                    name,
                    format!("an array of {}", repr(&dtype)),
                    "must be a 1-D array of real numbers, not complex",
                ));
            }
            converted = np.call_method1("asarray", (obj, float64)).map_err(|e| {
                // Not a number array: a ValueError naming the parameter. Anything else (a
                // MemoryError, a KeyboardInterrupt) is not about the value: it stays.
                if e.is_instance_of::<PyTypeError>(py) || e.is_instance_of::<PyValueError>(py) {
                    invalid(
                        name,
                        short_repr(obj),
                        &format!("must be a 1-D array of numbers ({e})"),
                    )
                } else {
                    Error::from(e)
                }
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
pub fn short_repr(obj: &Bound<'_, PyAny>) -> String {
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
        Err(e) if e.is_instance_of::<PyOverflowError>(py) => {
            Err(invalid(name, short_repr(obj), allowed))
        }
        Err(e) if e.is_instance_of::<PyTypeError>(py) => Err(wrong_type(obj, name, "an int")),
        // Not about the type (an `__index__` that raised, a KeyboardInterrupt): as it is.
        Err(e) => Err(Error::from(e)),
    }
}

/// The name of `obj`'s type, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "<unknown type>".into())
}

/// The `TypeError` of a parameter `name` given `obj` where `what` belongs:
/// "{name} must be {what}, not {type}".
pub fn wrong_type(obj: &Bound<'_, PyAny>, name: &str, what: &str) -> Error {
    Error::from(PyTypeError::new_err(format!(
        "{name} must be {what}, not {}",
        type_name(obj)
    )))
}

/// A real-number argument (a float, an int, anything with `__float__` or `__index__`).
/// Any value, NaN and infinities included: the Rust functions check the range by name. A
/// non-number is a `TypeError`, an int beyond the float range an `OverflowError`, both
/// naming `name`.
pub fn float(obj: &Bound<'_, PyAny>, name: &str) -> Result<f64> {
    let py = obj.py();
    obj.extract::<f64>().map_err(|e| {
        if e.is_instance_of::<PyOverflowError>(py) {
            Error::from(PyOverflowError::new_err(format!(
                "{name} = {}: too large for a float",
                short_repr(obj)
            )))
        } else if e.is_instance_of::<PyTypeError>(py) {
            wrong_type(obj, name, "a real number")
        } else {
            Error::from(e)
        }
    })
}

/// A `str` argument, as UTF-8 (a `str` holding a lone surrogate, which has none, is a
/// `ValueError`).
pub fn text(obj: &Bound<'_, PyAny>, name: &str) -> Result<String> {
    let s = obj
        .cast::<PyString>()
        .map_err(|_| wrong_type(obj, name, "a str"))?;
    match s.to_cow() {
        Ok(c) => Ok(c.into_owned()),
        Err(_) => Err(invalid(
            name,
            short_repr(obj),
            "must be valid Unicode text (it holds a lone surrogate)",
        )),
    }
}

/// A `str` argument that must be one of `choices` ([`choice`]).
pub fn choice_arg(
    obj: &Bound<'_, PyAny>,
    name: &str,
    choices: &[&'static str],
) -> Result<&'static str> {
    choice(&text(obj, name)?, name, choices)
}

/// A file path argument: `str`, `bytes` or `os.PathLike`. A path holding a NUL byte is a
/// `ValueError` (as Python's `open` has it), not an `OSError`.
pub fn path(obj: &Bound<'_, PyAny>, name: &str) -> Result<PathBuf> {
    let py = obj.py();
    let p = obj.extract::<PathBuf>().map_err(|e: PyErr| {
        if e.is_instance_of::<PyTypeError>(py) {
            wrong_type(obj, name, "a str, bytes or os.PathLike path")
        } else if e.is_instance_of::<PyValueError>(py) {
            // A str that the file system's encoding cannot hold (a lone surrogate).
            invalid(
                name,
                short_repr(obj),
                &format!("is not a valid file name ({e})"),
            )
        } else {
            Error::from(e)
        }
    })?;
    if p.as_os_str().as_encoded_bytes().contains(&0) {
        return Err(invalid(
            name,
            short_repr(obj),
            "must not contain a NUL byte",
        ));
    }
    Ok(p)
}

/// An argument that must be an instance of the pyclass `T` (named `class` in messages).
pub fn instance<'a, 'py, T: pyo3::PyTypeCheck>(
    obj: &'a Bound<'py, PyAny>,
    name: &str,
    class: &str,
) -> Result<&'a Bound<'py, T>> {
    obj.cast::<T>()
        .map_err(|_| wrong_type(obj, name, &format!("a {class}")))
}

/// The items of an iterable argument (not a `str` or `bytes`, whose items are characters
/// and bytes: a `TypeError`, as pyo3 has it for a `Vec` argument), each passed through
/// `check` (with its index) as it comes, at most `max` of them; `what` phrases what the
/// argument must be for the message ("a sequence of indices or names"). An endless
/// iterator is refused at `max` items, and Ctrl-C stops the reading.
pub fn items<'py, T>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    what: &str,
    max: usize,
    mut check: impl FnMut(usize, Bound<'py, PyAny>) -> Result<T>,
) -> Result<Vec<T>> {
    let py = obj.py();
    if obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>() {
        return Err(wrong_type(obj, name, what));
    }
    let iter = obj.try_iter().map_err(|e| {
        if e.is_instance_of::<PyTypeError>(py) {
            wrong_type(obj, name, what)
        } else {
            Error::from(e)
        }
    })?;
    let mut out = Vec::new();
    for (i, item) in iter.enumerate() {
        if i == max {
            return Err(invalid(
                name,
                short_repr(obj),
                &format!("must be {what} of at most {max} items"),
            ));
        }
        if i % 4096 == 4095 {
            py.check_signals()?;
        }
        out.push(check(i, item?)?);
    }
    Ok(out)
}

/// The most items of a short list argument (cases, algorithms, Gauss–Markov terms): far more
/// than any scenario or model holds.
pub const MAX_ITEMS: usize = 1 << 16;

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

/// `s` cut to at most 60 characters for a message (a 100 kB string is not echoed whole).
pub fn clip(s: &str) -> String {
    if s.chars().count() > 60 {
        let head: String = s.chars().take(57).collect();
        format!("{head}...")
    } else {
        s.to_string()
    }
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
                format!("{:?}", clip(value)),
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

/// `taus`: `"octave"`, `"decade"`, `"log10"`, `"all"`, `None` or `[]` (an empty `list`:
/// octave, as AllanTools) or a sequence of averaging times in seconds.
pub fn taus(obj: Option<&Bound<'_, PyAny>>) -> Result<Taus> {
    let empty_list = |o: &Bound<'_, PyAny>| o.cast::<PyList>().is_ok_and(|l| l.is_empty());
    let Some(obj) = obj.filter(|o| !o.is_none() && !empty_list(o)) else {
        return Ok(Taus::Octave);
    };
    if obj.is_instance_of::<PyString>() {
        let s = text(obj, "taus")?;
        return match s.as_str() {
            "octave" => Ok(Taus::Octave),
            "decade" => Ok(Taus::Decade),
            "log10" => Ok(Taus::Log10),
            "all" => Ok(Taus::All),
            other => Err(invalid(
                "taus",
                format!("{:?}", clip(other)),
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

/// Index or name of an item of `names` (`what` names the parameter): a `str` or an int; any
/// other type is a `TypeError`.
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
    if obj.is_instance_of::<PyString>() {
        let s = text(obj, what)?;
        return names
            .iter()
            .position(|n| *n == s)
            .ok_or_else(|| invalid(what, format!("{:?}", clip(&s)), &allowed()));
    }
    if let Err(e) = obj.extract::<i128>()
        && e.is_instance_of::<PyTypeError>(obj.py())
    {
        return Err(wrong_type(obj, what, "an index (int) or a name (str)"));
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

/// `#[pyo3(from_py_with = args::named::…)]` converters, one per parameter name: each
/// failure names its parameter ([`float`], [`choice_arg`]). The choices come back as
/// `&'static str`, so that a literal default (`data_type="freq"`) still types.
pub mod named {
    use super::{choice_arg, float};
    use crate::error::Error;
    use gyroalign_noise::Color;
    use gyroalign_noise::allan::Statistic;
    use pyo3::prelude::*;

    macro_rules! floats {
        ($($f:ident),* $(,)?) => {$(
            #[doc = concat!("`", stringify!($f), "`: a real number ([`float`](super::float)).")]
            pub fn $f(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
                Ok(float(obj, stringify!($f))?)
            }
        )*};
    }

    floats!(
        rate,
        h,
        fs,
        sigma,
        tau,
        k,
        quantization,
        random_walk,
        bias_instability,
        rate_random_walk,
        rate_ramp,
        flicker_angle,
        flicker_low_hz,
        exponent,
        fmin,
        ci,
    );

    /// `data_type`: `"freq"` or `"phase"`.
    pub fn data_type(obj: &Bound<'_, PyAny>) -> PyResult<&'static str> {
        Ok(choice_arg(obj, "data_type", &["freq", "phase"])?)
    }

    /// `method`: `"spectral"` or `"fractional_difference"`.
    pub fn method(obj: &Bound<'_, PyAny>) -> PyResult<&'static str> {
        Ok(choice_arg(
            obj,
            "method",
            &["spectral", "fractional_difference"],
        )?)
    }

    /// `statistic`: one of the Allan family's names.
    pub fn statistic(obj: &Bound<'_, PyAny>) -> PyResult<&'static str> {
        let names: Vec<&'static str> = Statistic::ALL.iter().map(|s| s.name()).collect();
        Ok(choice_arg(obj, "statistic", &names)?)
    }

    /// `color`: violet, blue, white, pink, red (or brown).
    pub fn color(obj: &Bound<'_, PyAny>) -> PyResult<Color> {
        let s = super::text(obj, "color")?;
        Ok(super::color(&super::clip(&s))?)
    }

    /// `name` of a preset: one of `gyroalign_align::PRESETS` (the engine's message
    /// otherwise).
    pub fn preset(obj: &Bound<'_, PyAny>) -> PyResult<&'static str> {
        let s = super::text(obj, "name")?;
        // The engine's message for a name that is not a preset.
        gyroalign_align::preset(&super::clip(&s)).map_err(Error::from)?;
        Ok(gyroalign_align::PRESETS
            .into_iter()
            .find(|p| *p == s)
            .unwrap_or(gyroalign_align::PRESETS[0]))
    }
}
