"""Ctrl-C (a real SIGINT) stops simulate, study, run_shard and merge_shards with KeyboardInterrupt,
promptly and never as a PanicException — in a fresh interpreter too, where the first numpy
array of the process is made after the interrupt arrived (the known defect: rust-numpy's
lazy look-up of numpy's C API ran Python code, where the pending KeyboardInterrupt was
raised, and panicked). montecarlo's own test is in test_gil.py.

Timing: the signal comes DELAY s into a call that would take at least LONG s = twice
DELAY + BOUND (measured on a smaller call first, and the call sized from it where it can be:
a test that cannot tell is a failure, not a pass). simulate checks for
Ctrl-C every 50 ms, run_shard and study every ~0.4 s of runs, merge_shards after every shard; so a
KeyboardInterrupt within BOUND s of the signal — generous for a loaded 2-core machine — can
only come from the check inside the call.
"""

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import pyalign

DELAY = 0.5
BOUND = 2.0
LONG = 2 * (DELAY + BOUND)


def seconds_to_interrupt(call):
    """Runs `call`, sending this process a real SIGINT after DELAY s: the seconds from the
    signal to the KeyboardInterrupt. Anything else `call` raises (a PanicException) fails
    the test."""
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    sent = []

    def fire():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(DELAY, fire)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            call()
    finally:
        timer.cancel()
    return time.perf_counter() - sent[0]


def timed(call):
    t0 = time.perf_counter()
    call()
    return time.perf_counter() - t0


PAPER = pyalign.Scenario.preset("paper")


def test_simulate_stops_on_ctrl_c():
    one = PAPER.replace(cases=["white"], algorithms=["kalman"])
    # 10**6 s of the paper's 100 Hz: 10**8 steps (the most a scenario may have); 1/50 of it
    # measured first.
    short = one.replace(duration_s=20_000.0)
    expected = 50 * timed(lambda: pyalign.simulate(short, 0, 0, every=1000))
    assert expected > LONG, f"the run would take only {expected:.1f} s: too short to tell"
    long = one.replace(duration_s=1e6)
    waited = seconds_to_interrupt(lambda: pyalign.simulate(long, 0, 0, every=1000))
    assert waited < BOUND, f"KeyboardInterrupt {waited:.2f} s after the signal"


def test_run_shard_stops_on_ctrl_c():
    # The paper campaign with enough runs that its whole shard takes 3 LONG, from the time
    # of 48 of its jobs (2 runs of each case and algorithm) measured first.
    per_job = timed(lambda: pyalign.run_shard(PAPER.replace(runs=2), 0, 48)) / 48
    big = PAPER.replace(runs=max(100, int(3 * LONG / (per_job * 24)) + 1))
    expected = per_job * big.jobs
    assert expected > LONG, f"the shard would take only {expected:.1f} s: too short to tell"
    waited = seconds_to_interrupt(lambda: pyalign.run_shard(big, 0, big.jobs))
    assert waited < BOUND, f"KeyboardInterrupt {waited:.2f} s after the signal"


STUDY = """
extends = "paper"
runs = {runs}
[[noise_cases]]
name = "white"
gyro = {{ arw_deg_per_sqrt_h = 0.002 }}
[[algorithms]]
[algorithms.two_stage]
[study]
kind = "sweep"
parameters = {{ "plant.site.latitude_deg" = [30, 45, 60] }}
"""


def test_study_stops_on_ctrl_c():
    # A three-point sweep sized so that it takes 3 LONG, from the time of 4 runs a point.
    small = timed(lambda: pyalign.study(STUDY.format(runs=4)))
    runs = max(50, int(4 * 3 * LONG / small) + 1)
    assert small * runs / 4 > LONG, "the study would be too short to tell"
    waited = seconds_to_interrupt(lambda: pyalign.study(STUDY.format(runs=runs)))
    assert waited < BOUND, f"KeyboardInterrupt {waited:.2f} s after the signal"


def test_merge_shards_stops_on_ctrl_c():
    # One shard passed many times over (a job held twice counts once): the merge decodes
    # each, so it takes as long as the number of copies makes it.
    s = PAPER.replace(runs=20, cases=["white", "red"], algorithms=["two_stage", "analytic"])
    shard = pyalign.run_shard(s, 0, s.jobs)
    per_copy = timed(lambda: pyalign.merge_shards(s, [shard] * 20)) / 20
    copies = int(3 * LONG / per_copy) + 1
    waited = seconds_to_interrupt(lambda: pyalign.merge_shards(s, [shard] * copies))
    assert waited < BOUND, f"KeyboardInterrupt {waited:.2f} s after the signal"


FRESH = """
import sys, time
import pyalign
call = {call}
print("ready", flush=True)
try:
    call()
    print("returned")
except BaseException as e:
    print(type(e).__name__, str(e)[:300])
"""


def interrupt_fresh_interpreter(call: str):
    """Runs `call` (Python source of a zero-argument callable) first thing in a new
    interpreter, sends it a SIGINT DELAY s after it starts: (its report, seconds from the
    signal to its exit)."""
    proc = subprocess.Popen(
        [sys.executable, "-c", FRESH.format(call=call)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline().strip() == "ready", proc.stderr.read()
        time.sleep(DELAY)
        t0 = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=120)
        return out.strip() + err, time.perf_counter() - t0
    finally:
        proc.kill()
        proc.wait()


def test_ctrl_c_during_the_first_simulate_is_a_keyboard_interrupt():
    report, waited = interrupt_fresh_interpreter(
        "lambda: pyalign.simulate(pyalign.Scenario.preset().replace(duration_s=1e6),"
        " 'white', 'kalman', every=1000)"
    )
    assert "PanicException" not in report and "panicked" not in report, report
    assert report.startswith("KeyboardInterrupt"), report
    # The interpreter's start-up is done; its exit takes a moment more.
    assert waited < BOUND + 1.0, f"{waited:.2f} s"


def test_ctrl_c_during_the_first_noise_is_a_keyboard_interrupt():
    # colored_noise does not check for Ctrl-C (a few seconds at most): the interrupt is
    # raised as it returns — after it made its numpy array, the first of the process.
    report, _ = interrupt_fresh_interpreter(
        "lambda: pyalign.colored_noise('pink', 2 * 10**7, seed=1)"
    )
    assert "PanicException" not in report and "panicked" not in report, report
    assert report.startswith("KeyboardInterrupt"), report
