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
