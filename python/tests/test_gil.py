"""Long Rust work releases the GIL: another Python thread runs meanwhile; a long campaign
stops on Ctrl-C."""

import _thread
import threading
import time

import numpy as np
import pytest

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
        runs=64, cases=["white", "red"], algorithms=["two_stage", "optimization"]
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


def test_montecarlo_stops_on_ctrl_c():
    # The default paper campaign (2400 runs of 600 s, ~13 s on 2 cores, ~25 s on one) is
    # interrupted after 0.5 s; montecarlo checks for signals every 64 runs per thread
    # (~0.4 s), so KeyboardInterrupt must come from inside it, well before it could have
    # finished: a campaign that ignored the signal would raise it only after returning.
    s = pyalign.Scenario.preset("paper")
    timer = threading.Timer(0.5, _thread.interrupt_main)
    t0 = time.perf_counter()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            pyalign.montecarlo(s)
    finally:
        timer.cancel()
    elapsed = time.perf_counter() - t0
    assert elapsed < 5.0, f"KeyboardInterrupt took {elapsed:.1f} s"
