"""pyalign against the montecarlo CLI: the same runs.csv and traces/ for the same scenario.

Needs the release binary (``cargo build --release``; ./scripts/test.sh builds it before
pytest); skipped when it is missing or older than the Rust sources.
"""

import contextlib
import csv
import json
import os
import sqlite3
import subprocess
from pathlib import Path

import numpy as np
import pytest

import pyalign

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("GYROALIGN_MONTECARLO", ROOT / "target" / "release" / "montecarlo"))


def _binary():
    if not BIN.exists():
        pytest.skip(f"{BIN} not built (cargo build --release)")
    newest = max(
        p.stat().st_mtime
        for crate in ("noise", "platform", "align")
        for p in (ROOT / "crates" / crate / "src").rglob("*.rs")
    )
    if BIN.stat().st_mtime < newest:
        pytest.skip(f"{BIN} is older than the Rust sources (cargo build --release)")
    return BIN


def run_cli(scenario, tmp_path, out="out", *args):
    """Runs the CLI on `scenario` (written to tmp_path/scenario.toml) into tmp_path/out,
    with `args` added → the output folder."""
    cfg = tmp_path / "scenario.toml"
    cfg.write_text(scenario.to_toml())
    folder = tmp_path / out
    subprocess.run(
        [str(_binary()), "--config", str(cfg), "--out", str(folder), *args, "--quiet"],
        check=True,
        capture_output=True,
        timeout=300,
    )
    return folder


def _read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _num(s):
    return float(s) if s != "" else np.nan


def test_runs_and_traces_equal_the_cli(small, tmp_path):
    s = small.replace(trace_runs=1)
    out = run_cli(s, tmp_path)
    rows = _read_csv(out / "runs.csv")
    ours = pyalign.montecarlo(s)
    runs = ours["runs"]
    assert len(rows) == s.jobs
    for g, row in enumerate(rows):
        assert int(row["job"]) == runs["job"][g]
        assert row["case"] == runs["case"][g] and row["algorithm"] == runs["algorithm"][g]
        assert row["failure"] == runs["failure"][g]
        for key in runs:
            if key.endswith(("_s", "_arcmin")):
                np.testing.assert_equal(_num(row[key]), runs[key][g], err_msg=f"{g} {key}")
    # A trajectory file, column by column, against simulate() sampled as the CLI does.
    t = pyalign.simulate(s, "white", "optimization", every=pyalign.TRACE_EVERY)
    rows = _read_csv(out / "traces" / "white-optimization-0.csv")
    assert len(rows) == len(t)
    col = lambda k: np.array([_num(r[k]) for r in rows])  # noqa: E731
    np.testing.assert_array_equal(col("t_s"), t.t)
    for i, ch in enumerate(("pitch", "roll", "heading")):
        np.testing.assert_array_equal(col(f"{ch}_arcmin"), t.error_arcmin[:, i])
    for i, ax in enumerate("xyz"):
        np.testing.assert_array_equal(col(f"gyro_{ax}"), t.gyro[:, i])
        np.testing.assert_array_equal(col(f"accel_{ax}"), t.accel[:, i])
        np.testing.assert_array_equal(col(f"command_{ax}"), t.command[:, i])
    for i, g in enumerate(("outer", "middle", "inner")):
        np.testing.assert_array_equal(col(f"gimbal_{g}"), t.gimbal[:, i])
    np.testing.assert_array_equal(col("servo").astype(bool), t.servo)
    np.testing.assert_array_equal(col("stage"), t.stage)
    np.testing.assert_array_equal(col("iteration"), t.iteration)


def test_a_shard_holds_the_cli_folders_records_of_the_same_jobs(small, tmp_path):
    out = run_cli(small, tmp_path, "shard2", "--shard", "2/3")
    lo, hi = pyalign.shard_range(small.jobs, 2, 3)
    ours = pyalign.run_shard(small, lo, hi).decode().splitlines()
    with contextlib.closing(sqlite3.connect(out / "runs.sqlite")) as db:
        cli = [r for (r,) in db.execute("select record from runs order by job")]
        db.row_factory = sqlite3.Row
        header = dict(db.execute("select * from campaign").fetchone())
    assert len(ours) == 1 + hi - lo
    # The same format: the same records, line for line, after a header naming the same
    # scenario, version and jobs (the CLI's names its shard, 2/3, too).
    assert cli == ours[1:]
    ours_header = json.loads(ours[0])
    assert header.pop("shard") == "2/3" and ours_header.pop("shard") is None
    header["gyroalign_journal"] = header.pop("format")
    assert header == ours_header and (header["start"], header["stop"]) == (lo, hi)


def _files(folder):
    """The result files of a campaign folder (its database aside), by relative path."""
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name not in ("runs.sqlite", ".lock", "scenario.toml")
    }


def test_shards_cross_the_front_ends(small, tmp_path, assert_identical):
    """Shards cut in Python merge in the CLI, and CLI shard folders merge in Python, into
    exactly the unsharded campaign's files and result."""
    exe = _binary()
    s = small.replace(trace_runs=1)
    cfg = tmp_path / "scenario.toml"
    cfg.write_text(s.to_toml())

    def cli(*args):
        subprocess.run([str(exe), *args, "--quiet"], check=True, capture_output=True, timeout=300)

    cli("--config", str(cfg), "--out", str(tmp_path / "whole"))
    whole = _files(tmp_path / "whole")
    assert "summary.json" in whole and any(k.startswith("traces/") for k in whole)

    # Python's shards, saved as files, merged by the CLI.
    parts = []
    for k in (1, 2, 3):
        p = tmp_path / f"py{k}.jsonl"
        p.write_bytes(pyalign.run_shard(s, *pyalign.shard_range(s.jobs, k, 3)))
        parts.append(str(p))
    cli("--merge", *parts, "--out", str(tmp_path / "merged"))
    assert _files(tmp_path / "merged") == whole

    # The CLI's shard folders, merged by Python (a folder, its database, or both kinds
    # mixed with a Python shard's bytes).
    folders = []
    for k in (1, 2, 3):
        d = tmp_path / f"cli{k}"
        cli("--config", str(cfg), "--shard", f"{k}/3", "--out", str(d))
        folders.append(d)
    assert_identical(pyalign.merge_shards(s, folders), pyalign.montecarlo(s))
    mixed = [str(folders[0]), folders[1] / "runs.sqlite", (tmp_path / "py3.jsonl").read_bytes()]
    assert_identical(pyalign.merge_shards(s, mixed), pyalign.montecarlo(s))
