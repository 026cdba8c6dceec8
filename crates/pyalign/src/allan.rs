//! The Allan deviation family, in AllanTools' calling convention.

use crate::args;
use crate::args::named;
use crate::error::Result;
use gyroalign_noise::allan::{self, Statistic, TotalStatistic};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// One deviation curve with its error bars, as `allan_deviation` returns it.
///
/// Every array has one entry per averaging time. Units: `taus` in s; `devs`, `errs`,
/// `dev_low`, `dev_high` in the unit of the rate data (rad/s for a gyro; TDEV in unit·s).
#[pyclass(frozen, module = "pyalign._pyalign")]
#[derive(Debug, Clone)]
pub struct AllanDeviation {
    pub(crate) inner: allan::AllanDeviation,
}

fn f64s<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

fn ns<'py>(py: Python<'py>, v: &[usize]) -> Bound<'py, PyArray1<i64>> {
    // Term counts are at most the data length, far below i64::MAX.
    PyArray1::from_vec(py, v.iter().map(|&n| n as i64).collect())
}

#[pymethods]
impl AllanDeviation {
    /// The statistic: "adev", "oadev", "mdev", "tdev", "hdev" or "ohdev".
    #[getter]
    fn statistic(&self) -> &'static str {
        self.inner.statistic.name()
    }

    /// Averaging times m/rate [s], ascending (float64).
    #[getter]
    fn taus<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, &self.inner.taus)
    }

    /// Deviations [unit of the rate; TDEV: unit·s] (float64).
    #[getter]
    fn devs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, &self.inner.devs)
    }

    /// AllanTools' simple 1-σ errors dev/√n [unit of devs] (float64).
    #[getter]
    fn errs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, &self.inner.errs)
    }

    /// Number of terms of each estimate, as AllanTools counts them (int64).
    #[getter]
    fn ns<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        ns(py, &self.inner.ns)
    }

    /// Equivalent chi-squared degrees of freedom (Greenhall) (float64).
    #[getter]
    fn edf<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, &self.inner.edf)
    }

    /// Two-sided confidence of dev_low..dev_high (the `ci` it was computed with).
    #[getter]
    fn ci(&self) -> f64 {
        self.inner.ci
    }

    /// Lower end of the chi-squared interval at confidence `ci` [unit of devs] (float64).
    #[getter]
    fn dev_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, &self.inner.dev_low)
    }

    /// Upper end of the chi-squared interval at confidence `ci` [unit of devs] (float64).
    #[getter]
    fn dev_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        f64s(py, &self.inner.dev_high)
    }

    /// Power-law exponent α of S(f) ∝ f^α identified at each tau, used for edf (int32).
    #[getter]
    fn alpha<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i32>> {
        PyArray1::from_slice(py, &self.inner.alpha)
    }

    /// `(taus, devs, errs, ns)`, as AllanTools returns them.
    fn as_tuple<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyTuple>> {
        let d = &self.inner;
        allantools_tuple(py, &d.taus, &d.devs, &d.errs, &d.ns)
    }

    fn __len__(&self) -> usize {
        self.inner.taus.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "AllanDeviation(statistic={:?}, {} taus from {} s to {} s)",
            self.inner.statistic.name(),
            self.inner.taus.len(),
            self.inner.taus.first().copied().unwrap_or(f64::NAN),
            self.inner.taus.last().copied().unwrap_or(f64::NAN),
        )
    }
}

fn allantools_tuple<'py>(
    py: Python<'py>,
    taus: &[f64],
    devs: &[f64],
    errs: &[f64],
    n: &[usize],
) -> Result<Bound<'py, PyTuple>> {
    args::tuple(
        py,
        [
            f64s(py, taus).into_any(),
            f64s(py, devs).into_any(),
            f64s(py, errs).into_any(),
            ns(py, n).into_any(),
        ],
    )
}

/// Copies the arguments out of Python, then computes with the GIL released: the full
/// curve with error bars (`with_edf`) or only AllanTools' outputs.
fn compute<T: Send>(
    py: Python<'_>,
    data: &Bound<'_, PyAny>,
    data_type: &str,
    taus: Option<&Bound<'_, PyAny>>,
    f: impl FnOnce(Vec<f64>, allan::DataType, &allan::Taus) -> gyroalign_noise::Result<T> + Send,
) -> Result<T> {
    let x = args::float_vec(data, "data")?;
    let dt = args::data_type(data_type)?;
    let taus = args::taus(taus)?;
    Ok(py.detach(|| f(x, dt, &taus))?)
}

fn statistic(name: &str) -> Result<Statistic> {
    let names: Vec<&str> = Statistic::ALL.iter().map(|s| s.name()).collect();
    let n = args::choice(name, "statistic", &names)?;
    Ok(Statistic::ALL
        .into_iter()
        .find(|s| s.name() == n)
        .unwrap_or(Statistic::Oadev))
}

/// One statistic of the Allan family with its error bars (edf, chi-squared interval at
/// confidence `ci`, identified noise type), as an `AllanDeviation`.
///
/// data: rate samples (data_type="freq"; e.g. rad/s) or their integral, the phase/angle
///     (data_type="phase"; e.g. rad); 1-D, finite, at least 3 rate samples (4 for the
///     Hadamard pair).
/// rate: sample rate [Hz], finite and > 0.
/// taus: "octave", "decade", "log10", "all", None (octave) or a sequence of averaging times [s].
/// statistic: "adev", "oadev", "mdev", "tdev", "hdev" or "ohdev".
/// ci: two-sided confidence of dev_low..dev_high, in (0, 1) (default erf(1/√2) ≈ 0.6827,
///     ±1 σ), as AllanTools' confidence_interval(dev, edf, ci) for ci ≥ 0.5.
///
/// Deviations are in the unit of the rate (TDEV: unit·s); taus in s.
// `ci`'s default is allan::ONE_SIGMA_CI written out, so that Python's signature shows it
// (python/tests/test_allantools_parity.py checks that they agree).
#[pyfunction]
#[pyo3(signature = (data, rate=1.0, data_type="freq", taus=None, statistic="oadev", *, ci=0.6826894921370859))]
pub fn allan_deviation(
    py: Python<'_>,
    data: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = named::rate)] rate: f64,
    #[pyo3(from_py_with = named::data_type)] data_type: &'static str,
    taus: Option<&Bound<'_, PyAny>>,
    #[pyo3(from_py_with = named::statistic)] statistic: &'static str,
    #[pyo3(from_py_with = named::ci)] ci: f64,
) -> Result<AllanDeviation> {
    let stat = self::statistic(statistic)?;
    let inner = compute(py, data, data_type, taus, |x, dt, t| {
        allan::deviation(stat, x, rate, dt, t)?.with_confidence(ci)
    })?;
    Ok(AllanDeviation { inner })
}

macro_rules! allantools_fn {
    ($name:ident, $stat:expr, $doc:literal) => {
        allantools_fn!($name, allan::deviations, $stat, $doc);
    };
    ($name:ident, $compute:path, $stat:expr, $doc:literal) => {
        #[doc = concat!(
            $doc,
            "\n\nAllanTools' calling convention: returns (taus, devs, errs, ns), taus in s, \
             devs and errs (= dev/sqrt(n)) in the unit of the rate, ns the number of terms \
             (int64).\n\n\
             data: rate samples (data_type=\"freq\", e.g. rad/s) or phase/angle \
             (data_type=\"phase\", e.g. rad); 1-D and finite.\n\
             rate: sample rate [Hz], finite and > 0.\n\
             taus: \"octave\", \"decade\", \"log10\", \"all\", None (octave) or a sequence of averaging \
             times [s]; as AllanTools, listed taus that round (m = round(tau*rate)) to 0 or to too \
             few terms are dropped, the rest sorted and de-duplicated; a ValueError if none \
             remains or a tau is negative or not finite."
        )]
        #[pyfunction]
        #[pyo3(signature = (data, rate=1.0, data_type="freq", taus=None))]
        pub fn $name<'py>(
            py: Python<'py>,
            data: &Bound<'py, PyAny>,
            #[pyo3(from_py_with = named::rate)] rate: f64,
            #[pyo3(from_py_with = named::data_type)] data_type: &'static str,
            taus: Option<&Bound<'py, PyAny>>,
        ) -> Result<Bound<'py, PyTuple>> {
            // Without the edf and noise identification AllanTools does not return either.
            let d = compute(py, data, data_type, taus, |x, dt, t| {
                $compute($stat, x, rate, dt, t)
            })?;
            allantools_tuple(py, &d.taus, &d.devs, &d.errs, &d.ns)
        }
    };
}

allantools_fn!(
    adev,
    Statistic::Adev,
    "Allan deviation (non-overlapping), NIST SP 1065 eq. (6)-(7)."
);
allantools_fn!(
    oadev,
    Statistic::Oadev,
    "Overlapping Allan deviation, NIST SP 1065 eq. (11)."
);
allantools_fn!(
    mdev,
    Statistic::Mdev,
    "Modified Allan deviation, NIST SP 1065 eq. (14)."
);
allantools_fn!(
    tdev,
    Statistic::Tdev,
    "Time deviation tau*MDEV/sqrt(3) [unit·s], NIST SP 1065 eq. (15)."
);
allantools_fn!(
    hdev,
    Statistic::Hdev,
    "Hadamard deviation (non-overlapping, as AllanTools' hdev), NIST SP 1065 eq. (17)-(18)."
);
allantools_fn!(
    ohdev,
    Statistic::Ohdev,
    "Overlapping Hadamard deviation, NIST SP 1065 eq. (20)."
);
allantools_fn!(
    totdev,
    allan::total_deviations,
    TotalStatistic::Totdev,
    "Total deviation (reflected at both ends), NIST SP 1065 eq. (25); ns = N - 2 at every tau."
);
allantools_fn!(
    mtotdev,
    allan::total_deviations,
    TotalStatistic::Mtotdev,
    "Modified total deviation, NIST SP 1065 eq. (27), without bias correction (as AllanTools); \
     O(N*m) per tau."
);
allantools_fn!(
    ttotdev,
    allan::total_deviations,
    TotalStatistic::Ttotdev,
    "Time total deviation tau*MTOTDEV/sqrt(3) [unit·s], NIST SP 1065 eq. (28), without bias \
     correction; O(N*m) per tau."
);
allantools_fn!(
    htotdev,
    allan::total_deviations,
    TotalStatistic::Htotdev,
    "Hadamard total deviation, NIST SP 1065 eq. (29), without bias correction; OHDEV at \
     m = 1, taus generated from the rate samples (as AllanTools); O(N*m) per tau."
);
allantools_fn!(
    theo1,
    allan::total_deviations,
    TotalStatistic::Theo1,
    "Theo1, NIST SP 1065 eq. (30), at even averaging factors m only, reported at tau = m/rate \
     (as AllanTools; NIST's effective tau is 0.75*m/rate); errs = dev/sqrt(N - m), \
     ns = (N - m)*m/2; a listed tau with odd round(tau*rate) is a ValueError; O(N*m) per tau."
);

/// Integrates rate samples into phase, as AllanTools' frequency2phase:
/// x[0] = 0, x[i+1] = Σ_{k≤i} (y[k] − mean(y)) / rate, so N samples give N + 1 points.
///
/// freqdata: rate samples [unit], 1-D and finite. rate: sample rate [Hz], finite and > 0.
/// Returns the phase [unit·s] (float64).
#[pyfunction]
#[pyo3(signature = (freqdata, rate))]
pub fn frequency2phase<'py>(
    py: Python<'py>,
    freqdata: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = named::rate)] rate: f64,
) -> Result<Bound<'py, PyArray1<f64>>> {
    let y = args::float_vec(freqdata, "freqdata")?;
    let x = py.detach(|| allan::frequency_to_phase_checked(&y, rate))?;
    Ok(PyArray1::from_vec(py, x))
}

/// Differentiates phase into rate, as AllanTools' phase2frequency:
/// y[i] = rate·(x[i+1] − x[i]), so N points give N − 1 samples.
///
/// phase: phase [unit·s], 1-D and finite. rate: sample rate [Hz], finite and > 0.
/// Returns the rate samples [unit] (float64).
#[pyfunction]
#[pyo3(signature = (phase, rate))]
pub fn phase2frequency<'py>(
    py: Python<'py>,
    phase: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = named::rate)] rate: f64,
) -> Result<Bound<'py, PyArray1<f64>>> {
    let x = args::float_vec(phase, "phase")?;
    let y = py.detach(|| allan::phase_to_frequency(&x, rate))?;
    Ok(PyArray1::from_vec(py, y))
}
