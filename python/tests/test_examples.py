"""Contract: every script in examples/ runs as written — as a user runs it, in its own
process from an empty folder — and makes what it says it makes; the README's Python
blocks are these scripts, character for character."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"

# What each example prints or writes: (a regex every line of the check must match and how
# many such lines, the files it writes).
EXPECTED = {
    "quickstart.py": (r"two_stage", 1, ["fig8.png"]),
    "dask_sweep.py": (r"heading RMS +\d+\.\d\d′$", 12, []),
    "datasheet_to_montecarlo.py": (r"heading RMS +\d+\.\d\d′, \d+% of runs within ±3′", 5, []),
    "study_latitude.py": (r"° N: best \w+, \d+% of runs within ±3′", 4, ["latitude_sweep.png"]),
}


def run_example(name, cwd):
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / name)],
        cwd=cwd, env=env, capture_output=True, text=True, timeout=600,
    )
    assert p.returncode == 0, f"{name} failed:\n{p.stderr[-3000:]}"
    return p.stdout


def test_every_example_is_checked():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == sorted(EXPECTED)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_example_runs_as_written(name, tmp_path):
    pattern, count, files = EXPECTED[name]
    out = run_example(name, tmp_path)
    matching = [line for line in out.splitlines() if re.search(pattern, line)]
    assert len(matching) >= count, f"{name} printed:\n{out[-3000:]}"
    for f in files:
        # A rendered figure, not an empty file: a 700×450 PNG with axes is > 10 kB.
        assert (tmp_path / f).stat().st_size > 10_000, f


@pytest.mark.parametrize(
    "section, name",
    [("## Quickstart: Python", "quickstart.py"), ("## Beyond one machine: Dask", "dask_sweep.py")],
)
def test_the_readme_shows_the_example(section, name):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    m = re.search(re.escape(section) + r".*?```python\n(.*?)```", readme, re.S)
    assert m, f"the README's {section!r} has a Python block"
    assert m.group(1) == (EXAMPLES / name).read_text(encoding="utf-8")
