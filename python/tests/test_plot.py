"""Every plot function renders to a non-empty PNG with the Agg backend."""

import io
import os

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

import pyalign  # noqa: E402
from pyalign import figures, plot  # noqa: E402

PNG = b"\x89PNG\r\n\x1a\n"


def png(fig):
    assert isinstance(fig, Figure)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=50)
    data = buf.getvalue()
    assert data.startswith(PNG) and len(data) > 2000
    return data


def test_noises_time():
    png(plot.noises_time())
    png(plot.noises_time({"red": np.cumsum(np.ones(100)), "white": np.zeros(100)}, unit="rad/s"))


def test_noises_psd():
    png(plot.noises_psd())
    png(plot.noises_psd({"pink": pyalign.colored_noise("pink", 4096, seed=1)}, fs=1.0))


def test_alignment(small):
    t = pyalign.simulate(small, "white", "optimization", every=10)
    png(plot.alignment(t))
    png(plot.alignment(t, yscale="linear", tolerance_arcmin=1.0, title="x"))


@pytest.mark.parametrize("algorithm", ["two_stage", "optimization"])
def test_paper_alignment(algorithm):
    png(plot.paper_alignment(algorithm))


def test_allan(white):
    d = pyalign.allan_deviation(white, rate=10.0)
    png(plot.allan(d, unit="rad/s"))
    png(plot.allan(pyalign.oadev(white)))
    png(plot.allan({"white": d, "mdev": pyalign.allan_deviation(white, statistic="mdev")}))
    png(plot.allan([d, d], slopes=[-0.5]))


def test_montecarlo_histograms(small):
    png(plot.montecarlo_histograms(pyalign.montecarlo(small)))


def test_draws_into_a_given_figure_or_axes(white):
    fig = Figure()
    assert plot.noises_time(fig=fig) is fig
    fig2 = Figure()
    ax = fig2.add_subplot()
    assert plot.allan(pyalign.allan_deviation(white), ax=ax) is fig2
    png(fig2)


def test_bad_plot_arguments(small):
    t = pyalign.simulate(small, 0, 0, every=100)
    with pytest.raises(ValueError, match="yscale"):
        plot.alignment(t, yscale="log")
    with pytest.raises(ValueError, match="curves"):
        plot.allan([])
    with pytest.raises(ValueError, match="result"):
        plot.montecarlo_histograms({})


def test_figures_script_writes_every_png(tmp_path, capsys):
    assert figures.main([str(tmp_path)]) == 0
    names = sorted(os.listdir(tmp_path))
    assert names == sorted(n for n, _ in figures.figures())
    for n in names:
        data = (tmp_path / n).read_bytes()
        assert data.startswith(PNG) and len(data) > 10_000, n


def test_error_axes_are_linear_in_the_band_with_a_tick_at_the_tolerance():
    fig = plot.paper_alignment("two_stage")
    for ax in fig.axes:
        assert ax.get_yscale() == "symlog"
        ticks = list(ax.get_yticks())
        assert 3.0 in ticks and -3.0 in ticks and 0.0 in ticks, ticks
        # No crowded log labels: plain numbers (no mathtext 10⁰) and none within the band
        # but 0 and ±3.
        labels = [t.get_text() for t in ax.get_yticklabels()]
        assert not any("$" in lab for lab in labels), labels
        assert [t for t in ticks if abs(t) < 3.0] == [0.0], ticks
        # Linear within ±3′: equal steps in data are equal steps on the axis (to round-off).
        y = ax.transData.transform([(0.0, v) for v in (-3.0, -1.5, 0.0, 1.5, 3.0)])[:, 1]
        assert np.allclose(np.diff(y), np.diff(y)[0], rtol=1e-9), y
        # The band takes a readable part of the panel: at least a fifth of its height.
        lo, hi = ax.transAxes.inverted().transform(ax.transData.transform([(0, -3.0), (0, 3.0)]))[:, 1]
        assert hi - lo >= 0.2, (lo, hi)


def test_titles_say_the_algorithm_in_words():
    for alg, words in [("two_stage", "two-stage gyrocompassing"), ("optimization", "optimization alignment")]:
        title = plot.paper_alignment(alg)._suptitle.get_text()
        assert words in title and "_" not in title, title
    assert plot.algorithm_title("kalman_2pos") == "kalman 2pos"


def test_slope_guides_lie_off_the_data():
    # Five noises that all pass through 1 at τ = 1 s and fan out: a guide through a curve's
    # point would cross another curve.
    data = plot.paper_noises(n=1 << 14)
    fig = plot.allan({c: pyalign.allan_deviation(x, rate=100.0) for c, x in data.items()})
    ax = fig.axes[0]
    guides = [ln for ln in ax.get_lines() if ln.get_gid() == "slope-guide"]
    assert len(guides) == 5
    for g in guides:
        gx, gy = (np.asarray(v, dtype=float) for v in g.get_data())
        below, above = [], []
        for c in ax.containers:  # one errorbar per curve: its line and its bars
            tx = np.asarray(c.lines[0].get_xdata(), dtype=float)
            seg = np.array(c.lines[2][0].get_segments())  # per point [(τ, low), (τ, high)]
            inside = (tx >= gx[0]) & (tx <= gx[1])
            at = np.exp(np.interp(np.log(tx[inside]), np.log(gx), np.log(gy)))
            below.append(bool(np.all(at < seg[inside, :, 1].min(axis=1))))
            above.append(bool(np.all(at > seg[inside, :, 1].max(axis=1))))
        # The guide is below every bar of every curve on its span, or above every one.
        assert all(below) or all(above), (gx, gy, below, above)


def test_histograms_say_how_many_runs_never_settled(small):
    # 60 s runs: the two-stage heading settles after about 256 s, so none of them does.
    fig = plot.montecarlo_histograms(pyalign.montecarlo(small))
    notes = {ax.get_title(): t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid() == "never-settled"}
    assert set(notes) == {"pitch", "roll", "heading"}
    assert "runs that never settled within ±3′" in notes["heading"]
    assert "noiseless, two-stage gyrocompassing: 3 of 3" in notes["heading"], notes["heading"]
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "white noise, optimization alignment" in legend and not any("_" in t for t in legend)
