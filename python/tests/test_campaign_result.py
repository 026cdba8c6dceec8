"""pyalign.montecarlo's CampaignResult: still the dict it was, to_pandas() equal to the
CLI's summary.csv and runs.csv, and progress=True (a bar on stderr, the same result)."""

import sys

import numpy as np
import pandas
import pytest
from test_cli import run_cli

import pyalign


def test_the_result_is_the_dict_it_was(small):
    r = pyalign.montecarlo(small)
    assert isinstance(r, pyalign.CampaignResult) and isinstance(r, dict)
    assert set(r) == {"summary", "summary_csv", "tables", "runs", "traces"}
    assert r["runs"]["job"].tolist() == list(range(small.jobs))
    assert set(pyalign.RUNS_COLUMNS) == set(r["runs"]) - {"case_index", "algorithm_index"}
    assert pyalign.RUNS_COLUMNS[:5] == ("job", "case", "algorithm", "run", "failure")


def test_to_pandas_equals_the_clis_csv_files(small, tmp_path):
    out = run_cli(small, tmp_path)
    r = pyalign.montecarlo(small)
    summary = r.to_pandas()
    pandas.testing.assert_frame_equal(summary, pandas.read_csv(out / "summary.csv"))
    runs = r.to_pandas("runs")
    cli = pandas.read_csv(out / "runs.csv")
    assert list(runs.columns) == list(cli.columns)
    # An empty failure cell is "" here and NaN from read_csv; the rest is the file's, to the
    # last bit (the file writes floats in shortest round-trip form).
    cli["failure"] = ["" if pandas.isna(v) else v for v in cli["failure"]]
    pandas.testing.assert_frame_equal(runs, cli, check_dtype=False)
    assert runs["job"].dtype == np.int64 and runs["pitch_final_arcmin"].dtype == np.float64


def test_to_pandas_errors(small, monkeypatch):
    r = pyalign.montecarlo(small)
    with pytest.raises(ValueError, match="table = 'traces': must be 'summary' or 'runs'"):
        r.to_pandas("traces")
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="pip install pandas"):
        r.to_pandas()


def test_progress_draws_on_stderr_and_changes_nothing(small, capsys, assert_identical):
    quiet = pyalign.montecarlo(small)
    assert capsys.readouterr().err == ""
    shown = pyalign.montecarlo(small, progress=True)
    err = capsys.readouterr().err
    assert_identical(shown, quiet)
    assert f"{small.jobs}/{small.jobs} runs" in err and "run-steps/s" in err
    # Not a terminal: a line per tenth of the work at most, each with the counts.
    lines = err.splitlines()
    assert lines[0].startswith("pyalign: [") and f"0/{small.jobs} runs" in lines[0]
    assert len(lines) <= 12


def test_progress_counts_up_and_its_errors_stop_the_campaign(small):
    seen = []
    r = pyalign._pyalign.montecarlo(small, None, seen.append)
    assert seen[-1] == small.jobs and seen == sorted(seen)
    assert r["runs"]["job"].size == small.jobs

    def boom(done):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        pyalign._pyalign.montecarlo(small, None, boom)
    with pytest.raises(TypeError, match="progress must be None or a callable, not int"):
        pyalign._pyalign.montecarlo(small, None, 3)
    with pytest.raises(TypeError, match="progress must be a bool, not str"):
        pyalign.montecarlo(small, progress="yes")
