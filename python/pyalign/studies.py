"""Studies: a sweep over parameters, the solve for the value that just meets a requirement,
an error budget — :func:`study` runs a study file (a scenario plus a ``[study]`` table, as
``montecarlo study FILE``) in memory and returns a :class:`StudyResult`."""

from __future__ import annotations

import os
from typing import Any, Optional, Union

from . import _pyalign
from ._tables import pandas_for

__all__ = ["StudyResult", "study"]


class StudyResult(dict):  # type: ignore[type-arg]
    """A study's results (a dict):

    * ``"kind"``: ``"sweep"``, ``"solve"`` or ``"budget"``; ``"parameters"``: the paths;
      ``"requirement"``, ``"solution"`` (a solve's value, ``ci`` and every point) or None;
    * ``"points"``: study.csv as columns of numpy arrays — one row per point, noise case,
      algorithm and channel: ``point``, ``point_name``, one column per parameter, then
      summary.csv's columns (statistics with their 95 % intervals ``*_lo``/``*_hi``) and the
      requirement's value, interval and whether it is met on its channel's rows
      (``requirement_met``: ``True``/``False`` there, ``None`` elsewhere; ``point`` is an
      int64 index);
    * ``"budget"``: budget.csv as columns (a budget: one row per algorithm, channel and
      source, largest first), else empty;
    * ``"result"``: study.json as a dict (per point its name, values and requirement; its
      statistics are the ``"points"`` columns); ``"tables"``: the text the CLI prints.
    """

    def to_pandas(self, table: str = "points") -> Any:
        """``"points"`` or ``"budget"`` as a pandas DataFrame (needs pandas)."""
        pandas = pandas_for(table, ("points", "budget"), "StudyResult.to_pandas")
        df = pandas.DataFrame(self[table])
        if "requirement_met" in df:
            # True, False, or missing off the requirement's channel: pandas' nullable bool.
            df["requirement_met"] = df["requirement_met"].astype("boolean")
        return df


def study(
    config: Union[str, "os.PathLike[str]"],
    runs: Optional[int] = None,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
) -> StudyResult:
    """Runs the study ``config`` (TOML text, or the path of a study file) in memory →
    :class:`StudyResult`. ``runs``/``seed`` override the base scenario's (every point keeps
    them: common random numbers); ``threads``: worker threads (None: one per core), which
    the result does not depend on. Bad specs raise ValueError naming their key (``study.…``);
    Ctrl-C stops it (KeyboardInterrupt); a point beyond the memory available raises
    MemoryError before it starts."""
    if isinstance(config, os.PathLike):
        with open(config, encoding="utf-8") as f:
            config = f.read()
    return StudyResult(_pyalign.study(config, runs, seed, threads))
