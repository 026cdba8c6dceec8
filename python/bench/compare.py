"""Speed of pyalign against the reference Python implementations, in one process on the
same data.

* ``pyalign.oadev`` against ``allantools.oadev``: 10⁶ rate samples, octave taus;
* pyalign's batch coloured noise (``pyalign.colored_noise``) against
  ``colorednoise.powerlaw_psd_gaussian``: 10⁷ samples of each colour, pyalign's spectral
  method (Timmer & König, as colorednoise) and its fractional-difference method;
* ``pyalign.powerlaw_psd_gaussian`` (colorednoise's own call) against
  ``colorednoise.powerlaw_psd_gaussian``: pink, 10⁶ and 10⁷ samples (target: ≥ 1).

Each timing is the best of ``--repeat`` calls (default 10), the two contenders' calls
interleaved so that both see the same state of the machine (on a VM, the cost of fresh
memory pages drifts over seconds and weighs most on the faster call). Prints the ratios
``reference time / pyalign time`` (targets: ≥ 10). Run from the project's virtual
environment after ``maturin develop --release``::

    python python/bench/compare.py
"""

from __future__ import annotations

import argparse
import os
import time
from typing import Any, Callable

import allantools  # type: ignore[import-untyped]
import colorednoise  # type: ignore[import-untyped]
import numpy as np

import pyalign

# colorednoise's exponent beta of S(f) ∝ 1/f^beta is -alpha.
BETA = {"white": 0, "pink": 1, "red": 2, "blue": -1, "violet": -2}


def best_of(repeat: int, *calls: Callable[[], Any]) -> list[float]:
    """The best time of each call over ``repeat`` rounds, the calls interleaved."""
    best = [float("inf")] * len(calls)
    for _ in range(repeat):
        for i, f in enumerate(calls):
            t = time.perf_counter()
            f()
            best[i] = min(best[i], time.perf_counter() - t)
    return best


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=10)
    p.add_argument("--noise-repeat", type=int, default=3, help="rounds for the 1e7-sample noises")
    p.add_argument("--allan-n", type=int, default=10**6)
    p.add_argument("--noise-n", type=int, default=10**7)
    a = p.parse_args()
    print(f"pyalign {pyalign.__version__}, numpy {np.__version__}, {os.cpu_count()} CPUs")

    x = np.random.default_rng(1).standard_normal(a.allan_n)
    ours = pyalign.oadev(x, rate=100.0, data_type="freq", taus="octave")
    ref = allantools.oadev(x, rate=100.0, data_type="freq", taus="octave")
    assert np.allclose(ours[1], ref[1], rtol=1e-9, atol=0), "oadev results differ"
    t_ref, t_ours = best_of(
        a.repeat,
        lambda: allantools.oadev(x, rate=100.0, data_type="freq", taus="octave"),
        lambda: pyalign.oadev(x, rate=100.0, data_type="freq", taus="octave"),
    )
    oadev_ratio = t_ref / t_ours
    print(
        f"\noadev, {a.allan_n:.0e} samples, octave taus: allantools {t_ref * 1e3:.1f} ms, "
        f"pyalign {t_ours * 1e3:.1f} ms"
    )

    print(f"\ncoloured noise, {a.noise_n:.0e} samples (times in s):")
    print(f"  {'colour':<8} {'colorednoise':>12} {'spectral':>10} {'ratio':>7} {'fracdiff':>10} {'ratio':>7}")
    ratios = {}
    for color, beta in BETA.items():
        t_cn, t_sp, t_fd = best_of(
            a.noise_repeat,
            lambda: colorednoise.powerlaw_psd_gaussian(beta, a.noise_n),
            lambda: pyalign.colored_noise(color, a.noise_n, seed=1),
            lambda: pyalign.colored_noise(color, a.noise_n, seed=1, method="fractional_difference"),
        )
        ratios[color] = (t_cn / t_sp, t_cn / t_fd)
        print(
            f"  {color:<8} {t_cn:>12.3f} {t_sp:>10.3f} {t_cn / t_sp:>6.2f}x {t_fd:>10.3f} "
            f"{t_cn / t_fd:>6.2f}x"
        )

    print("\npowerlaw_psd_gaussian(1, n), the same call in both (times in s):")
    same_call = {}
    for n in (10**6, 10**7):
        t_cn, t_ours = best_of(
            a.noise_repeat,
            lambda: colorednoise.powerlaw_psd_gaussian(1.0, n, random_state=1),
            lambda: pyalign.powerlaw_psd_gaussian(1.0, n, random_state=1),
        )
        same_call[n] = t_cn / t_ours
        print(f"  n = {n:.0e}: colorednoise {t_cn:.3f}, pyalign {t_ours:.3f}, {t_cn / t_ours:.2f}x")

    print("\nratios (reference time / pyalign time; targets >= 10, the same call >= 1):")
    print(f"  oadev vs allantools.oadev (1e6 samples):                 {oadev_ratio:.2f}x")
    print(
        "  colored_noise('pink', spectral) vs powerlaw_psd_gaussian(1) (1e7): "
        f"{ratios['pink'][0]:.2f}x"
    )
    for n, r in same_call.items():
        print(f"  powerlaw_psd_gaussian vs colorednoise's ({n:.0e}):              {r:.2f}x")


if __name__ == "__main__":
    main()
