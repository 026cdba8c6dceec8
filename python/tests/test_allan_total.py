"""The total deviations and Theo1 against AllanTools (taus, devs, errs, ns), and their
bad-input errors."""

import allantools
import numpy as np
import pytest

from test_allan import assert_matches_allantools

import pyalign

FUNCS = ["totdev", "mtotdev", "ttotdev", "htotdev", "theo1"]
# assert_matches_allantools: 1e-9, relative. The sums run in another order than
# AllanTools' numpy/Python loops (rounding ~1e-15); 1e-9 is far above that and far below
# any difference of formula or convention.
# AllanTools' MTOTDEV, HTOTDEV and Theo1 are pure-Python O(N·m) loops per tau: 256
# points keep each comparison well under a second.
N = 256


def _pink(n: int, seed: int) -> np.ndarray:
    """Flicker (1/f power) noise: white noise shaped by 1/sqrt(f) in the frequency domain."""
    spectrum = np.fft.rfft(np.random.default_rng(seed).standard_normal(n))
    f = np.arange(spectrum.size, dtype=float)
    f[0] = 1.0
    return np.fft.irfft(spectrum / np.sqrt(f), n)


DATA = {
    "white": np.random.default_rng(16).standard_normal(N),
    "red": np.cumsum(np.random.default_rng(17).standard_normal(N)),
    "pink": _pink(N, 18),
}


@pytest.mark.parametrize("func", FUNCS)
@pytest.mark.parametrize("kind", sorted(DATA))
@pytest.mark.parametrize("data_type", ["freq", "phase"])
@pytest.mark.parametrize("taus", ["octave", "decade", "log10"])
def test_agrees_with_allantools(func, kind, data_type, taus):
    data = DATA[kind]
    ours = getattr(pyalign, func)(data, rate=7.5, data_type=data_type, taus=taus)
    theirs = getattr(allantools, func)(data, rate=7.5, data_type=data_type, taus=taus)
    assert_matches_allantools(ours, theirs)


@pytest.mark.parametrize("func", FUNCS)
@pytest.mark.parametrize("data_type", ["freq", "phase"])
def test_agrees_with_allantools_on_all_taus(func, data_type):
    # Every averaging factor (Theo1: every even one) on a short red series.
    data = DATA["red"][:60]
    ours = getattr(pyalign, func)(data, rate=2.0, data_type=data_type, taus="all")
    theirs = getattr(allantools, func)(data, rate=2.0, data_type=data_type, taus="all")
    assert_matches_allantools(ours, theirs)


@pytest.mark.parametrize("func", FUNCS)
@pytest.mark.parametrize("data_type", ["freq", "phase"])
def test_agrees_with_allantools_on_listed_taus(func, data_type):
    # Taus in seconds at 10 Hz, unsorted, with duplicates after rounding (0.25 s and
    # 0.2 s are both m = 2: numpy rounds half to even); Theo1's are all even.
    if func == "theo1":
        taus = [6.0, 0.2, 0.25, 1.0, 4.0, 20.0]
    else:
        taus = [3.3, 0.1, 0.25, 0.26, 1.0, 6.0]
    data = DATA["pink"]
    ours = getattr(pyalign, func)(data, rate=10.0, data_type=data_type, taus=taus)
    theirs = getattr(allantools, func)(data, rate=10.0, data_type=data_type, taus=np.array(taus))
    assert_matches_allantools(ours, theirs)


def test_defaults_are_rate_one_hz_freq_data_octave_taus():
    data = DATA["white"]
    for func in FUNCS:
        theirs = getattr(allantools, func)(data, rate=1.0, data_type="freq", taus="octave")
        assert_matches_allantools(getattr(pyalign, func)(data), theirs)


@pytest.mark.parametrize("func", FUNCS)
def test_shapes_and_dtypes(func):
    taus, devs, errs, ns = getattr(pyalign, func)(DATA["white"], rate=100.0)
    k = len(taus)
    assert k >= 7
    for a, dtype in ((taus, np.float64), (devs, np.float64), (errs, np.float64), (ns, np.int64)):
        assert isinstance(a, np.ndarray) and a.shape == (k,) and a.dtype == dtype


@pytest.mark.parametrize("func", FUNCS)
@pytest.mark.parametrize(
    ("kwargs", "error", "names"),
    [
        ({"data": [1.0, 2.0]}, ValueError, "data"),
        ({"data": [1.0, float("nan"), 2.0, 3.0, 4.0]}, ValueError, "data"),
        ({"data": None}, TypeError, "data"),  # None is no array: TypeError, as for oadev
        ({"rate": 0.0}, ValueError, "rate"),
        ({"rate": "fast"}, TypeError, "rate"),
        ({"data_type": "time"}, ValueError, "data_type"),
        ({"taus": "weekly"}, ValueError, "taus"),
        ({"taus": [-1.0]}, ValueError, "taus"),
        ({"taus": [1e6]}, ValueError, "tau"),
    ],
)
def test_bad_input_names_the_parameter(func, kwargs, error, names):
    args = {"data": DATA["white"][:50], **kwargs}
    with pytest.raises(error, match=names):
        getattr(pyalign, func)(**args)


def test_theo1_drops_an_odd_listed_averaging_factor_as_allantools():
    ours = pyalign.theo1(DATA["white"], rate=1.0, taus=[2.0, 3.0])
    theirs = allantools.theo1(DATA["white"], rate=1.0, data_type="freq", taus=np.array([2.0, 3.0]))
    np.testing.assert_array_equal(ours[0], [2.0])
    np.testing.assert_array_equal(theirs[0], ours[0])
    np.testing.assert_allclose(ours[1], theirs[1], rtol=1e-9)
    # None left: an error naming taus (AllanTools returns empty arrays).
    with pytest.raises(ValueError, match=r"taus.*even"):
        pyalign.theo1(DATA["white"], rate=1.0, taus=[1.0, 3.0])
