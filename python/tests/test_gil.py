"""Long Rust work releases the GIL: another Python thread runs meanwhile."""

import threading
import time

import numpy as np

import pyalign


class Counter(threading.Thread):
    """Counts as fast as the interpreter lets it, until stopped."""

    def __init__(self):
        super().__init__(daemon=True)
        self.count = 0
        self.stop = False

    def run(self):
        while not self.stop:
            self.count += 1


def _baseline_rate(seconds=0.2):
    c = Counter()
    c.start()
    time.sleep(0.05)
    start, t0 = c.count, time.perf_counter()
    time.sleep(seconds)
    rate = (c.count - start) / (time.perf_counter() - t0)
    c.stop = True
    c.join()
    return rate


def _progress_during(call):
    c = Counter()
    c.start()
    time.sleep(0.05)
    before, t0 = c.count, time.perf_counter()
    call()
    after, elapsed = c.count, time.perf_counter() - t0
    c.stop = True
    c.join()
    return after - before, elapsed


def test_montecarlo_releases_the_gil():
    rate = _baseline_rate()
    # About 1 s of work on one worker thread, leaving a core to the counter.
    s = pyalign.Scenario.preset("paper").replace(
        runs=16, cases=["white", "red"], algorithms=["two_stage", "optimization"]
    )
    result = {}
    counted, elapsed = _progress_during(lambda: result.update(pyalign.montecarlo(s, threads=1)))
    assert len(result["runs"]["job"]) == s.jobs
    assert elapsed > 0.3, f"the campaign took only {elapsed:.2f} s: too short to tell"
    # Holding the GIL would leave the counter one switch interval (5 ms) at most.
    assert counted > 0.2 * rate * elapsed, (counted, rate, elapsed)


def test_allan_deviation_releases_the_gil():
    rate = _baseline_rate()
    x = np.random.default_rng(1).standard_normal(2_000_000)
    counted, elapsed = _progress_during(lambda: pyalign.mdev(x, taus="decade"))
    assert counted > 0.2 * rate * elapsed * 0.5, (counted, rate, elapsed)
