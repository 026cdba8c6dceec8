"""identify() from any curve — a datasheet's, AllanTools', Stable32's — and the Stable32
reader, fuzzed."""

import pathlib
import tempfile

import allantools
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pyalign

DATA = pathlib.Path(__file__).with_name("data")
STABLE32 = DATA / "stable32_gps_adev_decade.txt"
LN2PI = 2 * np.log(2) / np.pi


def ieee_adev(taus, n=0.0, b=0.0, k=0.0):
    """The IEEE Std 952 Annex C Allan deviation of N, B, K: σ² = N²/τ + (2 ln 2/π) B² +
    K²τ/3 (the fit's model)."""
    return np.sqrt(n**2 / taus + LN2PI * b**2 + k**2 * taus / 3)


# --- a datasheet curve --------------------------------------------------------------------

# A tactical gyro: N = 0.05 °/√h, B = 0.5 °/h, K = 0.5 °/h/√h, in SI.
DEG = np.pi / 180
TRUTH = {"n": 0.05 * DEG / 60, "b": 0.5 * DEG / 3600, "k": 0.5 * DEG / 3600 / 60}
# Read off a datasheet plot: 3 points per decade from 0.01 s to 10⁴ s.
TAUS = 10.0 ** np.arange(-2, 4.01, 1 / 3)


def test_identify_recovers_an_exact_datasheet_curve():
    devs = ieee_adev(TAUS, **TRUTH)
    f = pyalign.identify(TAUS, devs)
    # The curve is the fit's own model, so the fit is exact up to the re-weighting's stop
    # (weights within 0.1 %, which moves nothing for an exact curve): 1e-6.
    for name, want in TRUTH.items():
        assert getattr(f, name)[0] == pytest.approx(want, rel=1e-6), name
    assert f.q[0] == pytest.approx(0, abs=1e-6 * TRUTH["n"] * TAUS[0] ** 0.5)
    assert f.taus_used == len(TAUS)


def test_identify_recovers_a_rounded_datasheet_curve_within_one_percent():
    # Read to 3 significant digits: each σ off by < 0.5 %, each σ² by < 1 %. Each term
    # dominates several points, and the fit averages their errors: N, B and K come back
    # within 1 %; their sigmas (from the scatter of the residuals) cover the error.
    devs = np.array([float(f"{d:.3g}") for d in ieee_adev(TAUS, **TRUTH)])
    f = pyalign.identify(TAUS, devs)
    for name, want in TRUTH.items():
        value, sigma = getattr(f, name)
        assert value == pytest.approx(want, rel=0.01), name
        assert 0 < sigma < 0.01 * want, name
        assert abs(value - want) < 5 * sigma, name


def test_identify_of_errs_and_edf_arrays_weighs_as_documented():
    devs = np.array([float(f"{d:.3g}") for d in ieee_adev(TAUS, **TRUTH)])
    edf = np.linspace(1000, 5, len(TAUS))
    by_edf = pyalign.identify(TAUS, devs, edf=edf)
    # errs = dev/√(2 edf) is the same weighting (docs/allan.md).
    by_errs = pyalign.identify(TAUS, devs, errs=devs / np.sqrt(2 * edf))
    for name in "qnbkr":
        assert getattr(by_errs, name) == pytest.approx(getattr(by_edf, name), rel=1e-9)
    assert by_errs.chi2 == pytest.approx(by_edf.chi2, rel=1e-9)


# --- AllanTools' tuples, pyalign's curves -------------------------------------------------

RATE = pyalign.noise(
    pyalign.NoiseModel(random_walk=1e-3, rate_random_walk=2e-5), 1 << 15, fs=100.0, seed=16
)


def test_identify_of_an_allantools_tuple_equals_that_of_pyalign_tuple():
    theirs = allantools.oadev(RATE, rate=100.0, data_type="freq", taus="octave")
    ours = pyalign.oadev(RATE, rate=100.0)
    a, b = pyalign.identify(theirs), pyalign.identify(ours)
    # The tuples agree to ~1e-13 (test_allan.py); the fit is smooth in its data.
    for name in "qnbkr":
        assert getattr(a, name) == pytest.approx(getattr(b, name), rel=1e-9, abs=1e-30)
    # A tuple's errs = dev/√n are its weights: edf = n/2.
    c = pyalign.identify(ours[0], ours[1], edf=ours[3] / 2)
    for name in "qnbkr":
        assert getattr(c, name) == pytest.approx(getattr(b, name), rel=1e-9, abs=1e-30)


def test_identify_of_arrays_with_edf_equals_identify_of_the_curve():
    d = pyalign.allan_deviation(RATE, rate=100.0)
    a = pyalign.identify(d)
    b = pyalign.identify(d.taus, d.devs, edf=d.edf)
    # The same points and weights through the same fit: bit for bit.
    for name in "qnbkr":
        assert getattr(a, name) == getattr(b, name)
    # An AllanTools tuple weights by n instead of Greenhall's edf: another estimate of the
    # same truth, both within their (optimistic, octave-correlated: ×2) sigmas.
    t = pyalign.identify(d.as_tuple())
    for f in (a, t):
        assert abs(f.n[0] - 1e-3) < 10 * f.n[1]
        assert abs(f.k[0] - 2e-5) < 10 * f.k[1]


def test_identify_rejects_bad_curves_by_name():
    d = pyalign.allan_deviation(RATE, rate=100.0)
    with pytest.raises(ValueError, match="curve = an AllanDeviation: carries its own"):
        pyalign.identify(d, d.devs)
    with pytest.raises(ValueError, match="errs = given with edf: give errs or edf, not both"):
        pyalign.identify(TAUS, TAUS, errs=TAUS, edf=TAUS)
    with pytest.raises(ValueError, match="devs = 3 values for 19 taus"):
        pyalign.identify(TAUS, TAUS[:3])
    with pytest.raises(ValueError, match=r"errs = 0 at index 2: must be > 0"):
        pyalign.identify(TAUS[:4], TAUS[:4], errs=[1.0, 1.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="taus = 1 after 1 at index 1: must be strictly"):
        pyalign.identify([1.0, 1.0], [1.0, 1.0])
    with pytest.raises(ValueError, match=r"curve = a sequence of 1 items: must be \(taus, devs"):
        pyalign.identify((TAUS,))
    with pytest.raises(ValueError, match=r"curve = .*: must be an AllanDeviation, .* of at most 4"):
        pyalign.identify((TAUS,) * 5)
    with pytest.raises(TypeError, match="curve must be an AllanDeviation, a .* not float"):
        pyalign.identify(1.5)
    # The arrays are named as given: `curve` holds the taus beside `devs`, else its items.
    with pytest.raises(TypeError, match="curve must be a 1-D array of numbers, not NoneType"):
        pyalign.identify(None, TAUS)
    with pytest.raises(ValueError, match=r"curve\[1\] = 'x': must be a 1-D array of numbers"):
        pyalign.identify((TAUS, "x"))
    mdev = pyalign.allan_deviation(RATE, rate=100.0, statistic="mdev")
    with pytest.raises(ValueError, match="adev.statistic = mdev"):
        pyalign.identify(mdev)


# --- Stable32 --------------------------------------------------------------------------


def test_read_stable32_gives_the_table_of_the_file():
    c = pyalign.read_stable32(STABLE32)
    assert (c.statistic, c.sigma_type, c.ci) == ("adev", "Allan", 0.683)
    assert len(c) == 15
    np.testing.assert_array_equal(c.af, [1, 2, 4, 10, 20, 40, 100, 200, 400, 1000, 2000, 4000, 10000, 20000, 40000])
    np.testing.assert_array_equal(c.taus, c.af.astype(float))  # tau0 = 1 s
    assert c.ns[:3].tolist() == [241216, 120607, 60303] and c.ns[-1] == 5
    assert c.alpha.tolist() == [2, 1, 1, 1, 1, 2, 2, 2, 1, 1, 2, 1, 1, 0, 0]
    assert (c.dev_low[0], c.devs[0], c.dev_high[0]) == (6.1122e-09, 6.1244e-09, 6.1367e-09)
    assert (c.dev_low[-1], c.devs[-1], c.dev_high[-1]) == (2.2792e-13, 2.9545e-13, 5.1872e-13)
    # The 68.3 % interval's half-width is z = 1.00064 σ (the normal quantile of 0.8415).
    np.testing.assert_allclose(c.errs, (c.dev_high - c.dev_low) / 2 / 1.00064, rtol=1e-5)
    assert c.as_tuple()[1] is c.devs


def test_identify_fits_a_stable32_table():
    c = pyalign.read_stable32(STABLE32)
    f = pyalign.identify(c)
    # The same as the arrays with its errs, and all coefficients finite.
    g = pyalign.identify(c.taus, c.devs, errs=c.errs)
    for name in "qnbkr":
        assert getattr(f, name) == getattr(g, name)
        assert np.isfinite(getattr(f, name)[0])
    # A GPS 1 PPS record: white phase noise, σ ∝ 1/τ, i.e. the Q term dominates.
    assert f.q[0] > 0 and f.q[0] == pytest.approx(c.devs[0] / np.sqrt(3), rel=0.1)
    # The graphical read-off of the table, as of its arrays: σ(1 s) is its first point.
    r = pyalign.slope_readoff(c)
    assert r == pyalign.slope_readoff(c.taus, c.devs)
    assert c.taus[0] == 1.0 and r["n"] == c.devs[0]


def write(tmp_path, text, name="t.txt"):
    p = tmp_path / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return p


def test_read_stable32_csv_and_other_delimiters(tmp_path):
    rows = STABLE32.read_text().splitlines()[11:14]
    for sep in (",", ";", "\t"):
        text = "AF,Tau,#,Alpha,Min Sigma,Sigma,Max Sigma\n" + "\n".join(
            sep.join(r.split()) for r in rows
        )
        c = pyalign.read_stable32(write(tmp_path, text))
        assert c.taus.tolist() == [1.0, 2.0, 4.0] and c.statistic is None and c.ci is None


def test_a_table_without_intervals_has_no_errs_and_is_fitted_unweighted(tmp_path):
    text = "# Sigma Type: Overlapping Allan\n" + "\n".join(
        f"{m} {t:.4e} {1000 - m} 0 0.0 {d:.4e} 0.0"
        for m, (t, d) in enumerate(zip(TAUS, ieee_adev(TAUS, **TRUTH)), start=1)
    )
    c = pyalign.read_stable32(write(tmp_path, text))
    assert c.statistic == "oadev" and c.errs is None
    f = pyalign.identify(c)
    assert f.n[0] == pytest.approx(TRUTH["n"], rel=0.01)
    # Its AllanTools-ordered tuple, errs None, is the same unweighted fit.
    g = pyalign.identify(c.as_tuple())
    for name in "qnbkr":
        assert getattr(g, name) == getattr(f, name)


@pytest.mark.parametrize(
    "text,match",
    [
        ("", "no data rows"),
        ("# only a header\n", "no data rows"),
        ("1 1.0 10 0 1 2 3\n2 2.0 10 0 1 2\n", r"line 2: has 6 columns: a Stable32 Run table row has 7"),
        ("1 1.0 10 0 1 2 3\n2 x 10 0 1 2 3\n", r"line 2, column 2 \(Tau\) = 'x': must be a finite number"),
        ("1 1.0 10 0 1 2 3\n2 1.0 10 0 1 2 3\n", r"line 2, column 2 \(Tau\) = '1.0': must be greater"),
        ("1 1.0 10 0.5 1 2 3\n", r"line 1, column 4 \(Alpha\) = '0.5': must be an integer"),
        ("1 1.0 10 3 1 2 3\n", r"column 4 \(Alpha\) = '3': must be in \[-4, 2\]"),
        ("0 1.0 10 0 1 2 3\n", r"column 1 \(AF\) = '0': must be in \[1, "),
        ("1 0 10 0 1 2 3\n", r"column 2 \(Tau\) = '0': must be > 0"),
        ("1 1.0 10 0 1 2 3e999\n", r"column 7 \(Max Sigma\) = '3e999': must be a finite number"),
        ("1 1.0 10 0 1 nan 3\n", r"column 6 \(Sigma\) = 'nan': must be a finite number"),
        ("1 1.0 10 0 3 2 1\n", r"line 1: Min Sigma 3, Sigma 2, Max Sigma 1: must be in increasing"),
        ("# Confidence Factor = 1.5\n1 1 1 0 1 2 3\n", r"line 1: Confidence Factor = '1.5': must be"),
        # A Latin-1 byte in a row ("°") is shown as it reads.
        (b"1 1.0 10 0 1 2\xb0 3\n", r"line 1, column 6 \(Sigma\) = '2\u00b0': must be a finite"),
    ],
)
def test_read_stable32_errors_name_line_and_column(tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        pyalign.read_stable32(write(tmp_path, text))


def test_read_stable32_path_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        pyalign.read_stable32(tmp_path / "missing.txt")
    with pytest.raises(TypeError, match="path must be a str, bytes or os.PathLike, not int"):
        pyalign.read_stable32(3)


# --- fuzz: random bytes and garbled lines never crash or hang --------------------------

FUZZ = settings(
    max_examples=300, derandomize=True, database=None, deadline=None,
    suppress_health_check=list(HealthCheck),
)
FUZZ_DIR = pathlib.Path(tempfile.mkdtemp(prefix="pyalign-stable32-"))
GOOD = STABLE32.read_bytes().split(b"\n")


def outcome(raw: bytes):
    """read_stable32 of `raw`: the curve, or the ValueError's message (anything else
    fails the test)."""
    p = FUZZ_DIR / "fuzz.txt"
    p.write_bytes(raw)
    try:
        return pyalign.read_stable32(p)
    except ValueError as e:
        msg = str(e)
        assert msg.startswith(str(p)), msg
        assert ": line " in msg or ": no data rows" in msg, msg
        return msg


@FUZZ
@given(st.binary(max_size=2000))
def test_random_bytes_give_a_curve_or_a_clear_value_error(raw):
    r = outcome(raw)
    if not isinstance(r, str):
        assert len(r) >= 1 and (np.diff(r.taus) > 0).all() and np.isfinite(r.devs).all()


@FUZZ
@given(
    st.integers(11, len(GOOD) - 2),
    # No newline: the garbled line stays one line.
    st.binary(max_size=80).filter(lambda b: b"\n" not in b)
    | st.sampled_from([b"", b"nan", b"1e999", b"-", b",", b"1 2", b"\x00", b"# x"]),
    st.integers(0, 200),
    st.booleans(),
)
def test_a_garbled_line_is_reported_by_its_number(line, junk, at, replace):
    lines = list(GOOD)
    old = lines[line]
    lines[line] = junk if replace else old[:at] + junk + old[at:]
    r = outcome(b"\n".join(lines))
    if isinstance(r, str):
        # The error is at the garbled line, or at the next one (its Tau no longer
        # increasing after a garbled Tau), or says the file has no rows at all.
        assert any(f": line {k}" in r for k in (line + 1, line + 2)) or "no data rows" in r, r
    else:
        assert len(r) in (14, 15, 16)
