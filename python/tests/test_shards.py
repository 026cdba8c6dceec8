"""run_shard / merge_shards: any set of shards merges into exactly montecarlo()'s result."""

import json
import zlib

import pytest

import pyalign


@pytest.fixture(scope="module")
def traced(small):
    return small.replace(trace_runs=1)


@pytest.fixture(scope="module")
def reference(traced):
    return pyalign.montecarlo(traced)


@pytest.fixture(scope="module")
def shards(traced):
    """The campaign in 5 shards (the CLI's --shard k/5 ranges)."""
    return [
        pyalign.run_shard(traced, *pyalign.shard_range(traced.jobs, k, 5), threads=1)
        for k in range(1, 6)
    ]


def test_merged_shards_equal_the_unsharded_campaign(traced, reference, shards, assert_identical):
    assert len(reference["traces"]) == 4  # run 0 of each case and algorithm
    assert_identical(pyalign.merge_shards(traced, shards), reference)
    # In any order, and from any iterable (here a generator decompressing one at a time).
    packed = [zlib.compress(s) for s in reversed(shards)]
    assert_identical(pyalign.merge_shards(traced, (zlib.decompress(p) for p in packed)), reference)


def test_a_shard_is_the_same_whoever_runs_it(traced, shards):
    lo, hi = pyalign.shard_range(traced.jobs, 2, 5)
    assert pyalign.run_shard(traced, lo, hi, threads=2) == shards[1]
    # Shards are journals: a header, then one record per job in order.
    lines = shards[1].decode().splitlines()
    header = json.loads(lines[0])
    assert (header["start"], header["stop"]) == (lo, hi)
    assert header["scenario"] == traced.to_toml()
    assert [json.loads(line)["job"] for line in lines[1 : 1 + hi - lo]] == list(range(lo, hi))


def test_a_retried_shard_counts_once(traced, reference, shards, assert_identical):
    merged = pyalign.merge_shards(traced, shards + [shards[2], shards[0]])
    assert len(merged["runs"]["job"]) == traced.jobs
    assert merged["summary"]["groups"][0]["runs"] == traced.runs
    assert_identical(merged, reference)


def test_incomplete_shards_are_refused(traced, shards):
    lo, hi = pyalign.shard_range(traced.jobs, 3, 5)
    with pytest.raises(ValueError, match=rf"missing {hi - lo}: jobs {lo}\.\.{hi}"):
        pyalign.merge_shards(traced, shards[:2] + shards[3:])
    with pytest.raises(ValueError, match=rf"missing {traced.jobs}: jobs 0\.\.{traced.jobs}"):
        pyalign.merge_shards(traced, [])


def _checksummed(line):
    """A journal record line with its CRC-32 redone (after an edit)."""
    body = "{" + line[len('{"crc32":"12345678",') :]
    return f'{{"crc32":"{zlib.crc32(body.encode()):08x}",' + body[1:]


def test_overlapping_shards_count_each_job_once(traced, reference, shards, assert_identical):
    # The engine's one merge rule: a job held twice counts once when both records are the
    # same (a retried shard, overlapping ranges), and is refused when they differ.
    other = pyalign.run_shard(traced, 0, 3)
    assert_identical(pyalign.merge_shards(traced, [other] + shards), reference)
    lines = other.decode().splitlines()
    lines[1] = _checksummed(
        lines[1].replace('"run":0', '"run":0,"aligned_at":1.5', 1).replace('"aligned_at":null,', "", 1)
    )
    altered = ("\n".join(lines) + "\n").encode()
    with pytest.raises(ValueError, match=r"shards\[\d\] and shards\[\d\] hold different records of job 0"):
        pyalign.merge_shards(traced, [altered] + shards)


def test_foreign_or_damaged_bytes_are_refused(traced, shards):
    with pytest.raises(ValueError, match=r"shards\[0\] is of another scenario"):
        pyalign.merge_shards(traced.replace(seed=1), shards)
    with pytest.raises(ValueError, match=r"shards\[1\]: is not a gyroalign journal \(still zlib"):
        pyalign.merge_shards(traced, [shards[0], zlib.compress(shards[1])])
    # Cut in its records (or traces), and cut in its header line.
    cut = shards[0][: len(shards[0]) // 2]
    with pytest.raises(ValueError, match=r"shards\[0\]: ends in a cut line"):
        pyalign.merge_shards(traced, [cut])
    with pytest.raises(ValueError, match=r"shards\[0\]: is not a gyroalign journal \(no header line\)"):
        pyalign.merge_shards(traced, [shards[1][:20]])
    # A record altered: its checksum no longer holds; altered to claim a job of another
    # case and its checksum redone (a forgery): not one of the shard's jobs.
    lines = shards[1].decode().splitlines()
    lines[1] = lines[1].replace('"case":', '"case":9', 1)
    with pytest.raises(ValueError, match=r"shards\[0\]: line 2: fails its checksum"):
        pyalign.merge_shards(traced, [("\n".join(lines) + "\n").encode()])
    lines[1] = _checksummed(lines[1])
    with pytest.raises(ValueError, match=r"shards\[0\] holds a record of job \d+ \(case 9"):
        pyalign.merge_shards(traced, [("\n".join(lines) + "\n").encode()])
    with pytest.raises(TypeError, match=r"shards\[0\] must be bytes .* or the path"):
        pyalign.merge_shards(traced, [3])
    # A str is a path: of a CLI folder, its database or a saved shard.
    with pytest.raises(ValueError, match=r"shards\[0\]: .*nowhere.*cannot read"):
        pyalign.merge_shards(traced, ["/nowhere/shard.jsonl"])
    with pytest.raises(TypeError, match="not one bytes object"):
        pyalign.merge_shards(traced, shards[0])


def test_run_shard_checks_its_range(small):
    with pytest.raises(ValueError, match=rf"stop = 2: must be an int in \[start, jobs\] = \[3, {small.jobs}\]"):
        pyalign.run_shard(small, 3, 2)
    with pytest.raises(ValueError, match=r"start = -1"):
        pyalign.run_shard(small, -1, 2)
    with pytest.raises(ValueError, match=rf"stop = {small.jobs + 1}"):
        pyalign.run_shard(small, 0, small.jobs + 1)
    with pytest.raises(ValueError, match="threads = 0"):
        pyalign.run_shard(small, 0, 1, threads=0)
    # An empty range is a valid (empty) shard.
    assert len(pyalign.run_shard(small, 2, 2).splitlines()) == 1


def test_shard_range_tiles_the_jobs_as_the_cli():
    for jobs in (0, 1, 7, 100):
        for n in range(1, 6):
            ranges = [pyalign.shard_range(jobs, k, n) for k in range(1, n + 1)]
            assert ranges[0][0] == 0 and ranges[-1][1] == jobs
            assert all(a[1] == b[0] for a, b in zip(ranges, ranges[1:]))
            sizes = [hi - lo for lo, hi in ranges]
            assert max(sizes) - min(sizes) <= 1
    assert pyalign.shard_range(10, 3, 3) == (6, 10)
    with pytest.raises(ValueError, match=r"k = 4: must be an int in \[1, n\] = \[1, 3\]"):
        pyalign.shard_range(10, 4, 3)
    with pytest.raises(ValueError, match="n = 0"):
        pyalign.shard_range(10, 1, 0)
