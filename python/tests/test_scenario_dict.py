"""Scenario.to_dict / from_dict (the TOML document as a dict, read by the TOML checks) and
Scenario.set (the studies' dotted parameter paths), Scenario.with_noise_case (a case of SI
noise models, e.g. fitted ones)."""

import math

import pytest

import pyalign


@pytest.mark.parametrize("name", pyalign.PRESETS)
def test_dict_round_trip_is_exact(name):
    s = pyalign.Scenario.preset(name)
    d = s.to_dict()
    assert isinstance(d, dict) and d["name"] == s.name and d["runs"] == s.runs
    assert pyalign.Scenario.from_dict(d) == s
    # The same document as the TOML text: the dict of the TOML's scenario is the same.
    assert pyalign.Scenario.from_toml(s.to_toml()).to_dict() == d


def test_from_dict_refuses_what_toml_refuses():
    d = pyalign.Scenario.preset().to_dict()
    d["bogus"] = 1
    with pytest.raises(ValueError, match="^unknown field `bogus`, expected one of `name`"):
        pyalign.Scenario.from_dict(d)
    # A nested key by its table's path; no line and column of a text the user never saw.
    d = pyalign.Scenario.preset().to_dict()
    d["plant"]["site"]["bogus"] = 1
    with pytest.raises(ValueError, match="^plant.site: unknown field `bogus`, expected one of"):
        pyalign.Scenario.from_dict(d)
    d = pyalign.Scenario.preset().to_dict()
    d["plant"]["site"]["latitude_deg"] = "north"
    with pytest.raises(ValueError, match="^plant.site.latitude_deg: invalid type"):
        pyalign.Scenario.from_dict(d)
    d = pyalign.Scenario.preset().to_dict()
    d["plant"]["site"]["latitude_deg"] = 95.0
    with pytest.raises(ValueError, match="latitude_deg"):
        pyalign.Scenario.from_dict(d)
    d = pyalign.Scenario.preset().to_dict()
    d["plant"]["site"]["latitude_deg"] = object()
    with pytest.raises(TypeError, match=r'd\["plant"\]\["site"\]\["latitude_deg"\] must be'):
        pyalign.Scenario.from_dict(d)
    with pytest.raises(TypeError, match="d must be a dict, not list"):
        pyalign.Scenario.from_dict([])
    with pytest.raises(TypeError, match="a key of d must be a str"):
        pyalign.Scenario.from_dict({1: 2})


def test_set_is_the_study_path_setter():
    s = pyalign.Scenario.preset()
    t = s.set("plant.site.latitude_deg", 45)
    assert t is not s and t != s
    assert t.to_dict()["plant"]["site"]["latitude_deg"] == 45.0
    assert s.to_dict()["plant"]["site"]["latitude_deg"] == 52.0  # the original is unchanged
    # Everything else is the same document.
    d = t.to_dict()
    d["plant"]["site"]["latitude_deg"] = 52.0
    assert pyalign.Scenario.from_dict(d) == s
    # An integer key stays an integer.
    assert s.set("runs", 7).runs == 7
    # `*` over a list; a label picks one algorithm before a kind: "kalman" is the first
    # kalman entry, not the kalman-kind entry labelled "carousel"; the kind table is left out.
    algs = s.set("algorithms.kalman.update_s", 2.5).to_dict()["algorithms"]
    assert [a["kalman"]["update_s"] for a in algs if "kalman" in a] == [
        2.5,
        s.to_dict()["algorithms"][4]["kalman"]["update_s"],
    ]
    algs = s.set("algorithms.carousel.update_s", 2.5).to_dict()["algorithms"]
    assert algs[4]["kalman"]["update_s"] == 2.5
    cases = s.set("noise_cases.*.gyro.scale", 2.0).to_dict()["noise_cases"]
    before = s.to_dict()["noise_cases"]
    for a, b in zip(cases, before):
        assert a["gyro"]["arw_deg_per_sqrt_h"] == 2.0 * b["gyro"]["arw_deg_per_sqrt_h"]


@pytest.mark.parametrize(
    "path,message",
    [
        ("plant.site.nope", 'plant.site has no key "nope"; its keys: gravity, height_m, latitude_deg'),
        ("plant.site", "plant.site is a table: go on to one of its keys"),
        ("name", "name is string, not a number"),
        ("noise_cases.9.gyro.arw_deg_per_sqrt_h", "noise_cases has 6 elements"),
        ("noise_cases.grey.gyro.arw_deg_per_sqrt_h", "one of the names none, white"),
        ("plant.gyro.noise.arw_deg_per_sqrt_h", "address noise_cases.*.gyro"),
        ("", "must be a dotted path"),
    ],
)
def test_a_bad_path_names_it_and_what_is_there(path, message):
    with pytest.raises(ValueError) as e:
        pyalign.Scenario.preset().set(path, 1.0)
    assert f"path = {path!r}".replace("'", '"') in str(e.value)
    assert message in str(e.value)


def test_set_validates_and_types():
    s = pyalign.Scenario.preset()
    with pytest.raises(ValueError, match="latitude_deg"):
        s.set("plant.site.latitude_deg", 95)
    with pytest.raises(TypeError, match="value must be a real number"):
        s.set("plant.site.latitude_deg", "45")
    with pytest.raises(TypeError, match="path must be a str"):
        s.set(3, 45)


def test_with_noise_case_adds_or_replaces_a_case_of_si_models():
    # The navigation-grade gyro in SI: ARW 0.002 °/√h, bias instability 0.003 °/h.
    deg = math.pi / 180
    gyro = pyalign.NoiseModel(random_walk=0.002 * deg / 60, bias_instability=0.003 * deg / 3600)
    s = pyalign.Scenario.preset()  # cases none, white, pink, red, blue, violet
    added = s.with_noise_case("fitted", gyro=gyro)
    cases = added.to_dict()["noise_cases"]
    assert [c["name"] for c in cases][-1] == "fitted" and len(cases) == 7
    g, a = cases[-1]["gyro"], cases[-1]["accel"]
    # The same unit conversion as the TOML keys: exact to the last bits of the constants.
    assert g["arw_deg_per_sqrt_h"] == pytest.approx(0.002, rel=1e-12)
    assert g["bias_instability_deg_per_h"] == pytest.approx(0.003, rel=1e-12)
    assert a["vrw_m_per_s_per_sqrt_h"] == 0.0 and a["bias_instability_ug"] == 0.0  # None: noiseless
    replaced = added.with_noise_case("white", accel=pyalign.NoiseModel(random_walk=1e-4))
    names = [c["name"] for c in replaced.to_dict()["noise_cases"]]
    assert names == ["none", "white", "pink", "red", "blue", "violet", "fitted"]
    white = replaced.to_dict()["noise_cases"][1]
    assert white["gyro"]["arw_deg_per_sqrt_h"] == 0.0
    assert white["accel"]["vrw_m_per_s_per_sqrt_h"] == pytest.approx(1e-4 * 60, rel=1e-12)


def test_with_noise_case_refuses_what_is_not_a_model():
    s = pyalign.Scenario.preset()
    with pytest.raises(TypeError, match="gyro must be a pyalign.NoiseModel or None, not dict"):
        s.with_noise_case("x", gyro={"random_walk": 1e-6})
    with pytest.raises(TypeError, match="name must be"):
        s.with_noise_case(None)
    with pytest.raises(ValueError, match="name"):
        s.with_noise_case("")  # a case name must be non-empty, as in TOML


def test_a_dict_that_contains_itself_is_refused_not_a_crash():
    d = pyalign.Scenario.preset().to_dict()
    d["plant"]["site"]["loop"] = d  # recursion without end: the stack would overflow
    with pytest.raises(ValueError, match=r"nested deeper than 32 levels"):
        pyalign.Scenario.from_dict(d)
    cycle: list = []
    cycle.append(cycle)
    with pytest.raises(ValueError, match=r'd\["name"\](\[0\])+(\.\.\.)?: nested deeper'):
        pyalign.Scenario.from_dict({"name": cycle})
