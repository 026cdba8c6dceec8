"""pyalign.distributed: campaigns on a Dask LocalCluster of worker processes equal the
in-process run byte for byte, survive a worker killed mid-campaign, and plain pyalign works
without Dask.

The cluster tests are skipped only when dask.distributed is not installed
(python/requirements-dev.txt installs it).
"""

import os
import subprocess
import sys
import textwrap

import pytest

import pyalign
import pyalign.distributed as pd


def _cluster():
    """A LocalCluster of 2 worker processes of 1 thread each, and its client."""
    distributed = pytest.importorskip(
        "distributed", reason="dask.distributed is not installed (pip install 'gyroalign[dask]')"
    )
    cluster = distributed.LocalCluster(
        n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0"
    )
    return cluster, distributed.Client(cluster)


@pytest.fixture(scope="module")
def client():
    cluster, client = _cluster()
    yield client
    client.close()
    cluster.close()


@pytest.fixture(scope="module")
def scenario(small):
    """The small campaign (12 jobs), one traced run per case and algorithm."""
    return small.replace(trace_runs=1)


def test_campaign_equals_the_in_process_run(client, scenario, assert_identical):
    assert len(client.scheduler_info()["workers"]) == 2
    # 12 jobs in 4 shards of 3: both workers get some.
    got = pd.montecarlo(scenario, client, shard_size=3, progress=False)
    assert_identical(got, pyalign.montecarlo(scenario))


def test_sweep_returns_each_campaign_in_order_or_by_label(client, scenario, assert_identical, capsys):
    other = scenario.replace(seed=7, trace_runs=0)
    want = [pyalign.montecarlo(s) for s in (scenario, other)]
    got = pd.sweep([scenario, other], client, shard_size=5)
    assert len(got) == 2
    for g, w in zip(got, want):
        assert_identical(g, w)
    err = capsys.readouterr().err
    assert "6/6 shards, 24/24 runs" in err and "run-steps/s" in err
    # A mapping gives a dict under the same labels; a scenario listed twice runs once.
    by_label = pd.sweep({"a": other, "b": scenario, "c": other}, client, progress=False)
    assert list(by_label) == ["a", "b", "c"]
    assert_identical(by_label["a"], want[1])
    assert_identical(by_label["b"], want[0])
    assert_identical(by_label["c"], want[1])


def test_bad_arguments_are_named(client, scenario):
    with pytest.raises(ValueError, match="shard_size = 0: must be an int >= 1"):
        pd.montecarlo(scenario, client, shard_size=0)
    with pytest.raises(ValueError, match="retries = -1"):
        pd.montecarlo(scenario, client, retries=-1)
    with pytest.raises(TypeError, match=r"scenarios\[1\] must be a pyalign.Scenario, not str"):
        pd.sweep([scenario, "paper.toml"], client)


def test_a_worker_killed_mid_campaign_changes_nothing(scenario, tmp_path, assert_identical):
    cluster, client = _cluster()
    try:
        marker = str(tmp_path / "killed")
        victim = pd._ranges(scenario.jobs, 2)[3][0]  # the first job of the 4th of 6 shards

        def install_crash(marker, start):
            # Runs in each worker process: the worker that starts the shard of `start` first
            # dies on the spot (os._exit, as a kill -9 or the OOM killer would leave it).
            # The nanny starts a fresh worker (without this hook), the scheduler reruns the
            # shard, and the marker keeps the other worker from dying too.
            import pyalign.distributed as d

            run = d._run_shard

            def crash_once(toml, lo, hi, threads):
                if lo == start and not os.path.exists(marker):
                    open(marker, "x").close()
                    os._exit(1)
                return run(toml, lo, hi, threads)

            d._run_shard = crash_once

        pids = set(client.run(os.getpid).values())
        client.run(install_crash, marker, victim)
        got = pd.montecarlo(scenario, client, shard_size=2, progress=False)
        assert os.path.exists(marker), "no worker was killed"
        assert set(client.run(os.getpid).values()) != pids, "the killed worker still runs"
        assert_identical(got, pyalign.montecarlo(scenario))
    finally:
        client.close()
        cluster.close()


def test_without_dask_pyalign_works_and_distributed_says_what_to_install(tmp_path):
    code = textwrap.dedent(
        """
        import sys
        sys.modules["dask"] = None          # as if not installed: importing it fails
        sys.modules["distributed"] = None
        import pyalign
        import pyalign.distributed
        s = pyalign.Scenario.preset().replace(runs=1, duration_s=1.0)
        assert pyalign.montecarlo(s)["summary"]["runs"] == 1
        for call in (pyalign.distributed.montecarlo, pyalign.distributed.sweep):
            try:
                call(s if call is pyalign.distributed.montecarlo else [s], None)
            except ImportError as e:
                print(e)
            else:
                raise SystemExit(f"{call.__name__} did not raise ImportError")
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=tmp_path
    )
    assert out.returncode == 0, out.stderr
    msg = "pyalign.distributed needs dask.distributed: pip install 'gyroalign[dask]'"
    assert out.stdout.splitlines() == [msg, msg]


def test_plain_import_does_not_load_dask(tmp_path):
    code = (
        "import sys, pyalign, pyalign.distributed\n"
        "print([m for m in ('dask', 'distributed') if sys.modules.get(m) is not None])"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=tmp_path
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
