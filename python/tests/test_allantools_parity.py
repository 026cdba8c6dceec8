"""Drop-in parity with AllanTools: tau lists, confidence intervals, frequency <-> phase.

Every combination of statistic x data length x sample rate x tau list x data type is run
through both libraries; the results must be the same taus, the same ns and devs to
1e-9 relative (the two sum in different orders: rounding is ~1e-13 on these lengths),
or both must raise. The one deliberate difference left (a negative or NaN tau is a
ValueError, AllanTools drops it) is asserted on its own below.
"""

import contextlib
import inspect
import io
import itertools
import math

import allantools
import numpy as np
import pytest
import scipy.stats

import pyalign

FUNCS = ["adev", "oadev", "mdev", "tdev", "hdev", "ohdev"]
# Summation order differs (numpy's pairwise sums vs ours): rounding ~1e-13 here.
RTOL = 1e-9


def tau_lists(n, rate):
    """Tau lists of every kind AllanTools accepts, in seconds, for n data at rate Hz."""
    t0 = 1.0 / rate
    return {
        "too_long": [t0, 2 * t0, 10 * n * t0],
        "too_short": [0.2 * t0, t0, 3 * t0],
        "zero": [0.0, t0],
        "non_integer": [1.3 * t0, 2.5 * t0, 3.5 * t0, 2.7 * t0],
        "duplicate_unsorted": [3 * t0, t0, 3 * t0, 2 * t0],
        "longest_and_beyond": [t0 * m for m in range(1, n + 2)],
        "inf": [np.inf, t0],
        "huge": [1e300, 2 * t0],
        "none_in_range": [5.0 * n * t0, 9.0 * n * t0],
        "none_too_short": [0.1 * t0, 0.4 * t0],
        "empty_list": [],
        "octave": "octave",
        "decade": "decade",
        "log10": "log10",
        "all": "all",
        "default": None,
    }


def theirs(func, data, rate, data_type, taus):
    """AllanTools' result, or the exception it raised (its prints silenced)."""
    with contextlib.redirect_stdout(io.StringIO()):
        try:
            return getattr(allantools, func)(data, rate=rate, data_type=data_type, taus=taus)
        except Exception as e:  # AllanTools raises UserWarning, IndexError, ...
            return e


def ours(func, data, rate, data_type, taus):
    try:
        return getattr(pyalign, func)(data, rate=rate, data_type=data_type, taus=taus)
    except ValueError as e:
        return e


def difference(a, b):
    """None when the two results agree (or both raised), else a description."""
    if isinstance(a, Exception) or isinstance(b, Exception):
        if isinstance(a, Exception) and isinstance(b, Exception):
            return None
        return f"allantools {a!r:.60} vs pyalign {b!r:.120}"
    if not np.array_equal(a[0], b[0]):
        return f"taus {a[0]} vs {b[0]}"
    if not np.array_equal(a[3], b[3]):
        return f"ns {a[3]} vs {b[3]}"
    if not np.allclose(a[1], b[1], rtol=RTOL, atol=0):
        return f"devs {a[1]} vs {b[1]}"
    if not np.allclose(a[2], b[2], rtol=RTOL, atol=0):
        return f"errs {a[2]} vs {b[2]}"
    return None


def test_every_tau_list_gives_allantools_result():
    rng = np.random.default_rng(16)
    diffs, total = [], 0
    for n in [3, 4, 5, 6, 7, 10, 17, 33, 100, 257]:
        data = rng.standard_normal(n)
        for rate, func, data_type in itertools.product(
            [1.0, 4.0], FUNCS, ["freq", "phase"]
        ):
            for name, taus in tau_lists(n, rate).items():
                # AllanTools takes an explicit list as an array (or a list).
                t_arg = np.array(taus) if isinstance(taus, list) and taus else taus
                a = theirs(func, data, rate, data_type, t_arg)
                b = ours(func, data, rate, data_type, taus)
                total += 1
                d = difference(a, b)
                if d is not None:
                    diffs.append(f"{func} n={n} rate={rate} {data_type} {name}: {d}")
    assert total == 10 * 2 * 6 * 2 * 16
    assert diffs == [], f"{len(diffs)} of {total} differ:\n" + "\n".join(diffs[:20])


def test_no_tau_left_is_a_value_error_naming_taus():
    data = np.random.default_rng(1).standard_normal(50)
    # AllanTools raises a bare UserWarning here; we raise a ValueError saying why.
    assert isinstance(theirs("oadev", data, 1.0, "freq", np.array([1000.0])), UserWarning)
    with pytest.raises(ValueError, match=r"taus: none of the 1 listed taus .* at most 24 s"):
        pyalign.oadev(data, taus=[1000.0])


@pytest.mark.parametrize("bad", [-1.0, np.nan, -np.inf])
def test_negative_or_nan_tau_is_an_error_where_allantools_drops_it(bad):
    # The one remaining difference: a NaN or negative averaging time is a bug in the
    # caller's list, which AllanTools hides by computing a shorter curve.
    data = np.random.default_rng(2).standard_normal(50)
    t = theirs("oadev", data, 1.0, "freq", np.array([bad, 2.0]))
    np.testing.assert_array_equal(t[0], [2.0])
    with pytest.raises(ValueError, match=r"taus = .*: must be >= 0 s and not NaN"):
        pyalign.oadev(data, taus=[bad, 2.0])


# --- ci= -----------------------------------------------------------------------------


@pytest.mark.parametrize("ci", [0.5, 0.6827, 0.9, 0.95, 0.99, 0.999])
def test_ci_matches_allantools_confidence_interval(white, ci):
    d = pyalign.allan_deviation(white[:5000], rate=10.0, statistic="oadev", ci=ci)
    assert d.ci == ci
    for k in range(len(d)):
        lo, hi = allantools.confidence_interval(d.devs[k], d.edf[k], ci=ci)
        # Both invert the chi-squared CDF (statrs vs scipy), to ~1e-12 relative.
        assert d.dev_low[k] == pytest.approx(lo, rel=1e-9)
        assert d.dev_high[k] == pytest.approx(hi, rel=1e-9)


@pytest.mark.parametrize("ci", [0.1, 0.3, 0.6827, 0.95])
def test_ci_is_the_chi2_interval_of_nist_sp1065_eq45(white, ci):
    # dev_low² = edf·dev²/χ²(1 − p), dev_high² = edf·dev²/χ²(p), p = (1 − ci)/2, at every
    # ci (AllanTools takes ci < 0.5 as 1 − ci: not compared there).
    d = pyalign.allan_deviation(white[:5000], rate=10.0, statistic="adev", ci=ci)
    p = (1 - ci) / 2
    lo = d.devs * np.sqrt(d.edf / scipy.stats.chi2.ppf(1 - p, d.edf))
    hi = d.devs * np.sqrt(d.edf / scipy.stats.chi2.ppf(p, d.edf))
    np.testing.assert_allclose(d.dev_low, lo, rtol=1e-9)
    np.testing.assert_allclose(d.dev_high, hi, rtol=1e-9)


def test_default_ci_is_one_sigma_and_changes_nothing_else(white):
    a = pyalign.allan_deviation(white[:5000], rate=10.0)
    b = pyalign.allan_deviation(white[:5000], rate=10.0, ci=0.95)
    # The default shown in the signature is the one used (ONE_SIGMA_CI), = erf(1/√2).
    default = inspect.signature(pyalign.allan_deviation).parameters["ci"].default
    assert a.ci == default == pytest.approx(math.erf(1 / math.sqrt(2)), rel=1e-15)
    for name in ("taus", "devs", "errs", "ns", "edf", "alpha"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert (b.dev_low < a.dev_low).all() and (b.dev_high > a.dev_high).all()


@pytest.mark.parametrize("ci", [0.0, 1.0, -0.5, 1.5, np.nan, np.inf])
def test_ci_out_of_range_is_a_value_error(ci):
    with pytest.raises(ValueError, match=r"ci = .*: must be in \(0, 1\), both ends excluded"):
        pyalign.allan_deviation(np.ones(100) + np.arange(100) % 3, ci=ci)


def test_ci_of_wrong_type_is_a_type_error():
    with pytest.raises(TypeError, match="ci must be a real number, not str"):
        pyalign.allan_deviation(np.arange(100) % 3, ci="0.9")


# --- frequency <-> phase ---------------------------------------------------------------


@pytest.mark.parametrize("n", [1, 2, 3, 1000])
@pytest.mark.parametrize("rate", [1.0, 7.5])
def test_frequency2phase_is_allantools(n, rate):
    y = 1e3 + np.random.default_rng(n).standard_normal(n)
    x = pyalign.frequency2phase(y, rate)
    t = allantools.frequency2phase(y, rate)
    assert x.shape == (n + 1,) and x[0] == 0.0
    # The means are summed in different orders: ~1e-16 relative of 1e3, carried through
    # the cumulative sum; 1e-12 of the phase's scale bounds that.
    np.testing.assert_allclose(x, t, rtol=1e-12, atol=1e-12 * np.abs(t).max())


@pytest.mark.parametrize("n", [0, 1, 2, 1000])
def test_phase2frequency_is_allantools(n):
    x = np.cumsum(np.random.default_rng(n).standard_normal(n))
    y = pyalign.phase2frequency(x, 4.0)
    # The same two operations as numpy: bit for bit.
    np.testing.assert_array_equal(y, allantools.phase2frequency(x, 4.0))
    assert y.shape == (max(n - 1, 0),)


def test_frequency_phase_round_trip_removes_the_mean():
    y = 5.0 + np.random.default_rng(3).standard_normal(200)
    back = pyalign.phase2frequency(pyalign.frequency2phase(y, 2.0), 2.0)
    np.testing.assert_allclose(back, y - y.mean(), rtol=0, atol=1e-12)


@pytest.mark.parametrize("func,arg", [("frequency2phase", "freqdata"), ("phase2frequency", "phase")])
def test_conversions_reject_bad_input_by_name(func, arg):
    f = getattr(pyalign, func)
    with pytest.raises(ValueError, match=rf"{arg}\[1\] = NaN: data must be finite"):
        f([1.0, np.nan, 2.0], 1.0)
    with pytest.raises(ValueError, match=r"rate = 0: must be finite and > 0"):
        f([1.0, 2.0], 0.0)
    with pytest.raises(ValueError, match=arg):
        f([[1.0, 2.0]], 1.0)
