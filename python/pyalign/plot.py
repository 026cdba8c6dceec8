"""Plots of the paper's figures and of pyalign's results (matplotlib).

* :func:`noises_time` — the five noises in the time domain, stacked (paper Fig. 3);
* :func:`noises_psd` — their power spectral densities (paper Fig. 4);
* :func:`alignment` — pitch, roll and heading errors of one run against time with the
  ±tolerance band (paper Figs. 8–9; :func:`paper_alignment` computes the noiseless runs);
* :func:`allan` — Allan deviations with their confidence intervals and slope guides;
* :func:`montecarlo_histograms` — settle times and final errors of a campaign;
* :func:`sweep` — a study's statistic against its parameter, with its 95 % interval band
  and the requirement line; :func:`budget` — an error budget's sorted bars.

Every function takes data (or computes it through the pyalign API from a seed) and an
optional matplotlib ``Axes`` (``ax``) or ``Figure`` (``fig``) to draw into, and returns the
``Figure``. Figures are made with :class:`matplotlib.figure.Figure` (no pyplot state), so
they render with any backend, e.g. ``fig.savefig("fig3.png")`` with Agg.
"""

from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from . import _pyalign as _core

__all__ = [
    "ALGORITHM_TITLES",
    "COLORS",
    "PLOT_COLORS",
    "alignment",
    "algorithm_title",
    "allan",
    "budget",
    "montecarlo_histograms",
    "noises_psd",
    "noises_time",
    "paper_alignment",
    "paper_noises",
    "sweep",
]

#: The five noises, top to bottom as in the paper's Fig. 3, with the PSD exponent α of
#: S(f) ∝ f^α.
COLORS: Tuple[Tuple[str, int], ...] = (
    ("white", 0),
    ("pink", -1),
    ("red", -2),
    ("blue", 1),
    ("violet", 2),
)

#: The matplotlib colour each noise is drawn in (white noise in grey).
PLOT_COLORS: Mapping[str, str] = {
    "white": "0.35",
    "pink": "hotpink",
    "red": "red",
    "blue": "royalblue",
    "violet": "darkviolet",
}

CHANNELS = ("pitch", "roll", "heading")

#: Each algorithm kind (and the default job's ``carousel`` label) in words, for titles and
#: legends; :func:`algorithm_title` uses it.
ALGORITHM_TITLES: Mapping[str, str] = {
    "two_stage": "two-stage gyrocompassing",
    "optimization": "optimization alignment",
    "analytic": "analytic alignment",
    "kalman": "Kalman filter alignment",
    "carousel": "Kalman filter on a carousel",
}


def algorithm_title(name: str) -> str:
    """An algorithm's kind or label in words: :data:`ALGORITHM_TITLES`, else the label with
    its underscores as spaces (``"kalman_2pos"`` → ``"kalman 2pos"``)."""
    return ALGORITHM_TITLES.get(name, name.replace("_", " "))


#: Unit suffixes of scenario keys and study.csv columns, longest first, in print.
_UNITS = (
    ("_deg_per_h_per_sqrt_h", "°/h/√h"),
    ("_m_per_s_per_sqrt_h", "m/s/√h"),
    ("_deg_per_sqrt_h", "°/√h"),
    ("_ug_per_sqrt_h", "µg/√h"),
    ("_deg_per_h2", "°/h²"),
    ("_deg_per_h", "°/h"),
    ("_ug_per_h", "µg/h"),
    ("_m_per_s2", "m/s²"),
    ("_arcmin", "′"),
    ("_arcsec", "″"),
    ("_deg", "°"),
    ("_ug", "µg"),
    ("_hz", "Hz"),
    ("_s", "s"),
    ("_m", "m"),
)

#: The requirement statistics of a study in words (``{tol}``: its tolerance).
_STATISTICS = {
    "share_within": "share of runs within ±{tol}′",
    "rms": "RMS [′]",
    "p95_abs": "95 % of runs within ± [′]",
    "settle_p95": "95th percentile of the settle time [s]",
    "steady_std": "steady-state std [′]",
}


def _words(key: str) -> str:
    """A scenario key or a study.csv column in words, its unit in brackets:
    ``arw_deg_per_sqrt_h`` → ``arw [°/√h]``, ``final_rms_arcmin`` → ``final rms [′]``."""
    for suffix, unit in _UNITS:
        if key.endswith(suffix) and len(key) > len(suffix):
            return f"{key[: -len(suffix)].replace('_', ' ')} [{unit}]"
    return key.replace("_", " ")


def _parameter_title(path: str) -> str:
    """A study's dotted parameter path in words: its last key, after the sensor or the
    noise case it belongs to (``noise_cases.*.gyro.arw_deg_per_sqrt_h`` → ``gyro arw
    [°/√h]``, ``noise_cases.white.scale`` → ``white noise scale``)."""
    parts = path.split(".")
    name = _words(parts[-1])
    if len(parts) >= 2 and parts[-2] in ("gyro", "accel"):
        return f"{parts[-2]} {name}"
    if parts[0] == "noise_cases" and len(parts) == 3 and parts[1] != "*":
        return f"{_case_title(parts[1])} {name}"
    return name


def _case_title(case: str) -> str:
    """A noise case in words: ``none`` is the noiseless run, underscores are spaces."""
    return "noiseless" if case == "none" else f"{case.replace('_', ' ')} noise"


def _error_axis(ax: Axes, tolerance_arcmin: float, data: npt.ArrayLike) -> None:
    """Make ``ax``'s y axis an error axis [arcmin] for ``data``: matplotlib's symlog scale,
    linear inside the ±tolerance band (linthresh = the tolerance), logarithmic outside,
    the band 30–45 % of the height; ticks at 0, ±tolerance and, past twice the tolerance,
    at the powers of ten and the tolerance times them that the data reach, as plain
    numbers (no crowded 10⁰ labels)."""
    y = np.asarray(data, dtype=float)
    y = y[np.isfinite(y)]
    top = float(np.max(np.abs(y))) if y.size else tolerance_arcmin
    decades = max(np.log10(max(top, tolerance_arcmin) / tolerance_arcmin), 1.0)
    # symlog's linscale k: each half of the band is as tall as k decades. The band's 2·k
    # against the data's decades past it, on one side (44 %) or both (29 %), k = 0.4·decades.
    ax.set_yscale("symlog", linthresh=tolerance_arcmin, linscale=0.4 * decades)
    ticks = [0.0, tolerance_arcmin, -tolerance_arcmin]
    k = 10.0 ** np.floor(np.log10(tolerance_arcmin))
    while k <= top:
        for p in (k, k * tolerance_arcmin):
            if 2 * tolerance_arcmin < p <= top * 1.0001:
                ticks += [p, -p] if (y < -p).any() else [p]
        k *= 10
    ax.set_yticks(sorted(ticks), [f"{t:g}".replace("-", "−") for t in sorted(ticks)])
    minor = [f * tolerance_arcmin for f in (-2 / 3, -1 / 3, 1 / 3, 2 / 3)]
    ax.set_yticks(minor, minor=True)
    lo = float(np.min(y)) if y.size else -tolerance_arcmin
    ax.set_ylim(min(lo * 1.3, -1.3 * tolerance_arcmin), max(top * 1.3, 1.3 * tolerance_arcmin))

_AllanLike = Union[
    _core.AllanDeviation,
    Tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike, npt.ArrayLike],
]


def _figure(fig: Optional[Figure], size: Tuple[float, float]) -> Figure:
    return fig if fig is not None else Figure(figsize=size, layout="constrained")


def _axes(ax: Optional[Axes], size: Tuple[float, float]) -> Tuple[Figure, Axes]:
    if ax is not None:
        f = ax.get_figure()
        if not isinstance(f, Figure):
            raise ValueError("ax: must belong to a matplotlib Figure")
        return f, ax
    fig = Figure(figsize=size, layout="constrained")
    return fig, fig.add_subplot()


def paper_noises(
    n: int = 6000, fs: float = 100.0, sigma: float = 1.0, tau: float = 1.0, seed: int = 0
) -> dict[str, npt.NDArray[np.float64]]:
    """The five noises of the paper, each scaled to the Allan deviation ``sigma`` [unit]
    at ``tau`` [s] (IEEE Std 952 asymptotic forms), ``n`` samples at ``fs`` [Hz].

    Drawn with :func:`pyalign.noise` by the spectral method, one seed per colour
    (``seed``, ``seed + 1``, …), so the result is reproducible. Units: those of ``sigma``.
    """
    out = {}
    for i, (color, _) in enumerate(COLORS):
        model = _core.NoiseModel.color_with_allan_deviation(color, sigma, tau, fs)
        out[color] = _core.noise(model, n, fs=fs, seed=seed + i)
    return out


def noises_time(
    noises: Optional[Mapping[str, npt.ArrayLike]] = None,
    *,
    fs: float = 100.0,
    unit: str = "σ(1 s)",
    fig: Optional[Figure] = None,
    seed: int = 0,
) -> Figure:
    """Paper Fig. 3: the noises in the time domain, stacked top to bottom white, pink, red,
    blue, violet.

    noises: colour → samples at ``fs`` [Hz] (any subset of the five, drawn in the paper's
        order); None: :func:`paper_noises` (60 s at ``fs``, Allan deviation 1 at 1 s).
    unit: the samples' unit, for the y labels.
    """
    data: dict[str, npt.ArrayLike] = (
        dict(noises) if noises is not None else dict(paper_noises(fs=fs, seed=seed))
    )
    names = [c for c, _ in COLORS if c in data] + [c for c in data if c not in PLOT_COLORS]
    if not names:
        raise ValueError("noises: must hold at least one series")
    fig = _figure(fig, (8.0, 1.6 * len(names) + 0.6))
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name in zip(axes, names):
        y = np.asarray(data[name], dtype=float)
        t = np.arange(y.size) / fs
        ax.plot(t, y, lw=0.6, color=PLOT_COLORS.get(name, "k"))
        ax.set_ylabel(f"{name}\n[{unit}]" if unit else name)
        ax.margins(x=0)
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("Noises in the time domain (paper Fig. 3)")
    return fig


def noises_psd(
    noises: Optional[Mapping[str, npt.ArrayLike]] = None,
    *,
    fs: float = 100.0,
    unit: str = "σ(1 s)",
    bins_per_decade: int = 10,
    models: Optional[Mapping[str, _core.NoiseModel]] = None,
    ax: Optional[Axes] = None,
    seed: int = 0,
) -> Figure:
    """Paper Fig. 4: one-sided PSDs (Welch, log-binned) of the noises, log-log.

    noises: colour → samples at ``fs`` [Hz]; None: :func:`paper_noises` of 2¹⁸ samples.
    models: colour → :class:`pyalign.NoiseModel` whose PSD is drawn dashed beside the
        estimate (None with ``noises=None``: the generating models).
    Units: frequency in Hz, PSD in unit²/Hz.
    """
    data: dict[str, npt.ArrayLike]
    if noises is None:
        data = dict(paper_noises(n=1 << 18, fs=fs, seed=seed))
        if models is None:
            models = {
                c: _core.NoiseModel.color_with_allan_deviation(c, 1.0, 1.0, fs) for c, _ in COLORS
            }
    else:
        data = dict(noises)
    fig, ax = _axes(ax, (7.0, 5.0))
    names = [c for c, _ in COLORS if c in data] + [c for c in data if c not in PLOT_COLORS]
    for name in names:
        f, p = _core.welch(data[name], fs)
        fb, pb = _core.log_bin(f, p, bins_per_decade)
        color = PLOT_COLORS.get(name, "k")
        ax.loglog(fb, pb, color=color, lw=1.4, label=name)
        if models is not None and name in models:
            ax.loglog(fb, models[name].psd_one_sided(fb, fs), color=color, lw=0.8, ls="--")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"one-sided PSD [{unit}²/Hz]" if unit else "one-sided PSD [unit²/Hz]")
    ax.set_title("Noise PSDs, Welch (paper Fig. 4); dashed: model")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return fig


def alignment(
    trajectory: _core.Trajectory,
    *,
    tolerance_arcmin: float = 3.0,
    yscale: str = "symlog",
    fig: Optional[Figure] = None,
    title: Optional[str] = None,
) -> Figure:
    """Paper Figs. 8–9: pitch, roll and heading errors [arcmin] of one run against time
    [s], one panel each, with the ±``tolerance_arcmin`` band shaded.

    yscale: "symlog" (linear within the band with ticks at 0 and ±tolerance, logarithmic
        outside: the initial degrees and the settled arcminutes on one plot) or "linear".
    """
    if yscale not in ("symlog", "linear"):
        raise ValueError(f'yscale = {yscale!r}: must be "symlog" or "linear"')
    if not (np.isfinite(tolerance_arcmin) and tolerance_arcmin > 0):
        raise ValueError(f"tolerance_arcmin = {tolerance_arcmin}: must be finite and > 0")
    fig = _figure(fig, (8.0, 7.0))
    axes = fig.subplots(3, 1, sharex=True)
    t = trajectory.t
    err = trajectory.error_arcmin
    for i, (ax, ch) in enumerate(zip(axes, CHANNELS)):
        ax.axhspan(-tolerance_arcmin, tolerance_arcmin, color="tab:green", alpha=0.15, lw=0)
        ax.axhline(tolerance_arcmin, color="tab:green", lw=0.8, ls="--")
        ax.axhline(-tolerance_arcmin, color="tab:green", lw=0.8, ls="--")
        ax.plot(t, err[:, i], color="k", lw=1.0)
        if yscale == "symlog":
            _error_axis(ax, tolerance_arcmin, err[:, i])
        ax.set_ylabel(f"{ch} [arcmin]")
        ax.grid(True, alpha=0.3)
        ax.margins(x=0)
        settle = trajectory.metrics.get(f"{ch}_settle_s")
        if settle is not None:
            ax.axvline(settle, color="tab:blue", lw=0.8, ls=":")
            ax.annotate(
                f"settled {settle:.1f} s",
                (settle, 0.92),
                xycoords=("data", "axes fraction"),
                xytext=(4, 0),
                textcoords="offset points",
                fontsize=8,
                color="tab:blue",
                va="top",
            )
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(
        title
        if title is not None
        else f"Alignment errors: {algorithm_title(trajectory.algorithm)}, "
        f"{_case_title(trajectory.case)}, run {trajectory.run} (±{tolerance_arcmin:g}′ band)"
    )
    return fig


def paper_alignment(
    algorithm: str = "two_stage",
    scenario: Optional[_core.Scenario] = None,
    *,
    every: int = 10,
    fig: Optional[Figure] = None,
) -> Figure:
    """Paper Fig. 8 (``algorithm="two_stage"``) or Fig. 9 (``"optimization"``): the
    noiseless run (case "none", run 0) of the paper preset (or ``scenario``), sampled every
    ``every`` plant steps."""
    s = scenario if scenario is not None else _core.Scenario.preset("paper")
    case = "none" if "none" in s.case_names else 0
    traj = _core.simulate(s, case, algorithm, 0, every)
    number = {"two_stage": "8", "optimization": "9"}.get(algorithm)
    title = (
        f"{algorithm_title(algorithm)}, {_case_title(traj.case)} run: pitch, roll, heading "
        "errors" + (f" (paper Fig. {number})" if number else "")
    )
    return alignment(traj, tolerance_arcmin=s.tolerance_arcmin, fig=fig, title=title)


_SLOPE_LABELS = {-1.0: "−1", -0.5: "−1/2", 0.0: "0", 0.5: "+1/2", 1.0: "+1"}


def _curve(c: _AllanLike) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, str]:
    """(taus, devs, lower, upper error, statistic) of a curve or an AllanTools tuple."""
    if isinstance(c, _core.AllanDeviation):
        d = c.devs
        return c.taus, d, d - c.dev_low, c.dev_high - d, c.statistic
    if isinstance(c, tuple) and len(c) == 4:
        taus, devs, errs, _ = (np.asarray(v, dtype=float) for v in c)
        return taus, devs, errs, errs, "dev"
    raise ValueError(
        "curves: each must be an AllanDeviation or a (taus, devs, errs, ns) tuple, "
        f"not {type(c).__name__}"
    )


#: How far a slope guide stays from the data: a factor of 2 below (or above) them.
_GUIDE_GAP = 2.0


def _envelope(
    curves: Sequence[Tuple[np.ndarray, np.ndarray, np.ndarray]],
    span: np.ndarray,
    mu: float,
    t0: float,
) -> Tuple[float, float]:
    """The least and the largest of d(τ)/(τ/t0)^μ over every curve's lower and upper bar
    ends at its taus inside ``span`` and, interpolated log-log, at the span's ends: a line
    c·(τ/t0)^μ with c below the first (above the second) stays below (above) every curve
    and bar over the span, the curves being drawn as straight segments in log-log."""
    lo, hi = np.inf, -np.inf
    for t, low, high in curves:
        for d in (low, high):
            ok = d > 0
            if ok.sum() < 2:
                continue
            tt, dd = t[ok], d[ok]
            inside = (tt >= span[0]) & (tt <= span[1])
            ends = [x for x in span if tt[0] <= x <= tt[-1]]
            at_ends = np.exp(np.interp(np.log(ends), np.log(tt), np.log(dd))) if ends else []
            taus = np.concatenate([tt[inside], ends])
            vals = np.concatenate([dd[inside], at_ends])
            if taus.size:
                r = vals / (taus / t0) ** mu
                lo, hi = min(lo, float(r.min())), max(hi, float(r.max()))
    return lo, hi


def _slope_guides(
    ax: Axes,
    curves: Sequence[Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]],
    slopes: Sequence[float],
) -> list[float]:
    """Dotted guides τ^μ, one decade either side of their anchor (the point of any curve
    whose local log-log slope is nearest μ, within 0.25, else the middle of the first), each
    drawn a factor :data:`_GUIDE_GAP` below every curve and error bar over its span, or
    above them all where that is nearer its anchor: a guide never crosses the data.
    curves: (taus, devs, lower bar end, upper bar end). Returns the guides' ends' values."""
    local = [np.gradient(np.log10(d), np.log10(t)) for t, d, _, _ in curves]
    lo = min(c[0][0] for c in curves)
    hi = max(c[0][-1] for c in curves)
    bars = [(t, low, high) for t, _, low, high in curves]
    drawn: list[float] = []
    for mu in slopes:
        best = min(
            ((abs(sl[k] - mu), i, k) for i, sl in enumerate(local) for k in range(len(sl))),
            default=None,
        )
        if best is not None and best[0] <= 0.25:
            _, i, k = best
            t0, d0 = curves[i][0][k], curves[i][1][k]
        else:
            t, d = curves[0][0], curves[0][1]
            t0 = float(np.sqrt(t[0] * t[-1]))
            d0 = float(np.exp(np.interp(np.log(t0), np.log(t), np.log(d))))
        span = np.array([max(lo, t0 / 10), min(hi, t0 * 10)])
        below, above = _envelope(bars, span, float(mu), t0)
        if not np.isfinite(below):
            continue
        below, above = below / _GUIDE_GAP, above * _GUIDE_GAP
        c = below if abs(np.log(d0 / below)) <= abs(np.log(above / d0)) else above
        ends = c * (span / t0) ** mu
        ax.plot(span, ends, color="0.45", lw=0.9, ls=":", gid="slope-guide")
        drawn.extend(ends.tolist())
        ax.annotate(
            _SLOPE_LABELS.get(float(mu), f"{mu:+g}"),
            (span[-1], ends[-1]),
            xytext=(3, 0),
            textcoords="offset points",
            fontsize=8,
            color="0.35",
            va="center",
        )
    return drawn


def allan(
    curves: Union[_AllanLike, Sequence[_AllanLike], Mapping[str, _AllanLike]],
    *,
    slopes: Sequence[float] = (-1.0, -0.5, 0.0, 0.5, 1.0),
    unit: str = "",
    ax: Optional[Axes] = None,
    title: Optional[str] = None,
) -> Figure:
    """Allan-family deviations against τ, log-log, with error bars and slope guides.

    curves: an :class:`pyalign.AllanDeviation` (error bars: its 68.27 % chi-squared
        interval ``dev_low..dev_high``), an AllanTools-style ``(taus, devs, errs, ns)``
        tuple (error bars ±errs), a sequence of them, or a mapping label → curve.
    slopes: the slope guides τ^μ drawn (dotted grey), each beside the point of a curve
        where its local log-log slope is nearest μ, below or above all the data (they never
        cross a curve or an error bar).
    unit: the deviations' unit, for the y label. τ in s.
    """
    if isinstance(curves, Mapping):
        items = list(curves.items())
    elif isinstance(curves, (_core.AllanDeviation, tuple)):
        items = [("", curves)]
    else:
        items = [("", c) for c in curves]
    if not items:
        raise ValueError("curves: must hold at least one curve")
    fig, ax = _axes(ax, (7.0, 5.0))
    drawn = []
    for label, c in items:
        taus, devs, lo, hi, stat = _curve(c)
        color = PLOT_COLORS.get(label) if label else None
        ax.errorbar(
            taus,
            devs,
            yerr=np.vstack([lo, hi]),
            fmt="o-",
            ms=3,
            lw=1.0,
            capsize=2,
            color=color,
            label=label or stat,
        )
        ok = np.isfinite(devs) & (devs > 0) & np.isfinite(taus) & (taus > 0)
        if ok.sum() >= 2:
            low, high = devs - lo, devs + hi
            drawn.append((taus[ok], devs[ok], np.where(low > 0, low, devs)[ok], high[ok]))
    ax.set_xscale("log")
    ax.set_yscale("log")
    if drawn:
        guides = _slope_guides(ax, drawn, slopes)
        every = np.concatenate([d for _, d, _, _ in drawn] + [np.asarray(guides)])
        ax.set_ylim(every.min() / 3, every.max() * 3)
    ax.set_xlabel("τ [s]")
    ax.set_ylabel(f"deviation [{unit}]" if unit else "deviation")
    ax.set_title(title if title is not None else "Allan deviation (slope guides dotted)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return fig


def _bins(x: np.ndarray, bins: int) -> Union[int, np.ndarray]:
    """Common bin edges of the finite values of x (so that groups compare)."""
    x = x[np.isfinite(x)]
    return np.histogram_bin_edges(x, bins=bins) if x.size else bins


def montecarlo_histograms(
    result: Mapping[str, Any],
    *,
    bins: int = 30,
    fig: Optional[Figure] = None,
) -> Figure:
    """Histograms of a campaign's settle times [s] (top row) and final errors [arcmin]
    (bottom row), one column per channel (pitch, roll, heading), one colour per noise case
    and algorithm.

    result: what :func:`pyalign.montecarlo` returns (its ``"runs"`` columns are used).
    Runs that never settled are left out of the settle-time panels; each panel says how
    many of each group's runs never settled within the band.
    """
    try:
        runs = result["runs"]
        case = np.asarray(runs["case"])
        alg = np.asarray(runs["algorithm"])
    except (KeyError, TypeError) as e:
        raise ValueError(f"result: must be what pyalign.montecarlo returns ({e!r} missing)") from e
    if bins < 1:
        raise ValueError(f"bins = {bins}: must be >= 1")
    summary = result.get("summary") if isinstance(result, Mapping) else None
    tol = summary.get("tolerance_arcmin") if isinstance(summary, Mapping) else None
    band = f" within ±{tol:g}′" if tol is not None else ""
    fig = _figure(fig, (11.0, 6.5))
    axes = fig.subplots(2, 3, squeeze=False)
    groups = list(dict.fromkeys(zip(case.tolist(), alg.tolist())))
    names = [f"{_case_title(c)}, {algorithm_title(a)}" for c, a in groups]
    for j, ch in enumerate(CHANNELS):
        settle = np.asarray(runs[f"{ch}_settle_s"], dtype=float)
        final = np.asarray(runs[f"{ch}_final_arcmin"], dtype=float)
        settle_bins = _bins(settle, bins)
        final_bins = _bins(final, bins)
        never = []
        for g, (c, a) in enumerate(groups):
            sel = (case == c) & (alg == a)
            s = settle[sel]
            ok = np.isfinite(s)
            color = f"C{g % 10}"
            if (~ok).any():
                never.append(f"{names[g]}: {(~ok).sum()} of {ok.size}")
            if ok.any():
                axes[0, j].hist(s[ok], bins=settle_bins, histtype="step", color=color)
            fin = final[sel]
            fin = fin[np.isfinite(fin)]
            if fin.size:
                axes[1, j].hist(fin, bins=final_bins, histtype="step", color=color)
        # The runs the panel leaves out, said in it: most of a red-noise group may be there.
        note = (
            f"runs that never settled{band}:\n" + "\n".join(never)
            if never
            else f"every run settled{band}"
        )
        # Room above the bars for the note's lines.
        axes[0, j].set_ylim(0, axes[0, j].get_ylim()[1] * (1.1 + 0.1 * (len(never) + 1)))
        axes[0, j].text(
            0.98,
            0.97,
            note,
            transform=axes[0, j].transAxes,
            ha="right",
            va="top",
            fontsize=7,
            bbox={"boxstyle": "round", "fc": "white", "ec": "0.7", "alpha": 0.9},
            gid="never-settled",
        )
        axes[0, j].set_title(ch)
        axes[0, j].set_xlabel("settle time [s]")
        axes[1, j].set_xlabel("final error [arcmin]")
        for ax in axes[:, j]:
            ax.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel("runs (that settled)")
    axes[1, 0].set_ylabel("runs")
    if groups:
        handles = [Line2D([], [], color=f"C{g % 10}", label=n) for g, n in enumerate(names)]
        fig.legend(
            handles=handles, loc="outside lower center", ncols=min(len(groups), 4), fontsize=8
        )
    fig.suptitle("Monte Carlo: settle time and final error per channel")
    return fig


def _interval_columns(statistic: str) -> Tuple[str, str]:
    """The columns of ``statistic``'s 95 % interval in study.csv (summary.csv's naming:
    ``final_rms_arcmin`` → ``final_rms_lo_arcmin``, ``within_tolerance`` →
    ``within_tolerance_lo``)."""
    if statistic == "requirement_value":
        return "requirement_lo", "requirement_hi"
    for unit in ("_arcmin", "_s"):
        if statistic.endswith(unit):
            stem = statistic[: -len(unit)]
            return f"{stem}_lo{unit}", f"{stem}_hi{unit}"
    return f"{statistic}_lo", f"{statistic}_hi"


def _study_points(result: Mapping[str, Any]) -> Mapping[str, Any]:
    try:
        points = result["points"]
        points["point"]
        return points
    except (KeyError, TypeError) as e:
        raise ValueError(f"result: must be what pyalign.study returns ({e!r} missing)") from e


def sweep(
    result: Mapping[str, Any],
    statistic: Optional[str] = None,
    *,
    channel: Optional[str] = None,
    parameter: Optional[str] = None,
    ax: Optional[Axes] = None,
) -> Figure:
    """A sweep's or a solve's statistic against its parameter: one line per noise case and
    algorithm, its 95 % interval as a band, the requirement's threshold as a line (and a
    solve's answer with its interval as a vertical line and span).

    result: what :func:`pyalign.study` returns. statistic: a column of study.csv that has
    an interval (default: the requirement's value where the study has one, else
    ``final_rms_arcmin``); channel: default the requirement's, else heading; parameter: the
    x axis (default the first). The x axis is logarithmic where the values span more than
    a factor of 20 and are all positive.
    """
    points = _study_points(result)
    params = list(result.get("parameters") or [])
    if not params:
        raise ValueError("result: a budget has no parameter to plot against; use plot.budget")
    parameter = parameter or params[0]
    if parameter not in params:
        raise ValueError(f"parameter = {parameter!r}: must be one of {params}")
    req = result.get("requirement")
    statistic = statistic or ("requirement_value" if req else "final_rms_arcmin")
    channel = channel or (req["channel"] if req else "heading")
    lo_col, hi_col = _interval_columns(statistic)
    for col in (statistic, lo_col, hi_col):
        if col not in points:
            raise ValueError(f"statistic = {statistic!r}: study.csv has no column {col!r}")
    if channel not in CHANNELS:
        raise ValueError(f"channel = {channel!r}: must be one of {CHANNELS}")
    fig, ax = _axes(ax, (7.0, 4.5))
    on = np.asarray(points["channel"]) == channel
    x_all = np.asarray(points[parameter], dtype=float)
    groups = list(dict.fromkeys(zip(np.asarray(points["case"])[on], np.asarray(points["algorithm"])[on])))
    for g, (c, a) in enumerate(groups):
        sel = on & (np.asarray(points["case"]) == c) & (np.asarray(points["algorithm"]) == a)
        order = np.argsort(x_all[sel], kind="stable")
        x = x_all[sel][order]
        y = np.asarray(points[statistic], dtype=float)[sel][order]
        lo = np.asarray(points[lo_col], dtype=float)[sel][order]
        hi = np.asarray(points[hi_col], dtype=float)[sel][order]
        color = f"C{g % 10}"
        ax.plot(x, y, "o-", color=color, ms=3, label=f"{_case_title(c)}, {algorithm_title(a)}")
        ax.fill_between(x, lo, hi, color=color, alpha=0.2, linewidth=0)
    if req and statistic == "requirement_value":
        sense = "at least" if req["at_least"] else "at most"
        ax.axhline(req["threshold"], color="k", ls="--", lw=1, label=f"requirement: {sense} {req['threshold']:g}")
    sol = result.get("solution")
    if sol:
        ax.axvline(sol["value"], color="k", lw=1, label=f"solution {sol['value']:.4g}")
        cut = " (cut by the range)" if sol.get("ci_reaches_range_end") else ""
        ax.axvspan(sol["ci"][0], sol["ci"][1], color="k", alpha=0.1, label=f"its 95 % interval{cut}")
    finite = x_all[np.isfinite(x_all)]
    if finite.size and finite.min() > 0 and finite.max() / finite.min() > 20:
        ax.set_xscale("log")
    xlabel = _parameter_title(parameter)
    ax.set_xlabel(xlabel)
    if statistic == "requirement_value" and req:
        what = _STATISTICS.get(req["statistic"], _words(req["statistic"]))
        what = what.format(tol=f"{req.get('tolerance_arcmin', 3.0):g}")
        if req.get("at_s") is not None:
            what += f" at {req['at_s']:g} s"
    else:
        what = _words(statistic)
    ax.set_ylabel(f"{channel}: {what}")
    kind = result.get("kind", "study")
    ax.set_title(f"{kind}: {channel} {what}, against {xlabel} (95 % bands)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return fig


def budget(
    result: Mapping[str, Any],
    *,
    algorithm: Optional[str] = None,
    channel: str = "heading",
    ax: Optional[Axes] = None,
) -> Figure:
    """An error budget's sources as sorted horizontal bars: each source's final-error RMS
    alone [arcmin], labelled with its share of the variance, for one algorithm (default the
    first) and channel; the root-sum-square and the all-sources RMS in the title.

    result: what :func:`pyalign.study` returns for a ``kind = "budget"`` study.
    """
    rows = result.get("budget") if isinstance(result, Mapping) else None
    if not rows or "source" not in rows:
        raise ValueError("result: must be what pyalign.study returns for a budget study")
    algs = list(dict.fromkeys(np.asarray(rows["algorithm"]).tolist()))
    algorithm = algorithm or algs[0]
    if algorithm not in algs:
        raise ValueError(f"algorithm = {algorithm!r}: must be one of {algs}")
    if channel not in CHANNELS:
        raise ValueError(f"channel = {channel!r}: must be one of {CHANNELS}")
    sel = (np.asarray(rows["algorithm"]) == algorithm) & (np.asarray(rows["channel"]) == channel)
    src = np.asarray(rows["source"])[sel]
    rms = np.asarray(rows["rms_arcmin"], dtype=float)[sel]
    share = np.asarray(rows["share"], dtype=float)[sel]
    fig, ax = _axes(ax, (7.0, 0.6 + 0.3 * max(len(src), 1)))
    y = np.arange(len(src))[::-1]
    ax.barh(y, rms, color="C0")
    ax.set_yticks(y, list(src))
    for yi, r, sh in zip(y, rms, share):
        ax.annotate(f" {100 * sh:.1f} %", (r, yi), va="center", fontsize=7)
    ax.set_xlabel(f"{channel} final-error RMS of the source alone [arcmin]")
    if len(rms):
        all_rms = float(np.asarray(rows["all_rms_arcmin"], dtype=float)[sel][0])
        rss = float(np.asarray(rows["rss_arcmin"], dtype=float)[sel][0])
        ax.set_title(f"error budget, {algorithm_title(algorithm)}, {channel}: parts' RSS {rss:.3g}′, all sources {all_rms:.3g}′")
        ax.set_xlim(0, 1.2 * max(rms.max(), 1e-300))
    ax.grid(True, axis="x", alpha=0.3)
    return fig
