"""pyalign.powerlaw_psd_gaussian: PyPI colorednoise's call (signature, PSD, normalisation,
fmin, size tuples, random_state) — checked against the theory and against colorednoise."""

import colorednoise
import numpy as np
import pytest
import scipy.signal

import pyalign

EXPONENTS = [0.0, 0.5, 1.0, 1.5, 2.0]


def _amplitudes(exponent, n, fmin=0.0):
    """colorednoise's Fourier amplitudes f_k^(-exponent/2), k = 0..n/2, clamped below
    max(fmin, 1/n) (written out here from its documented rules, not from pyalign)."""
    f = np.fft.rfftfreq(n)
    floor = f[np.argmax(f >= max(fmin, 1.0 / n))]
    return np.maximum(f, floor) ** (-exponent / 2.0)


def _mean_square_law(exponent, n):
    """Exact mean and standard deviation of one row's mean square (1/n) Σ y_t² under
    colorednoise's construction, by Parseval: (1/n) Σ y² = (X_0² + 2 Σ' |X_k|² + X_N²) /
    (n² σ²) with X_0 = √2 s_0 a, X_k = s_k (a + i b), X_N = √2 s_N a (even n), a, b ~ N(0, 1),
    σ = 2 √(Σ_{k≥1} w_k²)/n (w the amplitudes, the Nyquist one halved for even n). Each
    term is a scaled χ²: 2 s² χ²₁ (mean 2 s², variance 8 s⁴) or 2 s² χ²₂ (mean 4 s²,
    variance 16 s⁴). The mean is not exactly 1: σ leaves out the DC term (1.30 for
    exponent 2, where the DC amplitude equals the 1/n one)."""
    s = _amplitudes(exponent, n)
    w = s[1:].copy()
    w[-1] *= (1 + n % 2) / 2
    norm = 4 * np.sum(w**2)  # n² σ²
    real = [0, len(s) - 1] if n % 2 == 0 else [0]
    mean = np.full(len(s), 4.0) * s**2
    var = np.full(len(s), 16.0) * s**4
    mean[real] = 2 * s[real] ** 2
    var[real] = 8 * s[real] ** 4
    return mean.sum() / norm, np.sqrt(var.sum()) / norm


@pytest.mark.parametrize("exponent", EXPONENTS)
def test_psd_slope_is_minus_exponent(exponent):
    rows, n, nperseg = 16, 1 << 14, 1 << 10
    y = pyalign.powerlaw_psd_gaussian(exponent, (rows, n), random_state=5)
    f, p = scipy.signal.welch(y, nperseg=nperseg, axis=-1)
    p = p.mean(axis=0)
    # Fit between 8 bins (Hann leakage of the steep laws stays below 1 % there) and 0.4.
    keep = (f >= 8 / nperseg) & (f <= 0.4)
    lf, lp = np.log(f[keep]), np.log(p[keep])
    slope = np.polyfit(lf, lp, 1)[0]
    # Each bin averages K = rows × (2 n/nperseg − 1) half-overlapping Hann segments; with
    # Welch's overlap correlation (≈ 1.06 for Hann at 50 %) ln p has sd ≈ √(1.06/K).
    # Neighbouring Hann bins are correlated (ρ ≈ 0.5 for adjacent, ~0 beyond), about
    # doubling the variance of a fitted slope: sd_slope ≈ √2 · sd_ln / √Σ(ln f − mean)².
    k = rows * (2 * n // nperseg - 1)
    sd = np.sqrt(2 * 1.06 / k) / np.sqrt(np.sum((lf - lf.mean()) ** 2))
    assert abs(slope + exponent) < 5 * sd, (slope, sd)


@pytest.mark.parametrize("exponent", EXPONENTS)
@pytest.mark.parametrize("n", [4096, 4095])
def test_mean_square_is_colorednoises(exponent, n):
    # The exact law of one row's mean square (module helper): its mean over R rows is within
    # 5 standard errors of the exact mean, for pyalign and for colorednoise alike. The
    # long-memory laws (exponent → 2) have the larger spread, here computed exactly.
    rows = 400
    mean, sd = _mean_square_law(exponent, n)
    tol = 5 * sd / np.sqrt(rows)
    for y in (
        pyalign.powerlaw_psd_gaussian(exponent, (rows, n), random_state=11),
        colorednoise.powerlaw_psd_gaussian(exponent, (rows, n), random_state=11),
    ):
        ms = np.mean(y**2, axis=-1)
        assert abs(ms.mean() - mean) < tol, (ms.mean(), mean, tol)
        # The spread across rows is the exact one too (sd of a sample sd: ≈ sd/√(2R) for
        # near-Gaussian rows; 5 of those, and × 3 for the skewed χ² of the steep laws).
        assert abs(ms.std() - sd) < 15 * sd / np.sqrt(2 * rows), (ms.std(), sd)
    # Unit variance where colorednoise promises it (no DC excess beyond 1/n for white).
    if exponent == 0.0:
        assert mean == pytest.approx(1.0, abs=2.0 / n)


def test_psd_matches_colorednoises_bin_by_bin():
    # Same distribution: the averaged Welch PSDs of the two agree in every bin within
    # 5 sd of the difference of two independent means of K ≈ 16·31 segments each.
    rows, n, nperseg = 16, 1 << 14, 1 << 9
    for exponent in (0.7, 1.3):
        a = pyalign.powerlaw_psd_gaussian(exponent, (rows, n), random_state=3)
        b = colorednoise.powerlaw_psd_gaussian(exponent, (rows, n), random_state=3)
        f, pa = scipy.signal.welch(a, nperseg=nperseg, axis=-1)
        _, pb = scipy.signal.welch(b, nperseg=nperseg, axis=-1)
        ratio = pa.mean(axis=0)[2:] / pb.mean(axis=0)[2:]
        k = rows * (2 * n // nperseg - 1)
        assert np.all(np.abs(np.log(ratio)) < 5 * np.sqrt(2 * 1.06 / k)), exponent


def test_fmin_flattens_the_psd_below_it():
    rows, n, nperseg, fmin = 16, 1 << 14, 1 << 12, 0.02
    y = pyalign.powerlaw_psd_gaussian(2.0, (rows, n), fmin=fmin, random_state=8)
    f, p = scipy.signal.welch(y, nperseg=nperseg, axis=-1)
    p = p.mean(axis=0)
    below = (f >= 4 / nperseg) & (f <= fmin / 2)
    above = (f >= 2 * fmin) & (f <= 0.4)
    k = rows * (2 * n // nperseg - 1)
    for band, want in ((below, 0.0), (above, -2.0)):
        lf, lp = np.log(f[band]), np.log(p[band])
        slope = np.polyfit(lf, lp, 1)[0]
        sd = np.sqrt(2 * 1.06 / k) / np.sqrt(np.sum((lf - lf.mean()) ** 2))
        assert abs(slope - want) < 5 * sd, (want, slope, sd)
    # The flat level is the law's at fmin: within 5 sd of the band mean of ln p.
    level = np.exp(np.mean(np.log(p[below])))
    at_fmin = np.exp(np.mean(np.log(p[above]) + 2 * np.log(f[above]))) * fmin**-2
    assert abs(np.log(level / at_fmin)) < 0.25  # Hann smoothing near fmin: a few %.
    # fmin = 0.5: white noise, as colorednoise documents (odd n too, where it gives inf).
    for n in (1000, 1001):
        w = pyalign.powerlaw_psd_gaussian(2.0, (50, n), fmin=0.5, random_state=1)
        f, p = scipy.signal.welch(w, nperseg=100, axis=-1)
        # Bin 1 left out: the mean removal of welch's detrend lowers it (by ~16 % here).
        p = p.mean(axis=0)[2:-1]
        assert np.all(np.abs(np.log(p / p.mean())) < 5 * np.sqrt(1.06 / (50 * 19))), n


def test_size_tuples_give_the_shape_and_independent_rows():
    y = pyalign.powerlaw_psd_gaussian(1.0, (3, 4, 1000), random_state=2)
    assert y.shape == (3, 4, 1000) and y.dtype == np.float64
    assert pyalign.powerlaw_psd_gaussian(1.0, [7], random_state=2).shape == (7,)
    assert pyalign.powerlaw_psd_gaussian(1.0, np.int64(9), random_state=2).shape == (9,)
    # Independent rows: white rows' correlations are N(0, 1/n); the largest of the 1225
    # pairs stays within 5/√n (P(|z| > 5) · 1225 ≈ 7e-4).
    n = 4096
    w = pyalign.powerlaw_psd_gaussian(0.0, (50, n), random_state=4)
    r = np.corrcoef(w)[np.triu_indices(50, 1)]
    assert np.max(np.abs(r)) < 5 / np.sqrt(n)


def test_random_state_reproduces():
    f = pyalign.powerlaw_psd_gaussian
    np.testing.assert_array_equal(f(1.0, 500, random_state=7), f(1.0, 500, random_state=7))
    assert not np.array_equal(f(1.0, 500, random_state=7), f(1.0, 500, random_state=8))
    assert not np.array_equal(f(1.0, 500), f(1.0, 500))  # None: fresh entropy
    for make in (np.random.default_rng, np.random.RandomState):
        g, h = make(3), make(3)
        a = f(1.0, 500, random_state=g)
        np.testing.assert_array_equal(a, f(1.0, 500, random_state=h))
        # The generator advanced: the next call differs, and the state still agrees.
        b = f(1.0, 500, random_state=g)
        assert not np.array_equal(a, b)
        np.testing.assert_array_equal(b, f(1.0, 500, random_state=h))


@pytest.mark.parametrize(
    "kwargs,error,message",
    [
        (dict(exponent=float("nan"), size=8), ValueError, "exponent = NaN"),
        (dict(exponent=float("inf"), size=8), ValueError, "exponent = inf"),
        (dict(exponent="1", size=8), TypeError, "exponent must be a real number"),
        (dict(exponent=1, size=0), ValueError, "size = 0"),
        (dict(exponent=1, size=-3), ValueError, "size = -3"),
        (dict(exponent=1, size=1), ValueError, "size = 1: must end with at least 2"),
        (dict(exponent=1, size=(4, 0, 8)), ValueError, "size[1] = 0"),
        (dict(exponent=1, size=()), ValueError, "size = (): must hold at least one axis"),
        (dict(exponent=1, size=8.0), TypeError, "size must be an int or a tuple of ints"),
        (dict(exponent=1, size="8"), TypeError, "size must be an int or a tuple of ints"),
        (dict(exponent=1, size=(2, 8.0)), TypeError, "size[1] must be an int"),
        (dict(exponent=1, size=(1 << 30, 1 << 20)), ValueError, "at most 2**40 samples"),
        (dict(exponent=1, size=8, fmin=-0.1), ValueError, "fmin = -0.1: must be in [0, 0.5]"),
        (dict(exponent=1, size=8, fmin=0.6), ValueError, "fmin = 0.6"),
        (dict(exponent=1, size=8, fmin="0"), TypeError, "fmin must be a real number"),
        (dict(exponent=1, size=8, random_state=-1), ValueError, "random_state = -1"),
        (dict(exponent=1, size=8, random_state=1 << 64), ValueError, "random_state = "),
        (dict(exponent=1, size=8, random_state="x"), TypeError, "random_state must be None"),
        (dict(exponent=1, size=8, random_state=1.5), TypeError, "random_state must be None"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, error, message):
    with pytest.raises(error) as e:
        pyalign.powerlaw_psd_gaussian(**kwargs)
    assert message in str(e.value)


def test_any_finite_exponent_is_finite_output():
    # Amplitudes are scaled in logarithms: no overflow for steep laws.
    for exponent in (-4.0, 40.0, 300.0):
        y = pyalign.powerlaw_psd_gaussian(exponent, 1 << 12, random_state=1)
        assert np.isfinite(y).all(), exponent
