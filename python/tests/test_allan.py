"""The Allan family against AllanTools, and the shapes, dtypes and units it returns."""

import allantools
import numpy as np
import pytest

import pyalign

FUNCS = ["oadev", "adev", "mdev", "hdev", "tdev", "ohdev"]
RTOL = 1e-9


def assert_matches_allantools(ours, theirs):
    taus, devs, errs, ns = ours
    t_taus, t_devs, t_errs, t_ns = theirs
    np.testing.assert_array_equal(taus, t_taus)
    np.testing.assert_array_equal(ns, t_ns)
    np.testing.assert_allclose(devs, t_devs, rtol=RTOL, atol=0)
    np.testing.assert_allclose(errs, t_errs, rtol=RTOL, atol=0)


@pytest.mark.parametrize("func", FUNCS)
@pytest.mark.parametrize("data_type", ["freq", "phase"])
@pytest.mark.parametrize("taus", ["octave", "decade", "log10", "all"])
def test_agrees_with_allantools(white, func, data_type, taus):
    # "all" evaluates every averaging factor: keep it to 1000 points.
    data = white[:1000] if taus == "all" else white
    rate = 7.5
    ours = getattr(pyalign, func)(data, rate=rate, data_type=data_type, taus=taus)
    theirs = getattr(allantools, func)(data, rate=rate, data_type=data_type, taus=taus)
    assert_matches_allantools(ours, theirs)


@pytest.mark.parametrize("func", FUNCS)
def test_agrees_with_allantools_on_listed_taus_and_colored_data(func):
    # Red (random-walk) rate data, taus in seconds, some duplicates after rounding.
    data = np.cumsum(np.random.default_rng(5).standard_normal(5000))
    taus = [0.1, 0.25, 0.26, 1.0, 3.3, 40.0]
    ours = getattr(pyalign, func)(data, rate=10.0, data_type="freq", taus=taus)
    theirs = getattr(allantools, func)(data, rate=10.0, data_type="freq", taus=np.array(taus))
    assert_matches_allantools(ours, theirs)


def test_defaults_are_rate_one_hz_freq_data_octave_taus(white):
    ours = pyalign.oadev(white)
    theirs = allantools.oadev(white, rate=1.0, data_type="freq", taus="octave")
    assert_matches_allantools(ours, theirs)
    assert_matches_allantools(pyalign.oadev(white, taus=None), theirs)


def test_input_need_not_be_float64(white):
    x = white[:2000]
    ref = pyalign.oadev(x, rate=2.0)
    for variant in (list(x), tuple(x)):
        np.testing.assert_array_equal(pyalign.oadev(variant, rate=2.0)[1], ref[1])
    x32 = x.astype(np.float32)
    np.testing.assert_array_equal(
        pyalign.oadev(x32)[1], pyalign.oadev(x32.astype(np.float64))[1]
    )
    ints = np.arange(100) % 7
    np.testing.assert_array_equal(
        pyalign.adev(ints)[1], pyalign.adev(ints.astype(float))[1]
    )
    # A non-contiguous view is read correctly.
    np.testing.assert_array_equal(pyalign.oadev(white[::2])[1], pyalign.oadev(white[::2].copy())[1])


@pytest.mark.parametrize("func", FUNCS)
def test_shapes_dtypes_and_units(white, func):
    taus, devs, errs, ns = getattr(pyalign, func)(white, rate=100.0)
    k = len(taus)
    assert k > 5
    for a, dtype in ((taus, np.float64), (devs, np.float64), (errs, np.float64), (ns, np.int64)):
        assert isinstance(a, np.ndarray) and a.shape == (k,) and a.dtype == dtype
    # Taus are m / rate in seconds, octave spaced from 1/rate.
    np.testing.assert_allclose(taus, 2.0 ** np.arange(k) / 100.0, rtol=1e-15)
    np.testing.assert_allclose(errs, devs / np.sqrt(ns), rtol=1e-15)
    assert (ns >= 2).all()


def test_allan_deviation_object(white):
    rate = 100.0
    d = pyalign.allan_deviation(white, rate=rate, statistic="oadev")
    k = len(d)
    assert d.statistic == "oadev"
    for name in ("taus", "devs", "errs", "edf", "dev_low", "dev_high"):
        a = getattr(d, name)
        assert a.shape == (k,) and a.dtype == np.float64, name
    assert d.ns.dtype == np.int64 and d.alpha.dtype == np.int32
    assert (d.dev_low < d.devs).all() and (d.devs < d.dev_high).all()
    assert (d.edf > 0).all()
    # White rate noise is identified as alpha = 0 where there are enough points.
    assert d.alpha[0] == 0
    # White rate noise of unit variance at 100 Hz: sigma(tau) = 1/sqrt(rate*tau).
    np.testing.assert_allclose(d.devs[:6], 1 / np.sqrt(rate * d.taus[:6]), rtol=0.05)
    for a, b in zip(d.as_tuple(), pyalign.oadev(white, rate=rate)):
        np.testing.assert_array_equal(a, b)
    assert "oadev" in repr(d)


def test_tdev_is_tau_mdev_over_sqrt3(white):
    taus, m, _, _ = pyalign.mdev(white, rate=4.0)
    t_taus, t, _, _ = pyalign.tdev(white, rate=4.0)
    np.testing.assert_array_equal(taus, t_taus)
    np.testing.assert_allclose(t, taus * m / np.sqrt(3), rtol=1e-12)


def test_phase_and_rate_input_are_equivalent(white):
    rate = 10.0
    phase = np.concatenate([[0.0], np.cumsum(white - white.mean()) / rate])
    a = pyalign.allan_deviation(white, rate=rate, data_type="freq")
    b = pyalign.allan_deviation(phase, rate=rate, data_type="phase")
    np.testing.assert_array_equal(a.taus, b.taus)
    np.testing.assert_allclose(a.devs, b.devs, rtol=1e-9)
    np.testing.assert_array_equal(a.alpha, b.alpha)
