"""pyalign: Monte Carlo simulation of the autonomous initial alignment of a gimbaled
inertial platform under the noises of its gyros and accelerometers.

The native core (``pyalign._pyalign``, Rust through pyo3) is re-exported here:

* Allan family, AllanTools' calling convention: :func:`adev`, :func:`oadev`,
  :func:`mdev`, :func:`tdev`, :func:`hdev` (non-overlapping Hadamard, as AllanTools'),
  :func:`ohdev` → ``(taus, devs, errs, ns)`` (``data_type`` defaults to ``"freq"``, rate
  samples, where AllanTools' default is ``"phase"``; tau lists trimmed as AllanTools
  trims them); :func:`allan_deviation` → an :class:`AllanDeviation` with edf and
  chi-squared confidence intervals (``ci=``, 68.27 % by default). Total deviations and
  Theo1, the same convention, without bias correction (as AllanTools): :func:`totdev`,
  :func:`mtotdev`, :func:`ttotdev`, :func:`htotdev`, :func:`theo1`; :func:`frequency2phase`,
  :func:`phase2frequency` as AllanTools'.
* Noise: :class:`NoiseModel` (IEEE Std 952 terms in SI), :func:`colored_noise`,
  :func:`noise`, :func:`powerlaw_psd_gaussian` (PyPI colorednoise's call), :func:`welch`,
  :func:`log_bin`; identification :func:`identify` (of an :class:`AllanDeviation`, an
  AllanTools tuple, ``taus, devs`` arrays of a datasheet or a :func:`read_stable32`
  table), :func:`identify_from_rate`, :func:`slope_readoff` (of the same curves).
* Alignment: :class:`Scenario` (presets, TOML, ``to_dict``/``from_dict``, dotted-path
  edits ``set``), :func:`simulate` (one run → :class:`Trajectory`), :func:`montecarlo` (a
  campaign → :class:`CampaignResult`: summary, tables, per-run columns, ``to_pandas()``;
  ``progress=True`` for a bar on stderr).
* Studies: :func:`study` runs a study file (a scenario plus a ``[study]`` table: a sweep,
  a requirement solve, an error budget) → :class:`StudyResult` (tidy columns,
  ``to_pandas()``); :func:`pyalign.plot.sweep` and :func:`pyalign.plot.budget` draw them.
* Shards of a campaign: :func:`run_shard` (a range of jobs → bytes, to run anywhere),
  :func:`merge_shards` (every shard → exactly :func:`montecarlo`'s result),
  :func:`shard_range` (the CLI's ``--shard k/n`` ranges); :mod:`pyalign.distributed` runs
  campaigns and sweeps on a Dask cluster (``pip install 'gyroalign[dask]'``).

Units are SI unless a name says otherwise (``*_arcmin``, ``*_s``). An argument of the
wrong type raises ``TypeError``, a bad value ``ValueError``, both naming the parameter; a
request that would not fit in the memory available raises ``MemoryError`` before it
allocates; domain failures (gimbal lock) raise :class:`AlignmentError`. :func:`simulate`,
:func:`montecarlo`, :func:`study`, :func:`run_shard` and :func:`merge_shards` stop on Ctrl-C
(``KeyboardInterrupt``). Plots of the paper's figures are in :mod:`pyalign.plot`
(needs matplotlib); ``python -m pyalign.figures OUTDIR`` renders them all.
"""

from ._pyalign import (
    ARCMIN_PER_RAD,
    PRESETS,
    RUNS_COLUMNS,
    TRACE_EVERY,
    AlignmentError,
    AllanDeviation,
    NoiseFit,
    NoiseModel,
    Scenario,
    Trajectory,
    __version__,
    adev,
    allan_deviation,
    colored_noise,
    frequency2phase,
    hdev,
    htotdev,
    identify,
    identify_from_rate,
    log_bin,
    mdev,
    mtotdev,
    noise,
    oadev,
    ohdev,
    phase2frequency,
    powerlaw_psd_gaussian,
    run_shard,
    shard_range,
    simulate,
    slope_readoff,
    tdev,
    theo1,
    totdev,
    ttotdev,
    welch,
)
from .campaign import CampaignResult, merge_shards, montecarlo
from .curves import Stable32Curve, read_stable32
from .studies import StudyResult, study

__all__ = [
    "ARCMIN_PER_RAD",
    "PRESETS",
    "RUNS_COLUMNS",
    "TRACE_EVERY",
    "AlignmentError",
    "AllanDeviation",
    "CampaignResult",
    "NoiseFit",
    "NoiseModel",
    "Scenario",
    "Stable32Curve",
    "StudyResult",
    "Trajectory",
    "__version__",
    "adev",
    "allan_deviation",
    "colored_noise",
    "frequency2phase",
    "hdev",
    "htotdev",
    "identify",
    "identify_from_rate",
    "log_bin",
    "mdev",
    "merge_shards",
    "montecarlo",
    "mtotdev",
    "noise",
    "oadev",
    "ohdev",
    "phase2frequency",
    "powerlaw_psd_gaussian",
    "read_stable32",
    "run_shard",
    "shard_range",
    "simulate",
    "slope_readoff",
    "study",
    "tdev",
    "theo1",
    "totdev",
    "ttotdev",
    "welch",
]
