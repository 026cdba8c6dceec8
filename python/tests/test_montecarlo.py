"""montecarlo(): the CLI's tables as numpy arrays and dicts, deterministic."""

import numpy as np
import pytest

import pyalign


@pytest.fixture(scope="module")
def result(small):
    return pyalign.montecarlo(small)


def test_structure(small, result):
    assert set(result) == {"summary", "summary_csv", "tables", "runs", "traces"}
    assert result["traces"] == {}
    s = result["summary"]
    assert (s["scenario"], s["seed"], s["runs"]) == ("paper", 2022, 3)
    assert s["duration_s"] == 60.0 and s["tolerance_arcmin"] == 3.0
    assert [(g["case"], g["algorithm"]) for g in s["groups"]] == [
        (c, a) for c in small.case_names for a in small.algorithm_names
    ]
    for g in s["groups"]:
        assert [c["channel"] for c in g["channels"]] == ["pitch", "roll", "heading"]
        assert g["runs"] == 3 and g["failed"] == 0
    # The CLI's tables; a 60 s run is not the paper's experiment: no paper values.
    tables = result["tables"]
    assert isinstance(tables, str) and "two_stage — settle time" in tables
    assert "[paper" not in tables


def test_run_columns(small, result):
    runs = result["runs"]
    n = small.jobs
    np.testing.assert_array_equal(runs["job"], np.arange(n))
    for k in ("job", "case_index", "algorithm_index", "run"):
        assert runs[k].dtype == np.int64 and runs[k].shape == (n,)
    for k in ("case", "algorithm", "failure"):
        assert runs[k].dtype.kind == "U" and runs[k].shape == (n,)
    assert (runs["failure"] == "").all()
    floats = [k for k in runs if k.endswith(("_s", "_arcmin"))]
    assert len(floats) == 16
    for k in floats:
        assert runs[k].dtype == np.float64 and runs[k].shape == (n,)
    # Job order: case outer, then run, then algorithm.
    np.testing.assert_array_equal(runs["run"], np.tile(np.repeat(np.arange(3), 2), 2))
    np.testing.assert_array_equal(runs["algorithm_index"], np.tile(np.arange(2), 6))
    np.testing.assert_array_equal(runs["case"], np.repeat(small.case_names, 6))
    # Two-stage and optimization report no own sigma; settle times [s] within the run.
    assert np.isnan(runs["pitch_reported_sigma_arcmin"]).all()
    settle = runs["heading_settle_s"]
    assert ((settle[np.isfinite(settle)] >= 0) & (settle[np.isfinite(settle)] <= 60.0)).all()


def test_summary_is_computed_from_the_runs(small, result):
    runs = result["runs"]
    for g in result["summary"]["groups"]:
        sel = (runs["case"] == g["case"]) & (runs["algorithm"] == g["algorithm"])
        for c in g["channels"]:
            fin = runs[f"{c['channel']}_final_arcmin"][sel]
            assert c["final_error"]["rms"] == pytest.approx(np.sqrt(np.mean(fin**2)), rel=1e-12)
            assert c["final_error"]["n"] == 3


def test_summary_carries_95_percent_intervals(result):
    # summary.json's intervals reach Python as [lo, hi] lists, None where 3 runs are too few
    # (median: 6, p95: 59; docs/statistics.md).
    runs = result["runs"]
    for g in result["summary"]["groups"]:
        sel = (runs["case"] == g["case"]) & (runs["algorithm"] == g["algorithm"])
        for c in g["channels"]:
            fe = c["final_error"]
            for k in ("mean", "std", "rms"):
                lo, hi = fe[f"{k}_ci"]
                assert lo <= fe[k] <= hi, k
            assert fe["median_ci"] is None and fe["p95_ci"] is None
            assert c["p95_abs_ci"] is None
            lo, hi = c["within_tolerance_ci"]
            assert 0.0 <= lo <= c["within_tolerance"] <= hi <= 1.0
            fin = runs[f"{c['channel']}_final_arcmin"][sel]
            assert c["p95_abs"] == pytest.approx(np.percentile(np.abs(fin), 95), rel=1e-12)


def test_same_result_whatever_the_threads(small, result):
    other = pyalign.montecarlo(small, threads=1)
    assert other["summary"] == result["summary"]
    assert other["tables"] == result["tables"]
    for k, v in result["runs"].items():
        np.testing.assert_array_equal(other["runs"][k], v, err_msg=k)
    assert pyalign.montecarlo(small, threads=2)["summary"] == result["summary"]
