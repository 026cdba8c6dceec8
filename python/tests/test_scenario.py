"""Scenarios: presets, TOML in and out, files, replace, pickling."""

import pickle

import pytest

import pyalign


def test_presets():
    assert pyalign.PRESETS == ["paper", "navigation_grade", "paper_matched"]
    p = pyalign.Scenario.preset()
    assert p == pyalign.Scenario.preset("paper")
    assert p.name == "paper" and p.seed == 2022 and p.runs == 100
    assert p.duration_s == 600.0 and p.tolerance_arcmin == 3.0 and p.dt_s == 0.01
    assert p.steps == 60_000
    assert p.case_names == ["none", "white", "pink", "red", "blue", "violet"]
    assert p.algorithm_names == ["two_stage", "optimization", "analytic", "kalman", "carousel"]
    assert p.jobs == 6 * 5 * 100
    n = pyalign.Scenario.preset("navigation_grade")
    assert n.case_names == ["navigation_grade"] and n != p


@pytest.mark.parametrize("name", ["paper", "navigation_grade"])
def test_toml_round_trip(name, tmp_path):
    s = pyalign.Scenario.preset(name)
    text = s.to_toml()
    assert f'name = "{name}"' in text
    assert pyalign.Scenario.from_toml(text) == s
    path = tmp_path / "scenario.toml"
    path.write_text(text)
    assert pyalign.Scenario.from_file(path) == s
    assert pyalign.Scenario.from_file(str(path)) == s


@pytest.mark.parametrize("name", ["paper", "navigation_grade"])
def test_pickle_round_trip(name):
    s = pyalign.Scenario.preset(name).replace(seed=7, runs=3, cases=[0])
    t = pickle.loads(pickle.dumps(s))
    assert t == s and t.to_toml() == s.to_toml()


def test_partial_toml_takes_the_defaults():
    s = pyalign.Scenario.from_toml('name = "short"\nruns = 7\nduration_s = 30.0\n')
    assert (s.name, s.runs, s.duration_s) == ("short", 7, 30.0)
    assert s.case_names == pyalign.Scenario.preset().case_names


def test_missing_file_is_an_oserror(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.toml"):
        pyalign.Scenario.from_file(tmp_path / "nope.toml")


def test_replace(small):
    assert small.runs == 3 and small.duration_s == 60.0 and small.steps == 6000
    assert small.case_names == ["none", "white"]
    assert small.algorithm_names == ["two_stage", "optimization"]
    r = small.replace(seed=5, name="x", trace_runs=1, cases=[1], algorithms=["optimization", 0])
    assert (r.seed, r.name, r.trace_runs) == (5, "x", 1)
    assert r.case_names == ["white"]
    assert r.algorithm_names == ["optimization", "two_stage"]
    assert small.seed == 2022  # immutable
    assert pyalign.Scenario.from_toml(r.to_toml()) == r
    assert "Scenario(" in repr(r)
