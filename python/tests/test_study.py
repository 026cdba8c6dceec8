"""Contract: pyalign.study runs a study file as ``montecarlo study FILE`` does — the same
study.json, the same study.csv as tidy columns (``to_pandas()``) — refuses bad specs with a
ValueError naming the key, and its results plot (plot.sweep, plot.budget)."""

import io
import json
import subprocess

import numpy as np
import pytest
from matplotlib.figure import Figure

import pyalign
from pyalign import plot

from test_cli import _binary

SWEEP = """
extends = "paper"
runs = 4
duration_s = 30.0
[[noise_cases]]
name = "white"
gyro = { arw_deg_per_sqrt_h = 0.002 }
[[algorithms]]
[algorithms.two_stage]
[[algorithms]]
[algorithms.kalman]
[study]
kind = "sweep"
parameters = { "noise_cases.white.scale" = { log = [0.1, 10, 3] } }
requirement = { channel = "heading", statistic = "rms", at_most = 3.0 }
"""

BUDGET = """
extends = "navigation_grade"
runs = 5
duration_s = 60.0
[[algorithms]]
[algorithms.analytic]
[study]
kind = "budget"
"""


@pytest.fixture(scope="module")
def swept():
    return pyalign.study(SWEEP, threads=2)


def test_the_cli_and_python_give_the_same_study(tmp_path, swept):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text(SWEEP)
    out = tmp_path / "out"
    subprocess.run([str(_binary()), "study", str(cfg), "--quiet", "--out", str(out)], check=True)
    assert json.loads((out / "study.json").read_text()) == swept["result"]
    csv_rows = (out / "study.csv").read_text().splitlines()
    assert len(csv_rows) - 1 == len(swept["points"]["point"]) == 3 * 2 * 3
    assert csv_rows[0].split(",") == list(swept["points"])
    # A path works as well as the text, and the result is the same.
    again = pyalign.study(cfg, threads=1)
    assert again["result"] == swept["result"]


def test_the_points_are_tidy_columns(swept):
    p = swept["points"]
    assert swept["kind"] == "sweep" and swept["parameters"] == ["noise_cases.white.scale"]
    assert p["final_rms_arcmin"].dtype == np.float64
    assert p["point_name"].dtype.kind == "U" and p["algorithm"].dtype.kind == "U"
    np.testing.assert_array_equal(np.unique(p["noise_cases.white.scale"]), [0.1, 1.0, 10.0])
    # The requirement is filled on its channel's rows only, with its interval around it.
    on = p["channel"] == "heading"
    assert np.isfinite(p["requirement_value"][on]).all()
    assert np.isnan(p["requirement_value"][~on]).all()
    assert (p["requirement_lo"][on] <= p["requirement_value"][on]).all()
    assert (p["requirement_value"][on] <= p["requirement_hi"][on]).all()
    np.testing.assert_array_equal(p["requirement_value"][on], p["final_rms_arcmin"][on])
    # Met or not, as bools, on those rows only; the point index is an integer.
    met = p["requirement_met"]
    assert met.dtype == object and all(m is None for m in met[~on])
    assert [bool(m) for m in met[on]] == list(p["requirement_value"][on] <= 3.0)
    assert p["point"].dtype == np.int64
    np.testing.assert_array_equal(np.unique(p["point"]), [0, 1, 2])
    df = swept.to_pandas()
    assert list(df.columns) == list(p) and len(df) == 18
    assert str(df["requirement_met"].dtype) == "boolean"
    assert df["requirement_met"].isna().sum() == 12
    with pytest.raises(ValueError, match="table = 'runs': must be 'points' or 'budget'"):
        swept.to_pandas("runs")


def test_a_budget_has_sorted_shares_and_plots():
    r = pyalign.study(BUDGET, threads=2)
    b = r["budget"]
    heading = b["channel"] == "heading"
    assert np.all(np.diff(b["rms_arcmin"][heading]) <= 0)
    assert abs(b["share"][heading].sum() - 1.0) < 1e-12
    assert set(b["source"]) >= {"gyro.arw", "accel.vrw", "gyro.turn_on_bias"}
    assert r.to_pandas("budget").shape[0] == len(b["source"])
    png(plot.budget(r))
    png(plot.budget(r, channel="pitch"))
    with pytest.raises(ValueError, match="channel = 'yaw'"):
        plot.budget(r, channel="yaw")
    with pytest.raises(ValueError, match="a budget has no parameter"):
        plot.sweep(r)


def png(fig):
    assert isinstance(fig, Figure)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=50)
    assert buf.getvalue().startswith(b"\x89PNG") and len(buf.getvalue()) > 2000


def test_a_sweep_plots_its_statistic_with_bands(swept):
    fig = plot.sweep(swept)
    png(fig)
    # Labels in words with units, not column names or dotted paths.
    ax = fig.axes[0]
    for text in (ax.get_xlabel(), ax.get_ylabel(), ax.get_title()):
        assert "_" not in text and "noise_cases" not in text, text
    assert ax.get_xlabel() == "white noise scale"
    rms = plot.sweep(swept, "final_rms_arcmin").axes[0]
    assert rms.get_ylabel() == "heading: final rms [′]"
    png(plot.sweep(swept, "within_tolerance", channel="pitch"))
    with pytest.raises(ValueError, match="statistic = 'bogus': study.csv has no column 'bogus'"):
        plot.sweep(swept, "bogus")
    with pytest.raises(ValueError, match="must be what pyalign.study returns"):
        plot.sweep({"points": None})


@pytest.mark.parametrize(
    "edit, exc, want",
    [
        (("noise_cases.white.scale", "noise_cases.white.scal"), ValueError, 'noise_cases.white has no key "scal"'),
        (('kind = "sweep"', 'kind = "grid"'), ValueError, 'study.kind = "grid"'),
        (("[study]", "[stud]"), ValueError, "stud"),
        (("at_most = 3.0", "at_most = -3.0"), ValueError, "study.requirement.at_most = -3: must be > 0"),
    ],
)
def test_bad_specs_raise_naming_the_key(edit, exc, want):
    with pytest.raises(exc, match=want.replace("[", r"\[").replace(".", r"\.")):
        pyalign.study(SWEEP.replace(*edit))


def test_bad_arguments_name_the_parameter():
    with pytest.raises(TypeError, match="config"):
        pyalign.study(3)
    with pytest.raises(ValueError, match="runs"):
        pyalign.study(SWEEP, runs=0)
    with pytest.raises(ValueError, match="threads"):
        pyalign.study(SWEEP, threads=0)
    with pytest.raises(ValueError, match="study = missing: a study file needs a"):
        pyalign.study("runs = 2")
