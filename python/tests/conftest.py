"""Shared fixtures: random data, a small scenario, a comparison of campaign results."""

import json

import numpy as np
import pytest

import pyalign


@pytest.fixture(scope="session")
def white() -> np.ndarray:
    """20 000 samples of unit white noise (fixed seed)."""
    return np.random.default_rng(20220611).standard_normal(20_000)


@pytest.fixture(scope="session")
def small() -> pyalign.Scenario:
    """The paper preset cut down: cases none and white, the paper's two algorithms, 3 runs
    of 60 s (6000 steps)."""
    return pyalign.Scenario.preset("paper").replace(
        runs=3,
        duration_s=60.0,
        cases=["none", "white"],
        algorithms=["two_stage", "optimization"],
    )


def _assert_identical(got, want):
    """Byte-for-byte equality of two montecarlo() results: the summary's JSON, the tables,
    every runs column and every trace array."""
    assert json.dumps(got["summary"], sort_keys=True) == json.dumps(want["summary"], sort_keys=True)
    assert got["tables"] == want["tables"]
    assert got["runs"].keys() == want["runs"].keys()
    for k, v in want["runs"].items():
        assert got["runs"][k].dtype == v.dtype, k
        assert got["runs"][k].tobytes() == v.tobytes(), k
    assert got["traces"].keys() == want["traces"].keys()
    for k, t in want["traces"].items():
        other = got["traces"][k]
        assert (other.case, other.algorithm, other.run, other.every) == (
            t.case,
            t.algorithm,
            t.run,
            t.every,
        )
        assert other.metrics == t.metrics
        for name, a in t.to_dict().items():
            assert other.to_dict()[name].tobytes() == a.tobytes(), (k, name)


@pytest.fixture(scope="session")
def assert_identical():
    """assert_identical(got, want): two montecarlo() results are equal byte for byte."""
    return _assert_identical
