"""A request too big for this machine's memory raises MemoryError naming the parameter
before anything is allocated (not an abort on a failed allocation, nor the kernel's
out-of-memory killer hours later); one of an impossible size, ValueError naming the field.

The sizes are those that would otherwise abort or kill the process. Where that depends on
the machine, they are computed from its available memory (MemAvailable, as pyalign reads
it) with a wide margin either way, so that a few GB more or less in use elsewhere changes
nothing; each refusal must come at once (well under a second of work), long before the
request could have done anything.
"""

import time

import pytest

import pyalign

GB = 1e9


def available() -> float:
    """MemAvailable [bytes] (Linux)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    pytest.skip("no /proc/meminfo: pyalign cannot tell the memory available here")


def refused_at_once(call, match):
    t0 = time.perf_counter()
    with pytest.raises(MemoryError, match=match) as e:
        call()
    assert time.perf_counter() - t0 < 5.0, "refused only after it started"
    assert "this machine has available" in str(e.value)
    return e.value


# Paper preset, one case and algorithm, 10**6 s at 100 Hz: 10**8 steps a run (the most a
# scenario may have), so a traced run keeps 10**7 samples: 1.52 GB of engine records, and
# about as much again as numpy arrays.
LONG = pyalign.Scenario.preset("paper").replace(
    duration_s=1e6, cases=["white"], algorithms=["two_stage"], runs=1
)
TRACED_RUN = 1e7 * 19 * 8


def test_a_noise_series_beyond_memory():
    # 2**40 samples: 8.8 TB of output alone; the allocation would abort the process.
    e = refused_at_once(lambda: pyalign.colored_noise("white", 2**40), r"^n = 1099511627776: ")
    assert "fewer samples" in str(e)
    refused_at_once(lambda: pyalign.noise(pyalign.NoiseModel(random_walk=1.0), 2**39), r"^n = ")


def test_a_trajectory_beyond_memory():
    # Every one of 10**8 steps: ~33 GB of trace and arrays.
    if available() > 25 * GB:
        pytest.skip("this machine holds the largest trajectory a scenario allows")
    e = refused_at_once(lambda: pyalign.simulate(LONG, 0, 0, every=1), r"^every = 1: the trajectory")
    assert "100000001 samples" in str(e)
    # Every 1000th: 10**5 samples, no refusal (and a short run would follow: not run here).


def test_a_campaign_whose_records_exceed_memory_is_refused_as_it_is_built():
    # 10**7 runs × 6 cases × 5 algorithms: far more records than any memory holds (the
    # engine's own check, now a MemoryError).
    with pytest.raises(MemoryError, match=r"^runs = 10000000: the campaign's records need about"):
        pyalign.Scenario.preset("paper").replace(runs=10**7)


def _traced(fraction: float) -> pyalign.Scenario:
    """LONG with as many traced runs as make the engine's records `fraction` of the memory
    available (the engine accepts it; Python's copy of the traces doubles it)."""
    n = int(fraction * available() / TRACED_RUN)
    if n < 1:
        pytest.skip("too little memory available to build the request")
    return LONG.replace(runs=n, trace_runs=n)


def test_a_campaign_whose_result_exceeds_memory():
    s = _traced(0.7)
    refused_at_once(lambda: pyalign.montecarlo(s), rf"^runs = {s.runs}: the campaign's result")


def test_a_shard_whose_bytes_exceed_memory():
    s = _traced(0.7)
    refused_at_once(
        lambda: pyalign.run_shard(s, 0, s.jobs), rf"^stop - start = {s.jobs}: the shard of jobs"
    )
    # A part of it that fits is accepted (checked, not run: a zero-length range).
    assert pyalign.run_shard(s, 0, 0)


def test_a_merge_whose_result_exceeds_memory():
    # Records of ~330 B a job fit the engine's check at 30 % of the memory; the merged result
    # (another ~2 kB a job as Python objects) does not.
    jobs = 0.3 * available() / 330
    runs = int(jobs / 24)
    if runs < 1:
        pytest.skip("too little memory available to build the request")
    s = pyalign.Scenario.preset("paper").replace(runs=runs)
    refused_at_once(lambda: pyalign.merge_shards(s, []), r"^shards = 0 bytes of shards: merging")
    refused_at_once(lambda: pyalign.montecarlo(s), rf"^runs = {runs}: the campaign's result")


def test_a_run_of_an_impossible_length_is_a_value_error():
    # 10**12 steps: beyond the 10**8 a scenario may have, whatever the memory.
    with pytest.raises(ValueError, match=r"^duration_s = 10000000000: must be at most 100000000 plant steps"):
        pyalign.Scenario.preset("paper").replace(duration_s=1e10)
