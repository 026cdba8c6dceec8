//! Noise models, batch generation, Welch PSD and noise identification.

use crate::allan::AllanDeviation;
use crate::args;
use crate::args::named;
use crate::error::{Result, invalid};
use crate::memory;
use gyroalign_noise::Color;
use gyroalign_noise::identify as ident;
use gyroalign_noise::psd::{self, Psd};
use gyroalign_noise::{GaussMarkov, PowerLaw, batch};
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The noise of one sensor channel as a sum of IEEE Std 952 terms, in SI.
///
/// "unit" is the channel's: rad/s for a gyro, m/s² for an accelerometer. The coefficients
/// are IEEE Std 952's (defined on the two-sided PSD); zero switches a term off.
///
/// quantization: Q [unit·s] (violet; Allan variance 3Q²/τ²).
/// random_walk: N [unit·√s] (white; N²/τ).
/// bias_instability: B [unit] (pink; (2 ln 2/π) B²).
/// rate_random_walk: K [unit/√s] (red; K²τ/3).
/// rate_ramp: R [unit/s] (a trend ±R·t; R²τ²/2).
/// flicker_angle: h₁ of S₁(f) = h₁ f [unit²/Hz²] (blue).
/// gauss_markov: (sigma [unit], correlation_time [s]) pairs, first-order Gauss–Markov terms.
/// flicker_low_hz: lower edge of the flicker power laws [Hz]; their PSD is flat below it.
#[pyclass(frozen, eq, module = "pyalign._pyalign")]
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseModel {
    pub(crate) inner: gyroalign_noise::NoiseModel,
}

/// A `(value, sigma)` pair of an identified coefficient.
type Estimate = (f64, f64);

fn estimate(e: &ident::Estimate) -> Estimate {
    (e.value, e.sigma)
}

/// The `gauss_markov` argument: a sequence of (sigma, correlation_time) pairs of numbers.
fn gauss_markov_terms(obj: &Bound<'_, PyAny>) -> Result<Vec<(f64, f64)>> {
    let terms = "a sequence of (sigma, correlation_time) pairs";
    args::items(obj, "gauss_markov", terms, args::MAX_ITEMS, |i, item| {
        gauss_markov_term(&item, &format!("gauss_markov[{i}]"))
    })
}

/// One term of `gauss_markov`, named `name`: a (sigma, correlation_time) pair of numbers.
fn gauss_markov_term(item: &Bound<'_, PyAny>, name: &str) -> Result<(f64, f64)> {
    let pair = "a (sigma, correlation_time) pair of numbers";
    let not_a_pair = || invalid(name, args::short_repr(item), &format!("must be {pair}"));
    // Three items at most are read: enough to tell a pair from anything longer.
    let values = match args::items(item, name, pair, 3, |_, v| Ok(v)) {
        Ok(v) => v,
        Err(e) => {
            let e = PyErr::from(e);
            return Err(if e.is_instance_of::<PyValueError>(item.py()) {
                not_a_pair()
            } else {
                e.into()
            });
        }
    };
    match values.as_slice() {
        [sigma, tau] => Ok((
            args::float(sigma, &format!("{name}.sigma"))?,
            args::float(tau, &format!("{name}.correlation_time"))?,
        )),
        _ => Err(not_a_pair()),
    }
}

/// Evaluates `f` at every point of the array-like `x` (named `name`).
fn map_array<'py>(
    x: &Bound<'py, PyAny>,
    name: &str,
    f: impl Fn(f64) -> f64,
) -> Result<Bound<'py, PyArray1<f64>>> {
    let v = args::float_vec(x, name)?;
    Ok(PyArray1::from_vec(
        x.py(),
        v.into_iter().map(f).collect::<Vec<f64>>(),
    ))
}

#[pymethods]
impl NoiseModel {
    #[new]
    #[pyo3(signature = (*, quantization=0.0, random_walk=0.0, bias_instability=0.0, rate_random_walk=0.0, rate_ramp=0.0, flicker_angle=0.0, gauss_markov=None, flicker_low_hz=1e-4))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        #[pyo3(from_py_with = named::quantization)] quantization: f64,
        #[pyo3(from_py_with = named::random_walk)] random_walk: f64,
        #[pyo3(from_py_with = named::bias_instability)] bias_instability: f64,
        #[pyo3(from_py_with = named::rate_random_walk)] rate_random_walk: f64,
        #[pyo3(from_py_with = named::rate_ramp)] rate_ramp: f64,
        #[pyo3(from_py_with = named::flicker_angle)] flicker_angle: f64,
        gauss_markov: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = named::flicker_low_hz)] flicker_low_hz: f64,
    ) -> Result<Self> {
        let gauss_markov = gauss_markov.map(gauss_markov_terms).transpose()?;
        let inner = gyroalign_noise::NoiseModel {
            quantization,
            random_walk,
            bias_instability,
            rate_random_walk,
            rate_ramp,
            flicker_angle,
            gauss_markov: gauss_markov
                .unwrap_or_default()
                .into_iter()
                .map(|(sigma, correlation_time)| GaussMarkov {
                    sigma,
                    correlation_time,
                })
                .collect(),
            flicker_low_hz,
        };
        inner.validate()?;
        Ok(Self { inner })
    }

    /// One colour at one-sided PSD level h (S₁(f) = h f^α, unit²/Hz^(1+α)) for data
    /// sampled at fs [Hz].
    #[staticmethod]
    fn from_color(
        #[pyo3(from_py_with = named::color)] color: Color,
        #[pyo3(from_py_with = named::h)] h: f64,
        #[pyo3(from_py_with = named::fs)] fs: f64,
    ) -> Result<Self> {
        Ok(Self {
            inner: gyroalign_noise::NoiseModel::color(color, h, fs)?,
        })
    }

    /// One colour at the level where its (asymptotic, IEEE Std 952) Allan deviation at tau
    /// [s] is sigma [unit], for data sampled at fs [Hz].
    #[staticmethod]
    fn color_with_allan_deviation(
        #[pyo3(from_py_with = named::color)] color: Color,
        #[pyo3(from_py_with = named::sigma)] sigma: f64,
        #[pyo3(from_py_with = named::tau)] tau: f64,
        #[pyo3(from_py_with = named::fs)] fs: f64,
    ) -> Result<Self> {
        Ok(Self {
            inner: gyroalign_noise::NoiseModel::color_with_allan_deviation(color, sigma, tau, fs)?,
        })
    }

    /// Quantization Q [unit·s].
    #[getter]
    fn quantization(&self) -> f64 {
        self.inner.quantization
    }

    /// Angle/velocity random walk N [unit·√s].
    #[getter]
    fn random_walk(&self) -> f64 {
        self.inner.random_walk
    }

    /// Bias instability B [unit].
    #[getter]
    fn bias_instability(&self) -> f64 {
        self.inner.bias_instability
    }

    /// Rate/acceleration random walk K [unit/√s].
    #[getter]
    fn rate_random_walk(&self) -> f64 {
        self.inner.rate_random_walk
    }

    /// Rate ramp R [unit/s].
    #[getter]
    fn rate_ramp(&self) -> f64 {
        self.inner.rate_ramp
    }

    /// Blue (flicker angle) noise h₁ [unit²/Hz²].
    #[getter]
    fn flicker_angle(&self) -> f64 {
        self.inner.flicker_angle
    }

    /// Gauss–Markov terms as (sigma [unit], correlation_time [s]) pairs.
    #[getter]
    fn gauss_markov(&self) -> Vec<(f64, f64)> {
        self.inner
            .gauss_markov
            .iter()
            .map(|g| (g.sigma, g.correlation_time))
            .collect()
    }

    /// Lower edge of the flicker power laws [Hz].
    #[getter]
    fn flicker_low_hz(&self) -> f64 {
        self.inner.flicker_low_hz
    }

    /// Model Allan variance [unit²] at each tau [s] for data sampled at fs [Hz]: the sum
    /// of the terms' asymptotic IEEE Std 952 forms.
    fn allan_variance<'py>(
        &self,
        taus: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = named::fs)] fs: f64,
    ) -> Result<Bound<'py, PyArray1<f64>>> {
        map_array(taus, "taus", |t| self.inner.allan_variance(t, fs))
    }

    /// Model one-sided PSD S₁ [unit²/Hz] of the random terms at each frequency [Hz], for
    /// data sampled at fs [Hz].
    fn psd_one_sided<'py>(
        &self,
        freqs: &Bound<'py, PyAny>,
        #[pyo3(from_py_with = named::fs)] fs: f64,
    ) -> Result<Bound<'py, PyArray1<f64>>> {
        map_array(freqs, "freqs", |f| self.inner.psd_one_sided(f, fs))
    }

    /// True when every term is zero.
    fn is_zero(&self) -> bool {
        self.inner.is_zero()
    }

    /// A copy with every coefficient multiplied by k ≥ 0 (PSD levels by k²).
    fn scaled(&self, #[pyo3(from_py_with = named::k)] k: f64) -> Result<Self> {
        Ok(Self {
            inner: self.inner.scaled(k)?,
        })
    }

    /// The fields as a dict (the keyword arguments of the constructor).
    fn to_dict<'py>(&self, py: Python<'py>) -> Result<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let m = &self.inner;
        d.set_item("quantization", m.quantization)?;
        d.set_item("random_walk", m.random_walk)?;
        d.set_item("bias_instability", m.bias_instability)?;
        d.set_item("rate_random_walk", m.rate_random_walk)?;
        d.set_item("rate_ramp", m.rate_ramp)?;
        d.set_item("flicker_angle", m.flicker_angle)?;
        d.set_item("gauss_markov", self.gauss_markov())?;
        d.set_item("flicker_low_hz", m.flicker_low_hz)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "NoiseModel(quantization={:e}, random_walk={:e}, bias_instability={:e}, rate_random_walk={:e}, rate_ramp={:e}, flicker_angle={:e}, gauss_markov={:?}, flicker_low_hz={:e})",
            m.quantization,
            m.random_walk,
            m.bias_instability,
            m.rate_random_walk,
            m.rate_ramp,
            m.flicker_angle,
            self.gauss_markov(),
            m.flicker_low_hz
        )
    }
}

/// n samples of one colour of power-law noise, S₁(f) = h f^α (one-sided), at fs [Hz].
///
/// color: "violet" (α = +2), "blue" (+1), "white" (0), "pink" (−1), "red" or "brown" (−2).
/// n: number of samples, ≥ 1.
/// h: one-sided level [unit²/Hz^(1+α)], ≥ 0; the output is in unit.
/// fs: sample rate [Hz], > 0.
/// method: "spectral" (Timmer & König: the continuous h f^α exactly on the FFT grid, not
///     periodic; what colorednoise produces) or "fractional_difference" (Kasdin & Walter:
///     the discrete law, from rest; red is exactly a random walk).
/// seed: an int in [0, 2**64) for a reproducible series, None for fresh entropy.
/// n samples that would not fit in the memory available raise MemoryError.
#[pyfunction]
#[pyo3(signature = (color, n, *, h=1.0, fs=1.0, method="spectral", seed=None))]
pub fn colored_noise<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = named::color)] color: Color,
    n: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = named::h)] h: f64,
    #[pyo3(from_py_with = named::fs)] fs: f64,
    #[pyo3(from_py_with = named::method)] method: &'static str,
    seed: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyArray1<f64>>> {
    let pl = PowerLaw::new(color, h)?;
    let n = args::samples(n)?;
    let method = args::method(method)?;
    let mut rng = args::rng(seed)?;
    memory::check_noise(n)?;
    let x = py.detach(|| batch::power_law(&pl, n, fs, method, &mut rng))?;
    Ok(PyArray1::from_vec(py, x))
}

/// Gaussian noise with PSD S(f) ∝ 1/f**exponent, unit variance: PyPI colorednoise's
/// powerlaw_psd_gaussian (same signature, same distribution), its core in Rust.
///
/// exponent: a finite real; 1 is pink, 2 brown (red), 0 white, −1 blue; fractional allowed.
/// size: an int or a tuple of ints ≥ 1; the last axis is time (≥ 2 samples), the others
///     independent series.
/// fmin: low-frequency cutoff in [0, 0.5] cycles per sample, clamped to ≥ 1/size[-1]; the
///     PSD is flat below it.
/// random_state: None (fresh entropy), an int in [0, 2**64), or a numpy.random.Generator or
///     RandomState: one 64-bit seed is drawn from it, so the output follows its state.
/// A request that would not fit in the memory available raises MemoryError.
#[pyfunction]
#[pyo3(signature = (exponent, size, fmin=0.0, random_state=None))]
pub fn powerlaw_psd_gaussian<'py>(
    py: Python<'py>,
    #[pyo3(from_py_with = named::exponent)] exponent: f64,
    size: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = named::fmin)] fmin: f64,
    random_state: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyArrayDyn<f64>>> {
    let shape = size_arg(size)?;
    let n = shape[shape.len() - 1];
    let total = shape.iter().product::<usize>();
    let mut rng = random_state_rng(random_state)?;
    memory::check(
        total as f64 * memory::NOISE_SAMPLE_BYTES,
        "size",
        args::short_repr(size),
        &format!("generating {total} samples"),
        "a smaller size",
    )?;
    let x = py.detach(|| batch::powerlaw_psd_gaussian(exponent, total / n, n, fmin, &mut rng))?;
    Ok(PyArray1::from_vec(py, x).reshape(shape)?)
}

/// `size` of powerlaw_psd_gaussian: an int or an iterable of ints, each ≥ 1, the last ≥ 2,
/// at most `args::MAX_SAMPLES` in all.
fn size_arg(size: &Bound<'_, PyAny>) -> Result<Vec<usize>> {
    let what = "an int or a tuple of ints";
    let dim = |obj: &Bound<'_, PyAny>, name: &str| {
        args::usize_arg(
            obj,
            name,
            1,
            args::MAX_SAMPLES,
            "must be an int in [1, 2**40]",
        )
    };
    let shape = if size.hasattr("__index__")? {
        vec![dim(size, "size")?]
    } else {
        // 32 axes: numpy's limit.
        args::items(size, "size", what, 32, |i, d| {
            if d.hasattr("__index__")? {
                dim(&d, &format!("size[{i}]"))
            } else {
                Err(args::wrong_type(&d, &format!("size[{i}]"), "an int"))
            }
        })?
    };
    let bad = |allowed: &str| invalid("size", args::short_repr(size), allowed);
    match shape.last() {
        None => Err(bad("must hold at least one axis (the last one is time)")),
        Some(&n) if n < 2 => Err(bad("must end with at least 2 samples (the time axis)")),
        Some(_) => shape
            .iter()
            .try_fold(1usize, |acc, &d| {
                acc.checked_mul(d).filter(|&t| t <= args::MAX_SAMPLES)
            })
            .map(|_| shape.clone())
            .ok_or_else(|| bad("must hold at most 2**40 samples in all")),
    }
}

/// `random_state` of powerlaw_psd_gaussian: None, an int seed, or a numpy Generator or
/// RandomState to draw a 64-bit seed from (uniform on [0, 2**64)).
fn random_state_rng(obj: Option<&Bound<'_, PyAny>>) -> Result<rand_xoshiro::Xoshiro256PlusPlus> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return args::rng(None);
    };
    let py = obj.py();
    let random = py.import("numpy.random")?;
    let uint64 = py.import("numpy")?.getattr("uint64")?;
    let two64 = 1u128 << 64;
    let draw = if obj.is_instance(&random.getattr("Generator")?)? {
        Some("integers")
    } else if obj.is_instance(&random.getattr("RandomState")?)? {
        Some("randint")
    } else {
        None
    };
    if let Some(method) = draw {
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", uint64)?;
        let seed: u64 = obj
            .call_method(method, (0, two64), Some(&kwargs))?
            .extract()?;
        return Ok(rand::SeedableRng::seed_from_u64(seed));
    }
    if !obj.hasattr("__index__")? {
        return Err(args::wrong_type(
            obj,
            "random_state",
            "None, an int, a numpy.random.Generator or a numpy.random.RandomState",
        ));
    }
    let seed = args::int_arg(
        obj,
        "random_state",
        0,
        u64::MAX as i128,
        "must be an int in [0, 2**64)",
    )?;
    Ok(rand::SeedableRng::seed_from_u64(seed as u64))
}

/// n samples of a whole NoiseModel at fs [Hz] (in the model's unit): the sum of its terms,
/// power laws by method ("spectral" or "fractional_difference", see colored_noise), the
/// rate ramp and Gauss–Markov terms by their exact recursions.
///
/// The fractional difference reproduces the IEEE quantization coefficient exactly
/// (σ²(τ) = 3Q²/τ²); use it to simulate a sensor from its IEEE coefficients.
/// seed: an int in [0, 2**64) for a reproducible series, None for fresh entropy.
/// n samples that would not fit in the memory available raise MemoryError.
#[pyfunction]
#[pyo3(signature = (model, n, *, fs=1.0, method="spectral", seed=None))]
pub fn noise<'py>(
    py: Python<'py>,
    model: &Bound<'py, PyAny>,
    n: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = named::fs)] fs: f64,
    #[pyo3(from_py_with = named::method)] method: &'static str,
    seed: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyArray1<f64>>> {
    let model = args::instance::<NoiseModel>(model, "model", "NoiseModel")?;
    let m = model.get().inner.clone();
    let n = args::samples(n)?;
    let method = args::method(method)?;
    let mut rng = args::rng(seed)?;
    memory::check_noise(n)?;
    let x = py.detach(|| batch::model(&m, n, fs, method, &mut rng))?;
    Ok(PyArray1::from_vec(py, x))
}

fn psd_tuple<'py>(py: Python<'py>, p: Psd) -> Result<Bound<'py, PyTuple>> {
    args::tuple(
        py,
        [
            PyArray1::from_vec(py, p.freqs).into_any(),
            PyArray1::from_vec(py, p.psd).into_any(),
        ],
    )
}

/// One-sided PSD by Welch's method → (freqs [Hz], psd [unit²/Hz]).
///
/// Reproduces scipy.signal.welch(data, fs, window="hann", nperseg=nperseg,
/// noverlap=nperseg//2, detrend="constant", scaling="density") bin for bin.
/// data: 1-D, finite, ≥ 2 points [unit]. fs: sample rate [Hz].
/// nperseg: segment length in [2, len(data)]; None: the largest power of two ≤ len/8 (at
///     least 16), for the resolution low-frequency sensor noise needs.
#[pyfunction]
#[pyo3(signature = (data, fs=1.0, nperseg=None))]
pub fn welch<'py>(
    py: Python<'py>,
    data: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = named::fs)] fs: f64,
    nperseg: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyTuple>> {
    let x = args::float_vec(data, "data")?;
    let nperseg = nperseg
        .filter(|o| !o.is_none())
        .map(|o| {
            args::usize_arg(
                o,
                "nperseg",
                0,
                usize::MAX >> 1,
                "must be >= 2 and <= the number of data points",
            )
        })
        .transpose()?;
    let p = py.detach(|| psd::welch(&x, fs, nperseg))?;
    psd_tuple(py, p)
}

fn bins_arg(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    Ok(args::usize_arg(
        obj,
        "bins_per_decade",
        1,
        1 << 20,
        "must be an int in [1, 2**20]",
    )?)
}

/// Averages a PSD in logarithmic frequency bins (edges at 10^(j/bins_per_decade) Hz, the
/// arithmetic mean of the densities at the geometric mean of the frequencies; f = 0 and
/// empty bins skipped) → (freqs [Hz], psd [unit²/Hz]), for plotting.
#[pyfunction]
#[pyo3(signature = (freqs, psd, bins_per_decade=10))]
pub fn log_bin<'py>(
    py: Python<'py>,
    freqs: &Bound<'py, PyAny>,
    psd: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = bins_arg)] bins_per_decade: usize,
) -> Result<Bound<'py, PyTuple>> {
    let p = Psd {
        freqs: args::float_vec(freqs, "freqs")?,
        psd: args::float_vec(psd, "psd")?,
    };
    let out = py.detach(|| psd::log_bin(&p, bins_per_decade))?;
    psd_tuple(py, out)
}

/// The result of identify: the five IEEE Std 952 coefficients with 1-σ uncertainties.
///
/// Each of q, n, b, k, r is (value, sigma) in SI, the unit of the matching NoiseModel field
/// (Q unit·s, N unit·√s, B unit, K unit/√s, R unit/s). A coefficient pinned at zero has
/// value 0 and, as sigma, a one-sided 1-σ upper bound (inf when the curve is too short).
#[pyclass(frozen, module = "pyalign._pyalign")]
#[derive(Debug, Clone)]
pub struct NoiseFit {
    inner: ident::Fit,
}

#[pymethods]
impl NoiseFit {
    /// The fitted NoiseModel (the five IEEE fields set).
    #[getter]
    fn model(&self) -> NoiseModel {
        NoiseModel {
            inner: self.inner.model.clone(),
        }
    }

    /// Quantization Q (value, sigma) [unit·s].
    #[getter]
    fn q(&self) -> Estimate {
        estimate(&self.inner.q)
    }

    /// Angle/velocity random walk N (value, sigma) [unit·√s].
    #[getter]
    fn n(&self) -> Estimate {
        estimate(&self.inner.n)
    }

    /// Bias instability B (value, sigma) [unit].
    #[getter]
    fn b(&self) -> Estimate {
        estimate(&self.inner.b)
    }

    /// Rate/acceleration random walk K (value, sigma) [unit/√s].
    #[getter]
    fn k(&self) -> Estimate {
        estimate(&self.inner.k)
    }

    /// Rate ramp R (value, sigma) [unit/s].
    #[getter]
    fn r(&self) -> Estimate {
        estimate(&self.inner.r)
    }

    /// Number of weighted least-squares fits done.
    #[getter]
    fn iterations(&self) -> usize {
        self.inner.iterations
    }

    /// Number of taus fitted.
    #[getter]
    fn taus_used(&self) -> usize {
        self.inner.taus_used
    }

    /// Weighted residual sum of squares of the last fit (≈ taus_used − free terms when the
    /// five-term model fits).
    #[getter]
    fn chi2(&self) -> f64 {
        self.inner.chi2
    }

    fn __repr__(&self) -> String {
        let f = &self.inner;
        format!(
            "NoiseFit(q={:?}, n={:?}, b={:?}, k={:?}, r={:?}, chi2={}, taus_used={})",
            estimate(&f.q),
            estimate(&f.n),
            estimate(&f.b),
            estimate(&f.k),
            estimate(&f.r),
            f.chi2,
            f.taus_used
        )
    }
}

/// Fits the five IEEE Std 952 terms (Q, N, B, K, R) to an ADEV or OADEV curve: weighted,
/// non-negative, iteratively re-weighted least squares.
///
/// curve: an AllanDeviation (weighted by its edf); an AllanTools (taus, devs, errs, ns)
///     tuple (or (taus, devs[, errs])); an object with taus and devs attributes (and
///     errs or edf, e.g. read_stable32's); or the taus [s] with devs= given.
/// devs: the Allan deviations [unit] at the taus, when curve is the taus.
/// errs: 1-σ errors of devs [unit], weighting as edf = devs²/(2 errs²).
/// edf: equivalent chi-squared degrees of freedom of each dev.
/// Without errs or edf, all points weigh the same relatively and the sigmas come from the
/// scatter of the residuals (docs/allan.md, "identify from any curve").
#[pyfunction]
#[pyo3(signature = (curve, devs=None, *, errs=None, edf=None))]
pub fn identify(
    py: Python<'_>,
    curve: &Bound<'_, PyAny>,
    devs: Option<&Bound<'_, PyAny>>,
    errs: Option<&Bound<'_, PyAny>>,
    edf: Option<&Bound<'_, PyAny>>,
) -> Result<NoiseFit> {
    let [devs, errs, edf] = [devs, errs, edf].map(|a| a.filter(|a| !a.is_none()));
    if let Ok(c) = curve.cast::<AllanDeviation>() {
        if devs.is_some() || errs.is_some() || edf.is_some() {
            return Err(invalid(
                "curve",
                "an AllanDeviation",
                "carries its own devs and edf: give devs, errs or edf only with taus",
            ));
        }
        let c = c.get().inner.clone();
        return Ok(NoiseFit {
            inner: py.detach(|| ident::fit(&c))?,
        });
    }
    let p = CurvePoints::read(curve, devs, errs, edf)?;
    let weights = match &p.weights {
        Some((true, v)) => ident::Weights::Edf(v),
        Some((false, v)) => ident::Weights::Errors(v),
        None => ident::Weights::Unknown,
    };
    Ok(NoiseFit {
        inner: py.detach(|| ident::fit_curve(&p.taus, &p.devs, weights))?,
    })
}

/// A curve given as arrays: taus, devs and the edf (`true`) or errs (`false`), if any.
struct CurvePoints {
    taus: Vec<f64>,
    devs: Vec<f64>,
    weights: Option<(bool, Vec<f64>)>,
}

impl CurvePoints {
    /// The arrays of `identify`'s arguments (see there), each error naming its argument.
    fn read(
        curve: &Bound<'_, PyAny>,
        devs: Option<&Bound<'_, PyAny>>,
        errs: Option<&Bound<'_, PyAny>>,
        edf: Option<&Bound<'_, PyAny>>,
    ) -> Result<Self> {
        if errs.is_some() && edf.is_some() {
            return Err(invalid(
                "errs",
                "given with edf",
                "give errs or edf, not both",
            ));
        }
        let mut errs = errs.cloned();
        let mut edf = edf.cloned();
        // The arrays, and their names in messages: `curve` is the taus when `devs` is given.
        let (taus, devs, names) = if let Some(devs) = devs {
            (curve.clone(), devs.clone(), ["curve", "devs"])
        } else if let (Some(t), Some(d)) = (curve.getattr_opt("taus")?, curve.getattr_opt("devs")?)
        {
            if let Some(stat) = curve.getattr_opt("statistic")?.filter(|s| !s.is_none()) {
                let stat = args::text(&stat, "curve.statistic")?;
                args::choice(&stat, "curve.statistic", &["adev", "oadev"])?;
            }
            if errs.is_none() && edf.is_none() {
                edf = curve.getattr_opt("edf")?.filter(|a| !a.is_none());
                if edf.is_none() {
                    errs = curve.getattr_opt("errs")?.filter(|a| !a.is_none());
                }
            }
            (t, d, ["curve.taus", "curve.devs"])
        } else {
            let items = args::items(
                curve,
                "curve",
                "an AllanDeviation, a (taus, devs[, errs[, ns]]) tuple or an object with taus and devs",
                4,
                |_, item| Ok(item),
            )?;
            if items.len() < 2 {
                return Err(invalid(
                    "curve",
                    format!("a sequence of {} items", items.len()),
                    "must be (taus, devs[, errs[, ns]]) as AllanTools returns",
                ));
            }
            if items.len() >= 3 && errs.is_none() && edf.is_none() {
                errs = Some(items[2].clone()).filter(|a| !a.is_none());
            }
            (items[0].clone(), items[1].clone(), ["curve[0]", "curve[1]"])
        };
        let weights = match (edf, errs) {
            (Some(e), _) => Some((true, args::float_vec(&e, "edf")?)),
            (None, Some(e)) => Some((false, args::float_vec(&e, "errs")?)),
            (None, None) => None,
        };
        Ok(CurvePoints {
            taus: args::float_vec(&taus, names[0])?,
            devs: args::float_vec(&devs, names[1])?,
            weights,
        })
    }
}

/// Identifies the IEEE terms of a rate record (a sensor log): the overlapping Allan
/// deviation at octave taus, then identify.
///
/// data: rate samples [unit, e.g. rad/s], 1-D, finite, ≥ 3. fs: sample rate [Hz].
#[pyfunction]
#[pyo3(signature = (data, fs=1.0))]
pub fn identify_from_rate(
    py: Python<'_>,
    data: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = named::fs)] fs: f64,
) -> Result<NoiseFit> {
    let x = args::float_vec(data, "data")?;
    Ok(NoiseFit {
        inner: py.detach(|| ident::from_rate_data(&x, fs))?,
    })
}

/// The classic IEEE Std 952 graphical read-off of an ADEV/OADEV curve → dict with
/// "n" = σ(1 s) [unit·√s], "k" = σ(3 s) [unit/√s], "b" = min σ / 0.6643 [unit]; each None
/// when outside the curve (b: when the curve has no interior minimum).
///
/// curve: as `identify`'s — an AllanDeviation, an AllanTools (taus, devs, errs, ns)
/// tuple, an object with taus and devs (read_stable32's), or taus [s] with devs= [unit].
#[pyfunction]
#[pyo3(signature = (curve, devs=None))]
pub fn slope_readoff<'py>(
    py: Python<'py>,
    curve: &Bound<'py, PyAny>,
    devs: Option<&Bound<'py, PyAny>>,
) -> Result<Bound<'py, PyDict>> {
    let devs = devs.filter(|d| !d.is_none());
    let r = if let Ok(c) = curve.cast::<AllanDeviation>() {
        if devs.is_some() {
            return Err(invalid(
                "curve",
                "an AllanDeviation",
                "carries its own devs: give devs only with taus",
            ));
        }
        ident::slope_readoff(&c.get().inner)?
    } else {
        let p = CurvePoints::read(curve, devs, None, None)?;
        ident::slope_readoff_curve(&p.taus, &p.devs)?
    };
    let d = PyDict::new(py);
    d.set_item("n", r.n)?;
    d.set_item("k", r.k)?;
    d.set_item("b", r.b)?;
    Ok(d)
}
