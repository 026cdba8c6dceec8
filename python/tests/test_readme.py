"""The README's Python quickstart runs as written (in a temporary folder)."""

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_quickstart_runs(tmp_path, monkeypatch, capsys):
    text = README.read_text(encoding="utf-8")
    m = re.search(r"## Quickstart: Python.*?```python\n(.*?)```", text, re.S)
    assert m, "the README has a Python quickstart"
    monkeypatch.chdir(tmp_path)
    exec(compile(m.group(1), "README.md", "exec"), {})
    assert (tmp_path / "fig8.png").stat().st_size > 1000
    assert "two_stage" in capsys.readouterr().out
