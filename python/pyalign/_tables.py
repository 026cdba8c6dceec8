"""What the results' ``to_pandas`` methods share: the ``table`` argument checked, pandas
imported."""

from __future__ import annotations

from typing import Any, Tuple


def pandas_for(table: Any, allowed: Tuple[str, ...], method: str) -> Any:
    """The pandas module for ``method(table)``, once ``table`` is one of ``allowed``:
    TypeError for a non-str, ValueError naming the allowed ones, ImportError without
    pandas."""
    if not isinstance(table, str):
        raise TypeError(f"table must be a str, not {type(table).__name__}")
    if table not in allowed:
        choices = " or ".join(repr(a) for a in allowed)
        raise ValueError(f"table = {table!r}: must be {choices}")
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError(f"{method} needs pandas: pip install pandas") from e
    return pandas
