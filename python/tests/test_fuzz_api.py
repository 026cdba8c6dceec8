"""Contract: no public call of pyalign raises pyo3's PanicException (nor crashes the
interpreter), whatever its arguments.

Every public function, class constructor and method of pyalign (the list below is checked
against ``pyalign.__all__`` and the stub ``_pyalign.pyi``, so a new one cannot escape) is
called with hostile arguments: wrong types, None, NaN, ±inf, 0, negatives, huge ints
(10**30, 2**64, 10**400), huge and tiny floats, empty / 0-d / 3-d / non-contiguous / int /
bool / complex / object / str numpy arrays, strings with NUL bytes or lone surrogates, a
100 000-character string, random bytes as shards and garbage TOML. Each call either returns
or raises TypeError, ValueError (its subclasses included), OverflowError or MemoryError —
plus the documented OSError of Scenario.from_file and AlignmentError of simulate — and a
TypeError's message names the parameter it is about.

First every parameter of every target alone with every hostile value (a fixed sweep), then
random combinations drawn by hypothesis (derandomized: the same examples every run, no
database); then every number of the presets' TOML at every extreme value (the accepted
scenarios run), random and mutated TOML, random and mutated shards (header fields, record
fields with their checksum redone, cuts, flipped bytes). About 25 s in all.
"""

from __future__ import annotations

import ast
import itertools
import json
import math
import pathlib
import re
import tempfile
import zlib
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Callable, Dict, List, Tuple

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pyalign

STUB = pathlib.Path(pyalign.__file__).with_name("_pyalign.pyi")

# A hostile argument is refused, never taken with a warning (numpy's ComplexWarning of a
# complex array cast to float, a RuntimeWarning of an overflow in a conversion).
pytestmark = pytest.mark.filterwarnings("error")

# --- what a call may raise ------------------------------------------------------------------

ALLOWED = (TypeError, ValueError, OverflowError, MemoryError)


def _panicked(e: BaseException) -> bool:
    # pyo3_runtime.PanicException derives from BaseException, not Exception.
    return type(e).__name__ == "PanicException"


def _names_a_parameter(message: str, params) -> bool:
    """The message opens with one of `params` (as a word: "n must be an int", "shards[2]
    must be bytes", "gauss_markov[0].sigma must be …"), or says pyo3's "argument 'p'"."""
    return any(
        re.match(rf"{re.escape(p)}\b", message) or f"argument '{p}'" in message for p in params
    )


def outcome(call: Callable[[], Any], what: str, hostile, extra=()) -> str:
    """Calls `call`; fails the test on a panic, an exception outside ALLOWED + `extra`, or a
    TypeError that names none of the `hostile` parameters. The outcome's type name."""
    try:
        call()
    except BaseException as e:  # noqa: BLE001 - a PanicException is a BaseException
        if _panicked(e):
            pytest.fail(f"{what}: PanicException: {e}")
        if isinstance(e, (KeyboardInterrupt, SystemExit)):
            raise
        if not isinstance(e, ALLOWED + tuple(extra)):
            pytest.fail(f"{what}: {type(e).__name__}: {e}")
        if isinstance(e, TypeError) and hostile and not _names_a_parameter(str(e), hostile):
            pytest.fail(f"{what}: the TypeError names none of {sorted(hostile)}: {e}")
        return type(e).__name__
    return "ok"


# --- hostile values ------------------------------------------------------------------------


class _Index:
    """An int-like (``__index__``) far beyond any range."""

    def __index__(self):
        return 2**100


class _Float:
    """A float-like (``__float__``) that is NaN."""

    def __float__(self):
        return math.nan


def _hostile() -> List[Tuple[str, Callable[[], Any]]]:
    """(id, factory) of every hostile value: a factory, so that an iterator or an array is
    fresh for each call."""
    x = np.arange(20, dtype=float)
    values: Dict[str, Callable[[], Any]] = {
        "None": lambda: None,
        "True": lambda: True,
        "False": lambda: False,
        "0": lambda: 0,
        "-1": lambda: -1,
        "1": lambda: 1,
        "2": lambda: 2,
        "2**31": lambda: 2**31,
        "2**32": lambda: 2**32,
        "2**63": lambda: 2**63,
        "2**64": lambda: 2**64,
        "-2**64": lambda: -(2**64),
        "10**30": lambda: 10**30,
        "-10**30": lambda: -(10**30),
        "10**400": lambda: 10**400,
        "0.0": lambda: 0.0,
        "-0.0": lambda: -0.0,
        "0.5": lambda: 0.5,
        "-1.5": lambda: -1.5,
        "nan": lambda: math.nan,
        "inf": lambda: math.inf,
        "-inf": lambda: -math.inf,
        "1e308": lambda: 1e308,
        "-1e308": lambda: -1e308,
        "5e-324": lambda: 5e-324,
        "1+2j": lambda: complex(1, 2),
        "Fraction": lambda: Fraction(1, 3),
        "np.float64(nan)": lambda: np.float64("nan"),
        "np.int64(-1)": lambda: np.int64(-1),
        "np.uint64(max)": lambda: np.uint64(2**64 - 1),
        "__index__ 2**100": _Index,
        "__float__ nan": _Float,
        "''": lambda: "",
        "'a\\0b'": lambda: "a\0b",
        "'\\ud800'": lambda: "\ud800",
        "'x'*100000": lambda: "x" * 100_000,
        "'white'": lambda: "white",
        "'octave'": lambda: "octave",
        "'freq'": lambda: "freq",
        "'1'": lambda: "1",
        "b''": lambda: b"",
        "b'\\x00\\xff'*64": lambda: b"\x00\xff" * 64,
        "bytearray": lambda: bytearray(b"abc"),
        "[]": lambda: [],
        "[None]": lambda: [None],
        "[1, 2, 3]": lambda: [1, 2, 3],
        "[[1.0]]": lambda: [[1.0]],
        "['a', 'b']": lambda: ["a", "b"],
        "[(1, 2)]": lambda: [(1.0, 2.0)],
        "[(1, 2, 3)]": lambda: [(1.0, 2.0, 3.0)],
        "[('a', 1)]": lambda: [("a", 1.0)],
        "()": lambda: (),
        "{}": lambda: {},
        "{'a': 1}": lambda: {"a": 1},
        "set": lambda: {1.0, 2.0},
        "object()": object,
        "iter": lambda: iter([1.0, 2.0, 3.0, 4.0, 5.0]),
        "count()": itertools.count,
        "range(10)": lambda: range(10),
        "Path": lambda: pathlib.Path("/nonexistent/scenario.toml"),
        "np 0-d": lambda: np.array(3.0),
        "np empty": lambda: np.zeros(0),
        "np 3-d": lambda: np.zeros((2, 3, 4)),
        "np strided": lambda: x[::3],
        "np reversed": lambda: x[::-1],
        "np int": lambda: np.arange(20),
        "np bool": lambda: np.ones(20, dtype=bool),
        "np complex": lambda: np.ones(20, dtype=complex),
        "np object": lambda: np.array([object(), 1.0], dtype=object),
        "np str": lambda: np.array(["a", "b"]),
        "np float32": lambda: np.ones(20, dtype=np.float32),
        "np nan": lambda: np.full(20, np.nan),
        "np inf": lambda: np.full(20, np.inf),
        "np huge": lambda: np.full(20, 1e308),
        "np 2-col": lambda: np.zeros((20, 2)),
        "np readonly": lambda: np.frombuffer(np.arange(20.0).tobytes()),
        "np datetime": lambda: np.array(["2020-01-01"], dtype="datetime64[D]"),
        "NoiseModel": lambda: pyalign.NoiseModel(random_walk=1e-3),
        "Scenario": lambda: TINY,
        "AllanDeviation": lambda: CURVE,
    }
    return list(values.items())


HOSTILE = _hostile()


# --- samples the methods are called on, and valid arguments -------------------------------

RNG = np.random.default_rng(13)
DATA = RNG.standard_normal(256)
TINY = pyalign.Scenario.preset("paper").replace(
    runs=2, duration_s=2.0, cases=["none", "white"], algorithms=["two_stage", "analytic"]
)
CURVE = pyalign.allan_deviation(DATA)
MODEL = pyalign.NoiseModel(random_walk=1e-3, bias_instability=1e-4)
SHARD = pyalign.run_shard(TINY, 0, TINY.jobs)
TRAJECTORY = pyalign.simulate(TINY, "white", "analytic", every=10)
FIT = pyalign.identify(CURVE)
TOML_FILE = pathlib.Path(tempfile.mkdtemp(prefix="pyalign-fuzz-")) / "tiny.toml"
STABLE32 = pathlib.Path(__file__).with_name("data") / "stable32_gps_adev_decade.txt"
TOML_FILE.write_text(TINY.to_toml())
TINY_STUDY = TINY.to_toml() + (
    '\n[study]\nkind = "sweep"\nparameters = { "plant.site.latitude_deg" = [30, 50] }\n'
)
CAMPAIGN = pyalign.montecarlo(TINY, threads=1)
STUDY = pyalign.study(TINY_STUDY, runs=1, seed=1, threads=1)
STABLE32_CURVE = pyalign.read_stable32(STABLE32)


@dataclass
class Target:
    """A public callable: how to call it, with valid arguments by parameter name."""

    call: Callable[..., Any]
    params: Dict[str, Any]
    extra: Tuple[type, ...] = ()
    examples: int = 60
    hostile: List[Tuple[str, Callable[[], Any]]] = field(default_factory=lambda: HOSTILE)


def _allan(fn):
    return Target(fn, {"data": DATA, "rate": 1.0, "data_type": "freq", "taus": None})


TARGETS: Dict[str, Target] = {
    "adev": _allan(pyalign.adev),
    "oadev": _allan(pyalign.oadev),
    "mdev": _allan(pyalign.mdev),
    "tdev": _allan(pyalign.tdev),
    "hdev": _allan(pyalign.hdev),
    "ohdev": _allan(pyalign.ohdev),
    "totdev": _allan(pyalign.totdev),
    "mtotdev": _allan(pyalign.mtotdev),
    "ttotdev": _allan(pyalign.ttotdev),
    "htotdev": _allan(pyalign.htotdev),
    "theo1": _allan(pyalign.theo1),
    "allan_deviation": Target(
        pyalign.allan_deviation,
        {
            "data": DATA,
            "rate": 1.0,
            "data_type": "freq",
            "taus": None,
            "statistic": "oadev",
            "ci": 0.9,
        },
    ),
    "frequency2phase": Target(pyalign.frequency2phase, {"freqdata": DATA, "rate": 1.0}),
    "phase2frequency": Target(pyalign.phase2frequency, {"phase": DATA, "rate": 1.0}),
    "colored_noise": Target(
        pyalign.colored_noise,
        {"color": "pink", "n": 64, "h": 1.0, "fs": 1.0, "method": "spectral", "seed": 1},
    ),
    "powerlaw_psd_gaussian": Target(
        pyalign.powerlaw_psd_gaussian,
        {"exponent": 1.0, "size": (2, 64), "fmin": 0.0, "random_state": 1},
    ),
    "noise": Target(
        pyalign.noise, {"model": MODEL, "n": 64, "fs": 1.0, "method": "spectral", "seed": 1}
    ),
    "welch": Target(pyalign.welch, {"data": DATA, "fs": 1.0, "nperseg": 64}),
    "log_bin": Target(
        pyalign.log_bin,
        {"freqs": np.linspace(0.0, 0.5, 65), "psd": np.ones(65), "bins_per_decade": 10},
    ),
    "identify": Target(pyalign.identify, {"curve": CURVE, "devs": None, "errs": None, "edf": None}),
    "identify(arrays)": Target(
        pyalign.identify,
        {"curve": CURVE.taus, "devs": CURVE.devs, "errs": CURVE.errs, "edf": None},
    ),
    "read_stable32": Target(
        pyalign.read_stable32, {"path": str(STABLE32)}, extra=(OSError,)
    ),
    "identify_from_rate": Target(pyalign.identify_from_rate, {"data": DATA, "fs": 1.0}),
    "slope_readoff": Target(pyalign.slope_readoff, {"curve": CURVE, "devs": None}),
    "slope_readoff(arrays)": Target(
        pyalign.slope_readoff, {"curve": CURVE.taus, "devs": CURVE.devs}
    ),
    "NoiseModel": Target(
        pyalign.NoiseModel,
        {
            "quantization": 0.0,
            "random_walk": 1e-3,
            "bias_instability": 0.0,
            "rate_random_walk": 0.0,
            "rate_ramp": 0.0,
            "flicker_angle": 0.0,
            "gauss_markov": [(1e-4, 10.0)],
            "flicker_low_hz": 1e-4,
        },
    ),
    "NoiseModel.from_color": Target(
        pyalign.NoiseModel.from_color, {"color": "white", "h": 1e-6, "fs": 100.0}
    ),
    "NoiseModel.color_with_allan_deviation": Target(
        pyalign.NoiseModel.color_with_allan_deviation,
        {"color": "red", "sigma": 1e-5, "tau": 1.0, "fs": 100.0},
    ),
    "NoiseModel.allan_variance": Target(MODEL.allan_variance, {"taus": [1.0, 10.0], "fs": 1.0}),
    "NoiseModel.psd_one_sided": Target(MODEL.psd_one_sided, {"freqs": [0.1, 0.2], "fs": 1.0}),
    "NoiseModel.scaled": Target(MODEL.scaled, {"k": 2.0}),
    "NoiseModel.is_zero": Target(MODEL.is_zero, {}),
    "NoiseModel.to_dict": Target(MODEL.to_dict, {}),
    "Scenario.preset": Target(pyalign.Scenario.preset, {"name": "paper"}),
    "Scenario.from_toml": Target(pyalign.Scenario.from_toml, {"text": TINY.to_toml()}),
    "Scenario.from_file": Target(
        pyalign.Scenario.from_file, {"path": str(TOML_FILE)}, extra=(OSError,)
    ),
    "Scenario.to_toml": Target(TINY.to_toml, {}),
    "Scenario.to_dict": Target(TINY.to_dict, {}),
    "Scenario.from_dict": Target(pyalign.Scenario.from_dict, {"d": TINY.to_dict()}),
    "Scenario.set": Target(TINY.set, {"path": "plant.site.latitude_deg", "value": 45.0}),
    "Scenario.with_noise_case": Target(
        TINY.with_noise_case, {"name": "fitted", "gyro": MODEL, "accel": None}
    ),
    "Scenario.replace": Target(
        TINY.replace,
        {
            "name": "fuzz",
            "seed": 1,
            "runs": 1,
            "duration_s": 1.0,
            "tolerance_arcmin": 3.0,
            "trace_runs": 0,
            "cases": ["white"],
            "algorithms": [0],
        },
        examples=100,
    ),
    "AllanDeviation.as_tuple": Target(CURVE.as_tuple, {}),
    "CampaignResult.to_pandas": Target(CAMPAIGN.to_pandas, {"table": "runs"}),
    "StudyResult.to_pandas": Target(STUDY.to_pandas, {"table": "points"}),
    "Stable32Curve.as_tuple": Target(STABLE32_CURVE.as_tuple, {}),
    "Trajectory.to_dict": Target(TRAJECTORY.to_dict, {}),
    "simulate": Target(
        pyalign.simulate,
        {"scenario": TINY, "case": "white", "algorithm": 1, "run": 0, "every": 10},
        extra=(pyalign.AlignmentError,),
    ),
    "montecarlo": Target(
        pyalign.montecarlo, {"scenario": TINY, "threads": 1, "progress": False}, examples=30
    ),
    "run_shard": Target(
        pyalign.run_shard, {"scenario": TINY, "start": 0, "stop": 2, "threads": 1}, examples=40
    ),
    "merge_shards": Target(pyalign.merge_shards, {"scenario": TINY, "shards": [SHARD]}),
    "shard_range": Target(pyalign.shard_range, {"jobs": 100, "k": 1, "n": 3}),
    "study": Target(
        pyalign.study,
        {"config": TINY_STUDY, "runs": 1, "seed": 1, "threads": 1},
        extra=(OSError,),
        examples=30,
    ),
}

# Public names that are not callables to fuzz: constants, and classes whose instances only
# come from other calls (their constructor refuses every call; their methods are targets).
NOT_CALLABLES = {"ARCMIN_PER_RAD", "PRESETS", "RUNS_COLUMNS", "TRACE_EVERY", "__version__"}
NO_CONSTRUCTOR = {"AllanDeviation", "NoiseFit", "Scenario", "Trajectory"}
# Results written in Python, made by other calls (a dict's, a frozen dataclass's own
# constructor: nothing of pyalign's to fuzz there); their methods are targets.
RESULTS = {"CampaignResult", "StudyResult", "Stable32Curve"}
# A Python exception class (pyo3's create_exception): nothing native to call.
EXCEPTIONS = {"AlignmentError"}
# Written in Python (pyalign/curves.py, campaign.py, studies.py), so not in the native
# module's stub.
PYTHON_ONLY = {
    "read_stable32",
    "CampaignResult.to_pandas",
    "StudyResult.to_pandas",
    "Stable32Curve.as_tuple",
}
# A second target of one callable, with other valid arguments: "name(what)".
VARIANTS = {"identify(arrays)", "slope_readoff(arrays)"}

# Dunder methods with arguments (the others take none: covered by test_every_getter).
DUNDERS = {"__eq__", "__ne__", "__reduce__", "__len__", "__repr__"}


def _runtime_callables() -> set:
    """Every public callable of pyalign, named as TARGETS names them."""
    names = set()
    for name in pyalign.__all__:
        obj = getattr(pyalign, name)
        if name in NOT_CALLABLES | EXCEPTIONS:
            continue
        if isinstance(obj, type):
            if name not in NO_CONSTRUCTOR | RESULTS:
                names.add(name)
            for attr, member in vars(obj).items():
                if attr.startswith("_") or isinstance(member, property):
                    continue
                if type(member).__name__ == "getset_descriptor":
                    continue
                names.add(f"{name}.{attr}")
        else:
            names.add(name)
    return names


def _stub_callables() -> set:
    """Every function and method of the stub, named as TARGETS names them (properties and
    dunders left out; a class's ``__new__`` is the class itself)."""
    tree = ast.parse(STUB.read_text())
    names = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            names.add(node.name)
        elif isinstance(node, ast.ClassDef) and node.name not in EXCEPTIONS:
            for item in node.body:
                if not isinstance(item, ast.FunctionDef):
                    continue
                decorators = {getattr(d, "id", None) for d in item.decorator_list}
                if "property" in decorators:
                    continue
                if item.name == "__new__":
                    names.add(node.name)
                elif not item.name.startswith("_"):
                    names.add(f"{node.name}.{item.name}")
    return names


def test_every_public_callable_is_fuzzed():
    runtime = _runtime_callables()
    targets = set(TARGETS) - VARIANTS
    assert runtime == targets, (
        f"not fuzzed: {sorted(runtime - targets)}; "
        f"no longer public: {sorted(targets - runtime)}"
    )
    assert _stub_callables() == runtime - PYTHON_ONLY, "the stub and the module list different callables"
    # Every public name of the module is either a target, a class of targets, or listed.
    classes = {t.split(".")[0] for t in targets}
    assert set(pyalign.__all__) == (
        {t for t in targets if "." not in t}
        | classes
        | NOT_CALLABLES
        | NO_CONSTRUCTOR
        | RESULTS
        | EXCEPTIONS
    )


def test_every_target_lists_every_parameter():
    # A parameter missing from a target's list would never be fuzzed.
    import inspect

    for name, t in TARGETS.items():
        sig = inspect.signature(t.call)
        assert set(sig.parameters) == set(t.params), name


def test_the_valid_arguments_are_valid():
    # The sweeps replace one argument at a time: the others must be accepted as they are.
    for name, t in TARGETS.items():
        t.call(**t.params)


# --- the sweep: every parameter alone, every hostile value --------------------------------


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_each_hostile_value_in_each_parameter(name):
    t = TARGETS[name]
    for param in t.params:
        for vid, make in t.hostile:
            kwargs = dict(t.params, **{param: make()})
            outcome(lambda: t.call(**kwargs), f"{name}({param}={vid})", {param}, t.extra)


def test_constructorless_classes_refuse_construction_without_panicking():
    for name in sorted(NO_CONSTRUCTOR):
        cls = getattr(pyalign, name)
        with pytest.raises(TypeError, match="cannot create|constructor"):
            cls()


def test_every_getter_and_dunder_of_every_sample():
    samples = {
        "AllanDeviation": [CURVE, pyalign.allan_deviation(np.zeros(4), statistic="hdev")],
        "NoiseFit": [FIT],
        "NoiseModel": [MODEL, pyalign.NoiseModel(rate_ramp=1e308, flicker_low_hz=5e-324)],
        "Scenario": [TINY, pyalign.Scenario.preset("navigation_grade")],
        "Trajectory": [TRAJECTORY, pyalign.simulate(TINY, 0, 0, every=2**40)],
    }
    for cls_name, objs in samples.items():
        cls = getattr(pyalign, cls_name)
        for obj in objs:
            for attr in dir(cls):
                member = getattr(cls, attr)
                if type(member).__name__ == "getset_descriptor":
                    outcome(lambda: getattr(obj, attr), f"{cls_name}.{attr}", ())
            for dunder in DUNDERS & set(dir(cls)):
                method = getattr(obj, dunder)
                args = () if dunder not in {"__eq__", "__ne__"} else (obj,)
                outcome(lambda: method(*args), f"{cls_name}.{dunder}", ())
                if args:
                    for vid, make in HOSTILE:
                        outcome(lambda: method(make()), f"{cls_name}.{dunder}({vid})", ())


# --- random combinations ------------------------------------------------------------------

def fuzz(examples: int) -> settings:
    """Hypothesis settings: `examples` examples, the same ones every run (derandomized, no
    example database), no deadline (a campaign call takes tens of milliseconds)."""
    return settings(
        max_examples=examples,
        derandomize=True,
        database=None,
        deadline=None,
        suppress_health_check=list(HealthCheck),
    )


@pytest.mark.parametrize("name", sorted(n for n, t in TARGETS.items() if t.params))
def test_random_combinations_of_hostile_arguments(name):
    t = TARGETS[name]
    params = sorted(t.params)

    @fuzz(t.examples)
    @given(st.data())
    def run(data):
        chosen = data.draw(st.lists(st.sampled_from(params), min_size=1, unique=True))
        kwargs = dict(t.params)
        for p in chosen:
            vid, make = data.draw(st.sampled_from(t.hostile), label=p)
            kwargs[p] = make()
        outcome(lambda: t.call(**kwargs), f"{name}({sorted(chosen)})", set(chosen), t.extra)

    run()


@fuzz(60)
@given(
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=40),
    st.one_of(st.none(), st.sampled_from(["octave", "decade", "log10", "all"]),
              st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=6)),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from(["adev", "oadev", "mdev", "tdev", "hdev", "ohdev"]),
    st.sampled_from(["freq", "phase"]),
)
def test_allan_family_on_random_data(data, taus, rate, statistic, data_type):
    call = lambda: pyalign.allan_deviation(  # noqa: E731
        np.array(data), rate=rate, taus=taus, statistic=statistic, data_type=data_type
    )
    if outcome(call, "allan_deviation(random)", ()) == "ok":
        curve = call()
        if statistic in ("adev", "oadev"):
            outcome(lambda: pyalign.identify(curve), "identify(random curve)", ())
        outcome(lambda: pyalign.slope_readoff(curve), "slope_readoff(random curve)", ())


# --- garbage TOML ----------------------------------------------------------------------------

TOML_VALUES = [
    "nan", "inf", "-inf", "0", "-0.0", "-1", "1e308", "-1e308", "5e-324",
    "9223372036854775807", "-9223372036854775808", "4294967296", '""', '"\\u0000"',
    '"' + "x" * 5000 + '"', "[]", "[1, 2]", "[nan, nan, nan]", "[1e308, 1e308, 1e308]",
    "[[1.0]]", "{}", "{ a = 1 }", "true", "1979-05-27", "0x7fffffff", "[" * 300,
]
PRESET_LINES = [
    pyalign.Scenario.preset(p).to_toml().splitlines() for p in pyalign.PRESETS
]


@st.composite
def mutated_toml(draw):
    lines = list(draw(st.sampled_from(PRESET_LINES)))
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        kind = draw(st.sampled_from(["value", "delete", "duplicate", "garbage"]))
        if kind == "value" and "=" in lines[i]:
            key = lines[i].split("=", 1)[0]
            lines[i] = f"{key}= {draw(st.sampled_from(TOML_VALUES))}"
        elif kind == "delete":
            del lines[i]
        elif kind == "duplicate":
            lines.insert(i, lines[i])
        else:
            lines.insert(i, draw(st.text(max_size=30)))
        if not lines:
            lines = [""]
    text = "\n".join(lines)
    if draw(st.booleans()):
        text = text[: draw(st.integers(0, len(text)))]
    return text


def _exercise(s: pyalign.Scenario):
    """A scenario that was accepted: each of its algorithms, a short run; a tiny campaign."""
    try:
        short = s.replace(runs=1, trace_runs=0, duration_s=round(20 * s.dt_s, 12))
    except ValueError:
        return
    for a in range(len(short.algorithm_names)):
        outcome(
            lambda: pyalign.simulate(short, 0, a, every=5),
            f"simulate(accepted TOML, algorithm {a})",
            (),
            (pyalign.AlignmentError,),
        )
    outcome(lambda: pyalign.montecarlo(short, threads=1), "montecarlo(accepted TOML)", ())


@fuzz(150)
@given(st.one_of(mutated_toml(), st.text(max_size=200)))
def test_garbage_toml(text):
    if outcome(lambda: pyalign.Scenario.from_toml(text), "from_toml(garbage)", ("text",)) == "ok":
        _exercise(pyalign.Scenario.from_toml(text))


EXTREMES = ["0", "-0.0", "-1", "5e-324", "1e-300", "1e308", "nan", "inf"]


def _numeric_lines(lines):
    """Indices of the lines of `key = number` (or of an array of numbers)."""
    number = re.compile(r"^\s*[\w.]+\s*=\s*\[?\s*-?[\d.][\d.eE+\-, ]*\]?\s*$")
    return [i for i, line in enumerate(lines) if number.match(line)]


@pytest.mark.parametrize("preset", pyalign.PRESETS)
def test_every_numeric_toml_key_at_every_extreme(preset):
    # Each number of the preset's TOML (each element of an array alike) replaced by each
    # extreme value, one at a time; a scenario that is accepted is run (one short run).
    lines = pyalign.Scenario.preset(preset).to_toml().splitlines()
    for i in _numeric_lines(lines):
        key, value = lines[i].split("=", 1)
        for x in EXTREMES:
            v = re.sub(r"-?[\d.][\d.eE+\-]*", x, value) if "[" in value else f" {x}"
            text = "\n".join(lines[:i] + [f"{key}={v}"] + lines[i + 1 :])
            what = f"from_toml({key.strip()} = {v.strip()})"
            if outcome(lambda: pyalign.Scenario.from_toml(text), what, ("text",)) == "ok":
                s = pyalign.Scenario.from_toml(text)
                try:
                    short = s.replace(runs=1, trace_runs=0, duration_s=round(20 * s.dt_s, 12))
                except ValueError:
                    continue
                outcome(
                    lambda: pyalign.simulate(short, 0, 0, every=5),
                    f"simulate({what})",
                    (),
                    (pyalign.AlignmentError,),
                )


# --- random and mutated shards ---------------------------------------------------------------

JSON_VALUES = [
    None, True, -1, 0, 1, 2**32, 2**64, 2**70, -(2**63), 1e308, -1e308, 0.5, "", "x" * 1000,
    "1/0", "0/0", "3/2", "99999999999/1", [], [1], {}, {"a": 1}, [[0] * 19], [[0] * 18],
]
SHARD_LINES = SHARD.decode().splitlines()


def _record_line(record: dict) -> str:
    """A record line of the shard's format, its checksum (if the format has one) redone."""
    if "crc32" not in json.loads(SHARD_LINES[1]):
        return json.dumps(record, separators=(",", ":"))
    body = json.dumps({k: v for k, v in record.items() if k != "crc32"}, separators=(",", ":"))
    return '{"crc32":"%08x",%s' % (zlib.crc32(body.encode()), body[1:])


@st.composite
def mutated_shard(draw):
    lines = list(SHARD_LINES)
    kind = draw(st.sampled_from(["header", "record", "nested", "cut", "flip", "random"]))
    if kind == "random":
        return draw(st.binary(max_size=300))
    if kind in ("header", "record", "nested"):
        i = 0 if kind == "header" else draw(st.integers(1, len(lines) - 1))
        obj = json.loads(lines[i])
        key = draw(st.sampled_from(sorted(obj)))
        if kind == "nested" and isinstance(obj[key], dict) and obj[key]:
            sub = draw(st.sampled_from(sorted(obj[key])))
            obj[key][sub] = draw(st.sampled_from(JSON_VALUES))
        else:
            obj[key] = draw(st.sampled_from(JSON_VALUES))
        lines[i] = json.dumps(obj, separators=(",", ":")) if i == 0 else _record_line(obj)
        return ("\n".join(lines) + "\n").encode()
    data = bytearray(SHARD)
    if kind == "cut":
        return bytes(data[: draw(st.integers(0, len(data)))])
    for _ in range(draw(st.integers(1, 4))):
        data[draw(st.integers(0, len(data) - 1))] = draw(st.integers(0, 255))
    return bytes(data)


@fuzz(200)
@given(st.lists(st.one_of(mutated_shard(), st.just(SHARD)), min_size=1, max_size=3))
def test_random_and_mutated_shards(shards):
    outcome(lambda: pyalign.merge_shards(TINY, shards), "merge_shards(mutated)", ("shards",))


def test_the_checksum_of_a_redone_record_line_holds():
    # The mutations above reach the merge only if a redone record line is still accepted.
    lines = list(SHARD_LINES)
    lines[1] = _record_line(json.loads(lines[1]))
    assert pyalign.merge_shards(TINY, [("\n".join(lines) + "\n").encode()])["tables"]
