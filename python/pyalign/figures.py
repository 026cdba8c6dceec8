"""Render every figure of :mod:`pyalign.plot` to PNG files.

Usage: ``python -m pyalign.figures OUTDIR [--seed S]``. Writes

* ``fig3_noises_time.png`` — the five noises in the time domain (paper Fig. 3),
* ``fig4_noises_psd.png`` — their PSDs (paper Fig. 4),
* ``fig8_two_stage.png``, ``fig9_optimization.png`` — the noiseless alignment runs of the
  paper preset (paper Figs. 8–9),
* ``allan_deviation.png`` — OADEV of the five noises with error bars and slope guides,
* ``montecarlo_histograms.png`` — settle times and final errors of a small campaign
  (paper preset, cases white and red, the paper's two algorithms, 40 runs each).

Everything is computed through the pyalign API from the seed, with the Agg backend, in a
few seconds.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Callable, List, Optional

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure  # noqa: E402

from . import _pyalign as core  # noqa: E402
from . import plot  # noqa: E402


def figures(seed: int = 0) -> List[tuple[str, Callable[[], Figure]]]:
    """The figures as (file name, function drawing it) pairs."""

    def allan() -> Figure:
        fs = 100.0
        data = plot.paper_noises(n=1 << 17, fs=fs, seed=seed)
        curves = {c: core.allan_deviation(x, rate=fs) for c, x in data.items()}
        return plot.allan(
            curves, unit="σ(1 s)", title="OADEV of the five noises (68 % intervals)"
        )

    def histograms() -> Figure:
        s = core.Scenario.preset("paper").replace(
            runs=40, seed=2022 + seed, cases=["white", "red"], algorithms=["two_stage", "optimization"]
        )
        return plot.montecarlo_histograms(core.montecarlo(s))

    return [
        ("fig3_noises_time.png", lambda: plot.noises_time(seed=seed)),
        ("fig4_noises_psd.png", lambda: plot.noises_psd(seed=seed)),
        ("fig8_two_stage.png", lambda: plot.paper_alignment("two_stage")),
        ("fig9_optimization.png", lambda: plot.paper_alignment("optimization")),
        ("allan_deviation.png", allan),
        ("montecarlo_histograms.png", histograms),
    ]


def main(argv: Optional[List[str]] = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m pyalign.figures", description="Render pyalign's figures to PNG."
    )
    p.add_argument("outdir", help="folder for the PNG files (created if missing)")
    p.add_argument("--seed", type=int, default=0, help="seed of the generated noises")
    p.add_argument("--dpi", type=int, default=120, help="resolution (default 120)")
    a = p.parse_args(argv)
    os.makedirs(a.outdir, exist_ok=True)
    start = time.perf_counter()
    for name, draw in figures(a.seed):
        t = time.perf_counter()
        path = os.path.join(a.outdir, name)
        draw().savefig(path, dpi=a.dpi)
        print(f"{path} ({time.perf_counter() - t:.1f} s)")
    print(f"done in {time.perf_counter() - start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
