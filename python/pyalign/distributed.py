"""Campaigns beyond one machine: sharded Monte Carlo on a Dask cluster.

:func:`montecarlo` runs one campaign, :func:`sweep` several (e.g. sensor grades ×
latitudes), on the ``dask.distributed`` client you pass in — a ``LocalCluster``, or any
scheduler (SSH, Kubernetes, an HPC job queue through dask-jobqueue). Each campaign is cut
into shards of ``shard_size`` jobs (contiguous job ranges); each shard is one Dask task
that runs :func:`pyalign.run_shard` on a worker and sends back its zlib-compressed bytes
(about 0.1 kB per job); the client merges them with :func:`pyalign.merge_shards`. The
result is exactly :func:`pyalign.montecarlo`'s for the same scenario, bit for bit: every
job depends on nothing but the scenario and its index.

Faults: a shard whose worker dies (killed, out of memory, node lost) is run again on
another worker by the scheduler (up to ``distributed.scheduler.allowed-failures`` times,
3 by default); a shard that raises is retried ``retries`` times. Results are keyed by
shard and a shard's jobs are merged once, so a retried shard is never double-counted.

Needs ``dask.distributed`` on the client (``pip install 'gyroalign[dask]'``) and the same
pyalign version installed on every worker (the tasks import it there). Plain
``import pyalign`` does not need Dask; the functions here raise :class:`ImportError` saying
what to install when it is missing.
"""

from __future__ import annotations

import hashlib
import sys
import uuid
import zlib
from typing import (
    Any,
    Dict,
    Hashable,
    Iterator,
    List,
    Mapping,
    Optional,
    Sequence,
    Tuple,
    TypeVar,
    Union,
    cast,
    overload,
)

from . import _pyalign as _core
from ._progress import Progress
from .campaign import CampaignResult

__all__ = ["MAX_SHARD_SIZE", "SHARDS_PER_THREAD", "montecarlo", "sweep"]

#: The most jobs per shard (task) when shard_size is left to choose: a few seconds of
#: work for runs of a few minutes, so that a lost worker costs little.
MAX_SHARD_SIZE = 256

#: Shards per worker thread that an automatic shard size aims at, so that the last shards
#: to finish leave the workers idle for a small fraction of the sweep.
SHARDS_PER_THREAD = 16

_K = TypeVar("_K", bound=Hashable)
_Result = CampaignResult


def _require_distributed() -> Any:
    """The ``distributed`` module, or an ImportError saying what to install."""
    try:
        import distributed
    except ImportError as e:
        raise ImportError(
            "pyalign.distributed needs dask.distributed: pip install 'gyroalign[dask]'",
            name="distributed",
        ) from e
    return distributed


def _run_shard(toml: str, start: int, stop: int, threads: Optional[int]) -> bytes:
    """The Dask task: jobs start..stop of the scenario (as TOML) → its shard, compressed."""
    shard = _core.run_shard(_core.Scenario.from_toml(toml), start, stop, threads=threads)
    return zlib.compress(shard, 1)


def _int_arg(name: str, value: Any, lo: int) -> int:
    """An int argument >= lo; otherwise a TypeError or ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise TypeError(f"{name} must be an int, not {type(value).__name__}")
    if value < lo:
        raise ValueError(f"{name} = {value}: must be an int >= {lo}")
    return value


def _ranges(jobs: int, shard_size: int) -> List[Tuple[int, int]]:
    """The job ranges of a campaign cut into shards of at most shard_size jobs (as even as
    possible, the CLI's --shard k/n ranges)."""
    n = max(1, -(-jobs // shard_size))
    return [_core.shard_range(jobs, k, n) for k in range(1, n + 1)]


@overload
def sweep(
    scenarios: Mapping[_K, _core.Scenario],
    client: Any,
    *,
    shard_size: Optional[int] = ...,
    progress: bool = ...,
    retries: int = ...,
    threads: Optional[int] = ...,
) -> Dict[_K, _Result]: ...
@overload
def sweep(
    scenarios: Sequence[_core.Scenario],
    client: Any,
    *,
    shard_size: Optional[int] = ...,
    progress: bool = ...,
    retries: int = ...,
    threads: Optional[int] = ...,
) -> List[_Result]: ...
def sweep(
    scenarios: Union[Mapping[Any, _core.Scenario], Sequence[_core.Scenario]],
    client: Any,
    *,
    shard_size: Optional[int] = None,
    progress: bool = True,
    retries: int = 2,
    threads: Optional[int] = 1,
) -> Union[Dict[Any, _Result], List[_Result]]:
    """Runs several campaigns on a Dask cluster → each one's :func:`pyalign.montecarlo`
    result (summary, tables, runs, traces), exactly as if run in process.

    scenarios: a sequence of :class:`pyalign.Scenario` (→ a list of results, in order) or
        a mapping label → Scenario (→ a dict of results under the same labels). The shards
        of every campaign are submitted at once, so the cluster stays busy across the
        sweep; a scenario listed twice is run once.
    client: a ``distributed.Client`` (``Client(LocalCluster(...))``,
        ``Client("tcp://scheduler:8786")``, …). Its workers must have pyalign installed,
        the same version as here.
    shard_size: jobs per shard, i.e. per Dask task (each campaign is cut into
        ceil(jobs / shard_size) shards as even as possible). Larger shards mean less
        scheduling overhead (about 1 ms per task), smaller ones better balance and less work
        lost with a worker. None: SHARDS_PER_THREAD shards per thread of the cluster as it
        is now for the whole sweep, at most MAX_SHARD_SIZE jobs each.
    progress: print a progress bar (shards and runs done, elapsed time) and the throughput
        (run-steps/s) to stderr.
    retries: times a shard that raised is submitted again (Dask's ``retries``). A shard
        whose worker died is rescheduled by the scheduler whatever this is.
    threads: threads each shard uses on its worker (1 suits Dask's usual one task per core;
        None uses every core of the worker's machine). The result does not depend on it.

    A shard that still fails (its exception after the retries, or ``KilledWorker`` once the
    scheduler gives up on it) cancels the sweep and raises RuntimeError naming the shard.
    """
    distributed = _require_distributed()
    if shard_size is not None:
        shard_size = _int_arg("shard_size", shard_size, 1)
    retries = _int_arg("retries", retries, 0)
    if threads is not None:
        threads = _int_arg("threads", threads, 1)
    labels: Optional[List[Any]] = None
    if isinstance(scenarios, Mapping):
        labels = list(scenarios)
        items = [scenarios[k] for k in labels]
    else:
        items = list(scenarios)
    for i, s in enumerate(items):
        if not isinstance(s, _core.Scenario):
            where = repr(labels[i]) if labels is not None else str(i)
            raise TypeError(f"scenarios[{where}] must be a pyalign.Scenario, not {type(s).__name__}")

    if shard_size is None:
        threads_now = sum(client.nthreads().values()) or 1
        jobs = sum(s.jobs for s in items)
        shard_size = max(1, min(MAX_SHARD_SIZE, -(-jobs // (SHARDS_PER_THREAD * threads_now))))
    # One task per distinct (scenario, job range); the call's token keeps keys unique to
    # this call, so that nothing is shared with an earlier, cancelled one.
    token = uuid.uuid4().hex[:8]
    tomls = [s.to_toml() for s in items]
    shard_keys: List[List[str]] = []  # per scenario, its shards' task keys in job order
    tasks: Dict[str, Tuple[int, int, int]] = {}  # key → (first scenario, start, stop)
    for i, (s, toml) in enumerate(zip(items, tomls)):
        digest = hashlib.sha256(toml.encode()).hexdigest()[:16]
        keys = []
        for lo, hi in _ranges(s.jobs, shard_size):
            key = f"pyalign-shard-{digest}-{lo}-{hi}-{token}"
            tasks.setdefault(key, (i, lo, hi))
            keys.append(key)
        shard_keys.append(keys)
    users: Dict[str, List[int]] = {k: [] for k in tasks}  # key → scenarios still needing it
    for i, keys in enumerate(shard_keys):
        for k in keys:
            users[k].append(i)
    missing = [len(keys) for keys in shard_keys]  # per scenario, shards not yet in

    futures = {
        client.submit(_run_shard, tomls[i], lo, hi, threads, key=key, retries=retries): key
        for key, (i, lo, hi) in tasks.items()
    }
    bar = Progress(
        shards=len(tasks),
        jobs=sum(hi - lo for _, lo, hi in tasks.values()),
        steps=sum((hi - lo) * items[i].steps for i, lo, hi in tasks.values()),
        stream=sys.stderr if progress else None,
    )
    blobs: Dict[str, bytes] = {}
    results: List[Optional[_Result]] = [None] * len(items)
    try:
        for future in distributed.as_completed(list(futures)):
            key = futures.pop(future)
            i, lo, hi = tasks[key]
            try:
                blobs[key] = future.result()
            except Exception as e:
                hint = " (is pyalign installed on every worker?)" if isinstance(e, ImportError) else ""
                raise RuntimeError(
                    f"pyalign.distributed: the shard of jobs {lo}..{hi} of scenario"
                    f" {items[i].name!r} failed on the cluster{hint}: {e!r}"
                ) from e
            del future  # the cluster may forget the shard now that the client has it
            bar.advance(hi - lo)
            for j in list(users[key]):
                missing[j] -= 1
                if missing[j] == 0:
                    results[j] = _merge(items[j], shard_keys[j], blobs)
                    for k in shard_keys[j]:
                        users[k].remove(j)
                        if not users[k]:
                            blobs.pop(k, None)
    finally:
        if futures:
            client.cancel(list(futures))
    bar.close()
    # Every scenario was merged when its last shard came in.
    done = cast(List[_Result], results)
    return dict(zip(labels, done)) if labels is not None else done


def _merge(scenario: _core.Scenario, keys: Sequence[str], blobs: Mapping[str, bytes]) -> _Result:
    """Merges the shards of one scenario, decompressing one at a time."""
    shards: Iterator[bytes] = (zlib.decompress(blobs[k]) for k in keys)
    return CampaignResult(_core.merge_shards(scenario, shards))


def montecarlo(
    scenario: _core.Scenario,
    client: Any,
    *,
    shard_size: Optional[int] = None,
    progress: bool = True,
    retries: int = 2,
    threads: Optional[int] = 1,
) -> _Result:
    """Runs one campaign on a Dask cluster → exactly :func:`pyalign.montecarlo`'s result
    (summary, tables, runs, traces) for the same scenario, bit for bit.

    client, shard_size, progress, retries, threads: as for :func:`sweep`.
    """
    return sweep(
        [scenario],
        client,
        shard_size=shard_size,
        progress=progress,
        retries=retries,
        threads=threads,
    )[0]
