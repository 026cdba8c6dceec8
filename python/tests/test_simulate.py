"""simulate(): shapes, dtypes, units, and the same run as the Monte Carlo engine's."""

import numpy as np
import pytest

import pyalign


@pytest.fixture(scope="module")
def traj(small):
    return pyalign.simulate(small, "white", "two_stage", run=1, every=5)


def test_shapes_dtypes_and_units(small, traj):
    n = small.steps // 5 + 1
    assert len(traj) == n
    f64_1 = ("t", "pitch_arcmin", "roll_arcmin", "heading_arcmin")
    f64_3 = ("error_arcmin", "gyro", "accel", "gimbal", "command")
    for name in f64_1:
        a = getattr(traj, name)
        assert a.shape == (n,) and a.dtype == np.float64, name
    for name in f64_3:
        a = getattr(traj, name)
        assert a.shape == (n, 3) and a.dtype == np.float64, name
    assert traj.servo.shape == (n,) and traj.servo.dtype == np.bool_
    assert traj.stage.dtype == np.uint8 and traj.iteration.dtype == np.uint32
    assert set(traj.to_dict()) == set(f64_1 + f64_3 + ("servo", "stage", "iteration"))
    for a in traj.to_dict().values():
        assert not a.flags.writeable
    # Time [s]: every 5 steps of 0.01 s, from 0 to the run length.
    np.testing.assert_allclose(np.diff(traj.t), 5 * small.dt_s, rtol=1e-9)
    assert traj.t[0] == 0.0 and traj.t[-1] == pytest.approx(small.duration_s)
    # Errors [arcmin]: the preset's initial 3°, 2°, 1°.
    np.testing.assert_allclose(traj.error_arcmin[0], [180.0, 120.0, 60.0], rtol=0.02)
    np.testing.assert_array_equal(traj.pitch_arcmin, traj.error_arcmin[:, 0])
    np.testing.assert_array_equal(traj.heading_arcmin, traj.error_arcmin[:, 2])
    # Sensors: NaN before the first step; accelerometers [m/s²] feel g = 9.81.
    assert np.isnan(traj.gyro[0]).all() and np.isnan(traj.accel[0]).all()
    g = np.linalg.norm(traj.accel[1:], axis=1)
    np.testing.assert_allclose(g, 9.81, rtol=1e-3)
    # Gyros [rad/s]: of the order of Earth rate (7.3e-5 rad/s), not of deg/s.
    w = np.linalg.norm(traj.gyro[-100:], axis=1)
    assert (w > 1e-5).all() and (w < 1e-3).all()
    # Gimbal angles [rad].
    assert np.abs(traj.gimbal[1:]).max() < np.pi
    # Markers: stage indices into stage_names, in order.
    assert traj.stage_names == ["coarse leveling", "fine leveling", "gyrocompassing"]
    assert traj.stage.max() < len(traj.stage_names)
    assert (np.diff(traj.stage.astype(int)) >= 0).all()
    assert (traj.case, traj.algorithm, traj.run, traj.every) == ("white", "two_stage", 1, 5)
    assert "Trajectory(" in repr(traj)


def test_optimization_has_iterations_and_servo_commands(small):
    t = pyalign.simulate(small, 0, 1, every=10)
    assert t.algorithm == "optimization"
    assert t.servo.any() and t.iteration.max() > 0


def test_metrics_equal_the_monte_carlo_runs(small):
    mc = pyalign.montecarlo(small)
    runs = mc["runs"]
    for g in range(small.jobs):
        case, alg, run = int(runs["case_index"][g]), int(runs["algorithm_index"][g]), int(runs["run"][g])
        t = pyalign.simulate(small, case, alg, run=run, every=50)
        assert t.case == runs["case"][g] and t.algorithm == runs["algorithm"][g]
        assert len(t.metrics) == 16
        for key, value in t.metrics.items():
            col = runs[key][g]
            if value is None:
                assert np.isnan(col), (g, key)
            else:
                assert value == col, (g, key)  # bit for bit


def test_every_only_thins_the_samples(small):
    full = pyalign.simulate(small, "white", "optimization", run=2)
    thin = pyalign.simulate(small, "white", "optimization", run=2, every=10)
    assert full.metrics == thin.metrics
    assert len(full) == small.steps + 1
    for name, a in thin.to_dict().items():
        np.testing.assert_array_equal(a, full.to_dict()[name][::10], err_msg=name)


def test_trace_equals_the_campaigns_trace(small):
    s = small.replace(trace_runs=1)
    traces = pyalign.montecarlo(s)["traces"]
    assert sorted(traces) == sorted(
        f"{c}-{a}-0" for c in s.case_names for a in s.algorithm_names
    )
    tr = traces["white-optimization-0"]
    assert tr.every == pyalign.TRACE_EVERY
    mine = pyalign.simulate(s, "white", "optimization", every=pyalign.TRACE_EVERY)
    assert mine.metrics == tr.metrics and mine.stage_names == tr.stage_names
    for name, a in mine.to_dict().items():
        np.testing.assert_array_equal(a, tr.to_dict()[name], err_msg=name)


def test_by_index_or_by_name(small):
    a = pyalign.simulate(small, 1, 0, every=100)
    b = pyalign.simulate(small, "white", "two_stage", every=100)
    np.testing.assert_array_equal(a.error_arcmin, b.error_arcmin)


def test_the_noiseless_runs_reproduce_the_rust_result():
    # The paper preset, noiseless: settle times of the Rust engine (and near the paper's).
    s = pyalign.Scenario.preset("paper")
    t = pyalign.simulate(s, "none", "optimization", every=100)
    m = pyalign.montecarlo(s.replace(runs=1, cases=["none"], algorithms=["optimization"]))
    assert t.metrics["heading_settle_s"] == m["runs"]["heading_settle_s"][0]
    assert 30.0 < t.metrics["heading_settle_s"] < 120.0  # paper Table 4: 65 s


def test_gimbal_lock_is_an_alignment_error(small):
    text = small.to_toml().replace("roll = 2.0", "roll = 86.0")
    s = pyalign.Scenario.from_toml(text)
    with pytest.raises(pyalign.AlignmentError, match="gimbal lock"):
        pyalign.simulate(s, 0, 0)
    # In a campaign the run is recorded as failed instead.
    r = pyalign.montecarlo(s.replace(runs=1, duration_s=1.0))
    assert all("gimbal lock" in f for f in r["runs"]["failure"])
    assert np.isnan(r["runs"]["pitch_final_arcmin"]).all()
    assert issubclass(pyalign.AlignmentError, Exception)
    assert not issubclass(pyalign.AlignmentError, ValueError)
