"""Noise generation, PSD and identification: shapes, dtypes, units, references."""

import numpy as np
import pytest
import scipy.signal

import pyalign

COLORS = ["violet", "blue", "white", "pink", "red"]


@pytest.mark.parametrize("color", COLORS)
@pytest.mark.parametrize("method", ["spectral", "fractional_difference"])
def test_colored_noise_shape_dtype_and_reproducibility(color, method):
    x = pyalign.colored_noise(color, 1000, h=2.0, fs=50.0, method=method, seed=7)
    assert isinstance(x, np.ndarray) and x.shape == (1000,) and x.dtype == np.float64
    assert np.isfinite(x).all()
    y = pyalign.colored_noise(color, 1000, h=2.0, fs=50.0, method=method, seed=7)
    np.testing.assert_array_equal(x, y)
    z = pyalign.colored_noise(color, 1000, h=2.0, fs=50.0, method=method, seed=8)
    assert not np.array_equal(x, z)
    # No seed: fresh entropy, a different series each call.
    assert not np.array_equal(
        pyalign.colored_noise(color, 1000, method=method),
        pyalign.colored_noise(color, 1000, method=method),
    )


def test_white_noise_level_is_one_sided_h():
    # S1(f) = h over [0, fs/2]: variance h fs / 2, in unit^2.
    h, fs = 3.0, 40.0
    x = pyalign.colored_noise("white", 1 << 16, h=h, fs=fs, seed=1)
    assert x.var() == pytest.approx(h * fs / 2, rel=0.03)
    f, p = pyalign.welch(x, fs)
    assert np.median(p[1:-1]) == pytest.approx(h, rel=0.05)


@pytest.mark.parametrize("color,alpha", [("violet", 2), ("blue", 1), ("pink", -1), ("red", -2)])
def test_psd_slope_is_alpha(color, alpha):
    fs = 100.0
    x = pyalign.colored_noise(color, 1 << 17, fs=fs, seed=3)
    f, p = pyalign.log_bin(*pyalign.welch(x, fs), 5)
    band = (f > 0.5) & (f < 20)
    slope = np.polyfit(np.log10(f[band]), np.log10(p[band]), 1)[0]
    assert slope == pytest.approx(alpha, abs=0.15)


def test_noise_model_terms_have_their_allan_deviations():
    fs = 100.0
    n = 3e-4  # random walk N [unit sqrt(s)]
    m = pyalign.NoiseModel(random_walk=n)
    x = pyalign.noise(m, 1 << 17, fs=fs, method="fractional_difference", seed=2)
    assert x.shape == (1 << 17,) and x.dtype == np.float64
    taus, devs, _, _ = pyalign.oadev(x, rate=fs, taus=[1.0])
    assert devs[0] == pytest.approx(n, rel=0.05)  # sigma(1 s) = N
    np.testing.assert_allclose(m.allan_variance([1.0, 4.0], fs), [n**2, n**2 / 4], rtol=1e-12)
    np.testing.assert_allclose(m.psd_one_sided(np.array([0.1, 1.0]), fs), 2 * n**2, rtol=1e-12)


def test_noise_model_fields_round_trip():
    m = pyalign.NoiseModel(
        quantization=1e-6,
        random_walk=2e-5,
        bias_instability=3e-6,
        rate_random_walk=4e-7,
        rate_ramp=5e-9,
        flicker_angle=6e-12,
        gauss_markov=[(1e-5, 100.0)],
        flicker_low_hz=2e-4,
    )
    d = m.to_dict()
    assert d["gauss_markov"] == [(1e-5, 100.0)]
    assert pyalign.NoiseModel(**d) == m
    assert m.random_walk == 2e-5 and m.flicker_low_hz == 2e-4
    assert m.scaled(2.0).random_walk == 4e-5
    assert pyalign.NoiseModel().is_zero() and not m.is_zero()
    assert "NoiseModel(" in repr(m)
    r = pyalign.NoiseModel.color_with_allan_deviation("red", 1e-3, 1.0, 100.0)
    assert r.rate_random_walk == pytest.approx(1e-3 * np.sqrt(3), rel=1e-15)
    assert pyalign.NoiseModel.from_color("white", 2.0, 10.0).random_walk == pytest.approx(1.0)


def test_welch_matches_scipy(white):
    fs = 25.0
    for nperseg in (None, 256, 1000):
        f, p = pyalign.welch(white, fs, nperseg=nperseg)
        L = nperseg if nperseg is not None else 2048  # largest power of two <= n/8
        sf, sp = scipy.signal.welch(
            white, fs, window="hann", nperseg=L, noverlap=L // 2, detrend="constant",
            scaling="density",
        )
        assert f.dtype == np.float64 and f.shape == p.shape == (L // 2 + 1,)
        np.testing.assert_allclose(f, sf, rtol=1e-12)
        np.testing.assert_allclose(p, sp, rtol=1e-10)


def test_log_bin_shapes(white):
    f, p = pyalign.welch(white, 100.0)
    fb, pb = pyalign.log_bin(f, p, bins_per_decade=4)
    assert fb.shape == pb.shape and 0 < len(fb) < len(f)
    assert (np.diff(fb) > 0).all() and (fb > 0).all()


def test_identify_recovers_the_terms():
    fs = 100.0
    truth = pyalign.NoiseModel(random_walk=1e-4, rate_random_walk=3.5e-5)
    x = pyalign.noise(truth, 1 << 16, fs=fs, seed=7)
    fit = pyalign.identify_from_rate(x, fs)
    n, sn = fit.n
    k, sk = fit.k
    assert abs(n - 1e-4) < 10 * sn and abs(k - 3.5e-5) < 10 * sk
    assert isinstance(fit.model, pyalign.NoiseModel) and fit.model.random_walk == n
    curve = pyalign.allan_deviation(x, rate=fs, statistic="oadev")
    same = pyalign.identify(curve)
    assert same.n == fit.n and same.taus_used == len(curve)
    assert fit.chi2 >= 0 and fit.iterations >= 1
    r = pyalign.slope_readoff(curve)
    assert set(r) == {"n", "k", "b"}
    # The same curve as arrays, as an AllanTools tuple: the same read-off, bit for bit.
    assert pyalign.slope_readoff(curve.taus, curve.devs) == r
    assert pyalign.slope_readoff(curve.as_tuple()) == r
    with pytest.raises(ValueError, match="curve = an AllanDeviation: carries its own devs"):
        pyalign.slope_readoff(curve, curve.devs)
    with pytest.raises(ValueError, match="devs = 3 values for"):
        pyalign.slope_readoff(curve.taus, curve.devs[:3])
    assert r["n"] == pytest.approx(1e-4, rel=0.2)  # sigma(1 s), N dominates there
