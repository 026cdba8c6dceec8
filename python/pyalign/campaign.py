"""In-process Monte Carlo campaigns: :func:`montecarlo` (with a progress bar) and its
result, :class:`CampaignResult` (a dict, with ``to_pandas()``)."""

from __future__ import annotations

import io
import sys
from typing import Any, Iterable, Optional, Union

from . import _pyalign
from ._progress import Progress
from ._tables import pandas_for

__all__ = ["CampaignResult", "merge_shards", "montecarlo"]


class CampaignResult(dict):  # type: ignore[type-arg]
    """A campaign's results (a dict, as :func:`pyalign._pyalign.montecarlo` returns it):

    * ``"summary"``: summary.json as a dict; ``"summary_csv"``: summary.csv's text (one row
      per case, algorithm and channel), written by the engine's own CSV writer;
    * ``"tables"``: the text the CLI prints;
    * ``"runs"``: runs.csv as columns of numpy arrays (and ``case_index``,
      ``algorithm_index``); ``"traces"``: the kept trajectories.
    """

    def to_pandas(self, table: str = "summary") -> Any:
        """``"summary"`` (summary.csv) or ``"runs"`` (runs.csv) as a pandas DataFrame with
        the CLI file's columns, in its order (needs pandas). ``"summary"`` is read from the
        engine's CSV text, so it is the CLI's file read by ``pandas.read_csv``; ``"runs"``
        has the runs columns (``failure`` is ``""`` where the run did not fail, where
        ``read_csv`` of the file gives NaN)."""
        pandas = pandas_for(table, ("summary", "runs"), "CampaignResult.to_pandas")
        if table == "summary":
            return pandas.read_csv(io.StringIO(self["summary_csv"]))
        runs = self["runs"]
        return pandas.DataFrame({c: runs[c] for c in _pyalign.RUNS_COLUMNS})


def montecarlo(
    scenario: _pyalign.Scenario, threads: Optional[int] = None, progress: bool = False
) -> CampaignResult:
    """Runs a whole Monte Carlo campaign in this process (every job of the scenario, in
    parallel, with the GIL released) → :class:`CampaignResult`; see
    :func:`pyalign._pyalign.montecarlo` for its keys. ``threads``: worker threads (None:
    one per core), which the result does not depend on. ``progress=True`` draws a progress
    bar on stderr (runs done of the total, elapsed time, ETA; the result is the same).
    Ctrl-C stops it (KeyboardInterrupt); a result beyond the memory available raises
    MemoryError before it starts."""
    if not isinstance(progress, bool):
        raise TypeError(f"progress must be a bool, not {type(progress).__name__}")
    if not progress:
        return CampaignResult(_pyalign.montecarlo(scenario, threads))
    if not isinstance(scenario, _pyalign.Scenario):
        raise TypeError(f"scenario must be a Scenario, not {type(scenario).__name__}")
    bar = Progress(scenario.jobs, scenario.jobs * scenario.steps, sys.stderr)
    try:
        result = CampaignResult(_pyalign.montecarlo(scenario, threads, bar.update))
    except BaseException:  # KeyboardInterrupt included: the bar's line ends, then it goes on
        bar.abort()
        raise
    bar.close()
    return result


def merge_shards(
    scenario: _pyalign.Scenario, shards: Iterable[Union[bytes, str, Any]]
) -> CampaignResult:
    """Every shard of a campaign → exactly :func:`montecarlo`'s result
    (:func:`pyalign._pyalign.merge_shards`), as a :class:`CampaignResult`."""
    return CampaignResult(_pyalign.merge_shards(scenario, shards))
