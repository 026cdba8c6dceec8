"""Bad arguments raise ValueError naming the parameter (one test per kind of bad input), an
argument of the wrong type TypeError naming it (a table of every parameter); no Rust panic
ever reaches Python (test_fuzz_api.py)."""

import re

import numpy as np
import pytest

import pyalign

X = np.random.default_rng(0).standard_normal(500)


def raises(match):
    return pytest.raises(ValueError, match=match)


# --- data ----------------------------------------------------------------------------


def test_nan_in_data():
    y = X.copy()
    y[3] = np.nan
    with raises(r"data\[3\] = NaN: data must be finite"):
        pyalign.oadev(y)


def test_infinity_in_data():
    y = X.copy()
    y[-1] = np.inf
    with raises(r"data\[499\] = inf"):
        pyalign.welch(y)


def test_empty_data():
    with raises("data has 0 points"):
        pyalign.adev([])


def test_too_short_data():
    with raises("data has 3 points: at least 4 rate samples needed for hdev"):
        pyalign.hdev([1.0, 2.0, 3.0])


def test_two_dimensional_data():
    with raises(r"data = an array of shape \(10, 2\): must be a 1-D array"):
        pyalign.mdev(np.zeros((10, 2)))


def test_scalar_data():
    with raises("data = .*must be a 1-D array"):
        pyalign.oadev(3.0)


def test_non_numeric_data():
    with raises("data = .*must be a 1-D array of numbers"):
        pyalign.oadev(["a", "b", "c", "d"])


# --- scalars and choices ---------------------------------------------------------------


@pytest.mark.parametrize("rate", [0.0, -1.0, np.nan, np.inf])
def test_bad_rate(rate):
    with raises("rate = .*: must be finite and > 0"):
        pyalign.oadev(X, rate=rate)


def test_unknown_data_type():
    with raises(r'data_type = "frequency": must be one of "freq", "phase"'):
        pyalign.oadev(X, data_type="frequency")


def test_unknown_taus_keyword():
    with raises('taus = "log2": must be "octave", "decade", "log10", "all"'):
        pyalign.oadev(X, taus="log2")


def test_no_listed_tau_in_range():
    # A too-long tau among good ones is dropped (as AllanTools); only none left is an error.
    assert list(pyalign.oadev(X, taus=[1.0, 1000.0])[0]) == [1.0]
    with raises(
        r"taus: none of the 2 listed taus \(0.1 s to 1000 s\) is in range for 500 data "
        r"points: each must round to m = round\(tau \* rate\) >= 1 \(tau > 0.5 s\) and be "
        r"at most 249 s"
    ):
        pyalign.oadev(X, taus=[1000.0, 0.1])


@pytest.mark.parametrize("tau", [-2.0, np.nan, -np.inf])
def test_tau_negative_or_nan(tau):
    with raises("taus = .*: must be >= 0 s and not NaN"):
        pyalign.oadev(X, taus=[1.0, tau])


def test_empty_tau_array():
    # An empty list means octave, as in AllanTools; an empty array is refused.
    with raises("taus has 0 points"):
        pyalign.adev(X, taus=np.array([]))


def test_unknown_statistic():
    with raises('statistic = "totdev": must be one of "adev", "oadev"'):
        pyalign.allan_deviation(X, statistic="totdev")


def test_unknown_color():
    with raises("color = green: must be violet, blue, white, pink or red"):
        pyalign.colored_noise("green", 10)


def test_negative_level():
    with raises("h = -1: must be finite and >= 0"):
        pyalign.colored_noise("pink", 10, h=-1.0)


@pytest.mark.parametrize("n", [0, -5, 2**40 + 1, 2**70])
def test_bad_sample_count(n):
    with raises(r"n = .*: must be an int in \[1, 2\*\*40\]"):
        pyalign.colored_noise("white", n)


def test_sample_count_of_the_wrong_type():
    with pytest.raises(TypeError, match="n must be an int, not float"):
        pyalign.colored_noise("white", 10.0)


def test_unknown_method():
    with raises('method = "fft": must be one of "spectral", "fractional_difference"'):
        pyalign.colored_noise("red", 10, method="fft")


@pytest.mark.parametrize("seed", [-1, 2**64])
def test_bad_seed(seed):
    with raises(r"seed = .*: must be an int in \[0, 2\*\*64\)"):
        pyalign.colored_noise("red", 10, seed=seed)


@pytest.mark.parametrize("fs", [0.0, -3.0, np.nan])
def test_bad_sample_rate(fs):
    with raises("fs = .*: must be finite and > 0"):
        pyalign.colored_noise("white", 10, fs=fs)


def test_negative_noise_coefficient():
    with raises("random_walk = -0.001: must be finite and >= 0"):
        pyalign.NoiseModel(random_walk=-1e-3)


def test_bad_gauss_markov_term():
    with raises("gauss_markov.correlation_time = 0: must be finite and > 0"):
        pyalign.NoiseModel(gauss_markov=[(1e-3, 0.0)])


def test_bad_segment_length():
    with raises(r"nperseg = 501 \(data has 500 points\)"):
        pyalign.welch(X, nperseg=501)
    with raises(r"nperseg = -1: must be >= 2"):
        pyalign.welch(X, nperseg=-1)


def test_bad_bins_per_decade():
    with raises(r"bins_per_decade = 0: must be an int in \[1, 2\*\*20\]"):
        pyalign.log_bin([1.0, 2.0], [1.0, 1.0], 0)


def test_mismatched_psd_lengths():
    with raises("psd.psd = 1 values for 2 frequencies"):
        pyalign.log_bin([1.0, 2.0], [1.0])


def test_identify_needs_an_allan_variance():
    curve = pyalign.allan_deviation(X, statistic="mdev")
    with raises("adev.statistic = mdev: must be adev or oadev"):
        pyalign.identify(curve)


# --- scenarios and runs ------------------------------------------------------------------


def test_unknown_preset():
    with raises("preset = moon: must be one of: paper, navigation_grade"):
        pyalign.Scenario.preset("moon")


def test_unknown_toml_key():
    with raises("line 1, column 1: unknown field `runz`"):
        pyalign.Scenario.from_toml("runz = 5")


def test_malformed_toml():
    with raises("line 1"):
        pyalign.Scenario.from_toml("runs = = 5")


def test_out_of_range_toml_value():
    with raises(r"plant.site.latitude_deg = 95"):
        pyalign.Scenario.from_toml("[plant.site]\nlatitude_deg = 95.0")


def test_latitude_at_the_pole():
    with raises(r"latitude_deg = 89: .*impossible this close to a pole"):
        pyalign.Scenario.from_toml("[plant.site]\nlatitude_deg = 89.0")


@pytest.mark.parametrize("runs", [0, -1, 2**33])
def test_bad_runs(small, runs):
    with raises(r"runs = .*: must be an int in \[1, "):
        small.replace(runs=runs)


def test_bad_duration(small):
    with raises("duration_s = 0.005: must be a whole number"):
        small.replace(duration_s=0.005)


def test_unknown_case(small):
    with raises('cases = "pink": must be an index in \\[0, 2\\) or one of "none", "white"'):
        small.replace(cases=["pink"])


def test_empty_selection(small):
    with raises(r"algorithms = \[\]: must select at least one"):
        small.replace(algorithms=[])


def test_simulate_unknown_case(small):
    with raises('case = "violet": must be an index in \\[0, 2\\)'):
        pyalign.simulate(small, "violet", 0)


def test_simulate_algorithm_index_out_of_range(small):
    with raises("algorithm = 2: must be an index in \\[0, 2\\)"):
        pyalign.simulate(small, 0, 2)


def test_simulate_bad_run(small):
    with raises(r"run = -1: must be an int in \[0, 2\*\*32\)"):
        pyalign.simulate(small, 0, 0, run=-1)


def test_simulate_bad_every(small):
    with raises("every = 0: must be an int >= 1"):
        pyalign.simulate(small, 0, 0, every=0)


def test_montecarlo_bad_threads(small):
    with raises(r"threads = 0: must be None or an int in \[1, 4096\]"):
        pyalign.montecarlo(small, threads=0)


# --- no panics ------------------------------------------------------------------------------

EDGE_CALLS = [
    lambda: pyalign.oadev(np.full(100, 1e308)),
    lambda: pyalign.oadev(X, rate=1e-308),
    lambda: pyalign.oadev(X, rate=1e308),
    lambda: pyalign.oadev(np.zeros(100)),
    lambda: pyalign.oadev(X, taus=[1e300]),
    lambda: pyalign.mdev(X, taus="all"),
    lambda: pyalign.allan_deviation(np.zeros(10), statistic="ohdev"),
    lambda: pyalign.identify(pyalign.allan_deviation(np.zeros(100))),
    lambda: pyalign.identify_from_rate(np.ones(50)),
    lambda: pyalign.colored_noise("blue", 1, h=1e308, fs=1e308),
    lambda: pyalign.colored_noise("pink", 2, h=0.0),
    lambda: pyalign.noise(pyalign.NoiseModel(rate_ramp=1e300), 3, fs=1e-300),
    lambda: pyalign.welch([1.0, 2.0]),
    lambda: pyalign.log_bin([0.0], [1.0]),
    lambda: pyalign.NoiseModel.color_with_allan_deviation("violet", 1.0, 1e-9, 1.0),
    lambda: pyalign.Scenario.from_toml("duration_s = 1e308"),
    lambda: pyalign.Scenario.from_toml("[plant]\ndt_s = 1e-300"),
    lambda: pyalign.Scenario.preset().replace(tolerance_arcmin=float("nan")),
]


@pytest.mark.parametrize("call", EDGE_CALLS)
def test_edge_cases_return_or_raise_value_error_never_panic(call):
    try:
        call()
    except ValueError:
        pass

# Requests too big for memory (MemoryError): test_huge_requests.py.


# --- wrong types: TypeError naming the parameter -------------------------------------------

S = pyalign.Scenario.preset("paper").replace(
    runs=1, duration_s=1.0, cases=["white"], algorithms=["two_stage"]
)
M = pyalign.NoiseModel(random_walk=1e-3)
C = pyalign.allan_deviation(X)

# (call taking the bad value, the parameter its message must open with, the bad value).
# Array-likes (data, taus, freqs, psd) take whatever numpy converts; anything else is a
# ValueError naming them (above), but None, a TypeError.
TYPE_ERRORS = [
    (lambda v: pyalign.oadev(X, rate=v), "rate", "fast"),
    (lambda v: pyalign.adev(X, data_type=v), "data_type", 3),
    (lambda v: pyalign.allan_deviation(X, statistic=v), "statistic", None),
    (lambda v: pyalign.colored_noise(v, 10), "color", 1),
    (lambda v: pyalign.colored_noise("white", v), "n", 1.5),
    (lambda v: pyalign.colored_noise("white", 10, h=v), "h", "1"),
    (lambda v: pyalign.colored_noise("white", 10, fs=v), "fs", None),
    (lambda v: pyalign.colored_noise("white", 10, method=v), "method", b"spectral"),
    (lambda v: pyalign.colored_noise("white", 10, seed=v), "seed", 1.0),
    (lambda v: pyalign.noise(v, 10), "model", "white"),
    (lambda v: pyalign.welch(X, fs=v), "fs", []),
    (lambda v: pyalign.welch(X, nperseg=v), "nperseg", 2.5),
    (lambda v: pyalign.log_bin([1.0], [1.0], v), "bins_per_decade", "10"),
    (lambda v: pyalign.identify(v), "curve", None),
    (lambda v: pyalign.identify_from_rate(X, fs=v), "fs", {}),
    (lambda v: pyalign.slope_readoff(v), "curve", M),
    (lambda v: pyalign.NoiseModel(random_walk=v), "random_walk", "1e-3"),
    (lambda v: pyalign.NoiseModel(flicker_low_hz=v), "flicker_low_hz", 1j),
    (lambda v: pyalign.NoiseModel(gauss_markov=v), "gauss_markov", 3),
    (lambda v: pyalign.NoiseModel(gauss_markov=v), "gauss_markov[0]", [1.0]),
    (lambda v: pyalign.NoiseModel(gauss_markov=v), "gauss_markov[0].correlation_time", [(1.0, "a")]),
    (lambda v: pyalign.NoiseModel.from_color(v, 1.0, 1.0), "color", None),
    (lambda v: pyalign.NoiseModel.from_color("white", v, 1.0), "h", "x"),
    (lambda v: pyalign.NoiseModel.color_with_allan_deviation("red", 1.0, v, 1.0), "tau", "1"),
    (lambda v: pyalign.NoiseModel.color_with_allan_deviation("red", v, 1.0, 1.0), "sigma", []),
    (lambda v: M.allan_variance([1.0], v), "fs", None),
    (lambda v: M.psd_one_sided([1.0], v), "fs", "1"),
    (lambda v: M.scaled(v), "k", "2"),
    (lambda v: pyalign.Scenario.preset(v), "name", 1),
    (lambda v: pyalign.Scenario.from_toml(v), "text", b"runs = 1"),
    (lambda v: pyalign.Scenario.from_file(v), "path", 3),
    (lambda v: S.replace(name=v), "name", 3),
    (lambda v: S.replace(seed=v), "seed", "1"),
    (lambda v: S.replace(runs=v), "runs", 1.0),
    (lambda v: S.replace(duration_s=v), "duration_s", "60"),
    (lambda v: S.replace(tolerance_arcmin=v), "tolerance_arcmin", [3.0]),
    (lambda v: S.replace(trace_runs=v), "trace_runs", 0.5),
    (lambda v: S.replace(cases=v), "cases", "white"),
    (lambda v: S.replace(cases=v), "cases", [1.5]),
    (lambda v: S.replace(algorithms=v), "algorithms", 3),
    (lambda v: pyalign.simulate(v, 0, 0), "scenario", "paper"),
    (lambda v: pyalign.simulate(S, v, 0), "case", 0.5),
    (lambda v: pyalign.simulate(S, 0, v), "algorithm", None),
    (lambda v: pyalign.simulate(S, 0, 0, run=v), "run", "0"),
    (lambda v: pyalign.simulate(S, 0, 0, every=v), "every", 1.0),
    (lambda v: pyalign.montecarlo(v), "scenario", None),
    (lambda v: pyalign.montecarlo(S, threads=v), "threads", "2"),
    (lambda v: pyalign.run_shard(v, 0, 1), "scenario", 1),
    (lambda v: pyalign.run_shard(S, v, 1), "start", 0.0),
    (lambda v: pyalign.run_shard(S, 0, v), "stop", None),
    (lambda v: pyalign.run_shard(S, 0, 1, threads=v), "threads", 1.5),
    (lambda v: pyalign.merge_shards(v, []), "scenario", "paper"),
    (lambda v: pyalign.merge_shards(S, v), "shards", 3),
    (lambda v: pyalign.merge_shards(S, v), "shards", b"one shard"),
    (lambda v: pyalign.merge_shards(S, v), "shards[1]", [b"", 1.5]),
    (lambda v: pyalign.shard_range(v, 1, 1), "jobs", 1.0),
    (lambda v: pyalign.shard_range(10, v, 2), "k", "1"),
    (lambda v: pyalign.shard_range(10, 1, v), "n", None),
    # None is no array (numpy would make it a 0-d array of NaN).
    (lambda v: pyalign.oadev(v), "data", None),
    (lambda v: pyalign.welch(v, fs=1.0), "data", None),
    (lambda v: M.allan_variance(v, 1.0), "taus", None),
]


@pytest.mark.parametrize(
    "call, param, value", TYPE_ERRORS, ids=[f"{p}={v!r}"[:40] for _, p, v in TYPE_ERRORS]
)
def test_a_wrong_type_is_a_type_error_naming_the_parameter(call, param, value):
    with pytest.raises(TypeError) as e:
        call(value)
    # The message itself names it (not only pyo3's note): "rate must be a real number, not str".
    assert re.match(rf"{re.escape(param)} must be ", str(e.value)), str(e.value)


def test_an_int_too_large_for_a_float_is_an_overflow_error_naming_the_parameter():
    with pytest.raises(OverflowError, match=r"^rate = 1000000.*: too large for a float"):
        pyalign.oadev(X, rate=10**400)


def test_a_path_with_a_nul_byte_is_a_value_error():
    with pytest.raises(ValueError, match=r"^path = 'a\\x00b': must not contain a NUL byte"):
        pyalign.Scenario.from_file("a\0b")


def test_complex_data_is_refused_not_cast():
    with pytest.raises(ValueError, match=r"^data = an array of dtype\('complex128'\): must be a 1-D array of real numbers"):
        pyalign.oadev(np.ones(10, dtype=complex))
