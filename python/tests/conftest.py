"""Shared fixtures: random data, a small scenario."""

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
