"""Deviation curves computed elsewhere, for :func:`pyalign.identify`.

:func:`read_stable32` reads the "Run" table that Stable32 (W. J. Riley, Hamilton
Technical Services) shows, prints and copies: seven columns ``AF  Tau  #  Alpha
Min Sigma  Sigma  Max Sigma`` per averaging time, after ``#`` header lines. An
AllanTools ``(taus, devs, errs, ns)`` tuple needs no reader: :func:`pyalign.identify`
takes it as it is. The rules of the reader, and how identify weights each kind of curve,
are in docs/allan.md ("identify from any curve").
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from statistics import NormalDist
from typing import Optional, Tuple, Union

import numpy as np

__all__ = ["Stable32Curve", "read_stable32"]

#: Stable32's "Sigma Type" header → the statistic's name (AllanTools' function name).
SIGMA_TYPES = {
    "allan": "adev",
    "normal allan": "adev",
    "overlapping allan": "oadev",
    "modified allan": "mdev",
    "time": "tdev",
    "hadamard": "hdev",
    "overlapping hadamard": "ohdev",
    "total": "totdev",
    "modified total": "mtotdev",
    "time total": "ttotdev",
    "hadamard total": "htotdev",
    "theo1": "theo1",
}

#: erf(1/√2): the confidence of a ±1 σ interval, assumed when a file does not say.
ONE_SIGMA = 0.6826894921370859

COLUMNS = ("AF", "Tau", "#", "Alpha", "Min Sigma", "Sigma", "Max Sigma")

# A decimal number as Stable32 prints it (no inf, nan, underscores or hex); written so
# that no input makes the match backtrack more than linearly.
_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?\Z")
# Longer fields are no number Stable32 prints (it prints 5 significant digits).
_MAX_FIELD = 40


def _is_number(field: str) -> bool:
    return len(field) <= _MAX_FIELD and _NUMBER.match(field) is not None


@dataclass(frozen=True)
class Stable32Curve:
    """A Stable32 Run table: one entry per averaging time in every array.

    statistic: AllanTools' name of the "Sigma Type" ("adev", "oadev", ...), or None when
        the file does not say or names another statistic (``sigma_type`` has the text).
    ci: the "Confidence Factor" of the file (e.g. 0.683), or None.
    af: averaging factors m (int64). taus: averaging times [s]. ns: number of terms
        (int64). alpha: noise type α Stable32 used for the interval (int64).
    dev_low, devs, dev_high: Min Sigma, Sigma, Max Sigma [unit of the data].
    errs: the 1-σ error of each dev, (Max Sigma − Min Sigma)/(2z) with z the normal
        quantile of (1 + ci)/2 (z = 1.0 at 0.683), or None when a row has no interval
        (Stable32 prints 0 for both then): identify's weights.
    """

    statistic: Optional[str]
    sigma_type: Optional[str]
    ci: Optional[float]
    af: np.ndarray
    taus: np.ndarray
    ns: np.ndarray
    alpha: np.ndarray
    dev_low: np.ndarray
    devs: np.ndarray
    dev_high: np.ndarray
    errs: Optional[np.ndarray]

    def __len__(self) -> int:
        return len(self.taus)

    def as_tuple(self) -> Tuple[np.ndarray, np.ndarray, Optional[np.ndarray], np.ndarray]:
        """``(taus, devs, errs, ns)``, AllanTools' order."""
        return self.taus, self.devs, self.errs, self.ns


def _fields(line: str) -> list:
    """The fields of a data line: split at ``,`` if it has one, else ``;``, else tabs
    and spaces."""
    for sep in (",", ";"):
        if sep in line:
            return [f.strip() for f in line.split(sep)]
    return line.split()


def _header(line: str, where: str, meta: dict) -> None:
    """Keeps the Sigma Type and Confidence Factor of a header line."""
    text = line.lstrip("#").strip()
    key, sep, value = text.partition(":" if ":" in text else "=")
    key, value = key.strip().lower(), value.strip()
    if sep and key == "sigma type":
        meta["sigma_type"] = value
    elif sep and key == "confidence factor":
        ci = float(value) if _is_number(value) else float("nan")
        if not 0 < ci < 1:
            raise ValueError(
                f"{where}: Confidence Factor = {value[:_MAX_FIELD]!r}: must be a number in (0, 1)"
            )
        meta["ci"] = ci


# The checks of each column beyond "a finite number": (lowest allowed, highest, integer).
_LIMITS = {
    "AF": (1, 2**53, True),
    "#": (1, 2**53, True),
    "Alpha": (-4, 2, True),
}


def _row(fields: list, where: str) -> list:
    """The seven numbers of a data row, each checked; errors name line and column."""
    if len(fields) != len(COLUMNS):
        raise ValueError(
            f"{where}: has {len(fields)} columns: a Stable32 Run table row has "
            f"{len(COLUMNS)} ({', '.join(COLUMNS)})"
        )
    values = []
    for k, (name, field) in enumerate(zip(COLUMNS, fields), start=1):
        at = f"{where}, column {k} ({name}) = {field[:_MAX_FIELD]!r}"
        v = float(field) if _is_number(field) else None
        if v is None or not np.isfinite(v):
            raise ValueError(f"{at}: must be a finite number")
        lo, hi, integral = _LIMITS.get(name, (0, np.inf, False))
        if integral and v != round(v):
            raise ValueError(f"{at}: must be an integer")
        if not lo <= v <= hi:
            raise ValueError(f"{at}: must be in [{lo}, {hi}]")
        if name == "Tau" and v == 0:
            raise ValueError(f"{at}: must be > 0")
        values.append(v)
    lo, dev, hi = values[4:]
    if (lo, hi) != (0.0, 0.0) and not lo <= dev <= hi:
        raise ValueError(
            f"{where}: Min Sigma {fields[4]}, Sigma {fields[5]}, Max Sigma {fields[6]}: "
            "must be in increasing order (or Min and Max both 0: no interval)"
        )
    return values


def read_stable32(path: Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]) -> Stable32Curve:
    """Reads a Stable32 Run table (the text Stable32 prints or copies, or a CSV of it).

    Lines starting with ``#``, blank lines and lines before the first data row whose
    first field is not a number (a column header) are headers; ``# Sigma Type: …`` and
    ``# Confidence Factor = …`` are kept. Every other line is a row of the seven columns
    ``AF, Tau, #, Alpha, Min Sigma, Sigma, Max Sigma``, separated by ``,``, ``;`` or
    spaces/tabs; Tau strictly increasing. Returns a :class:`Stable32Curve`, which
    :func:`pyalign.identify` fits (weighted by its errs, when the table has intervals).

    Errors: OSError when the file cannot be read; ValueError naming the file, the line
    (1-based) and the column for anything else (a file that is not a Run table).
    """
    if not isinstance(path, (str, bytes, os.PathLike)):
        raise TypeError(f"path must be a str, bytes or os.PathLike, not {type(path).__name__}")
    with open(path, "rb") as f:
        raw = f.read()
    name = os.fsdecode(path)
    # Latin-1 decodes any byte: a header in Windows-1252 ("°") is harmless, and a stray
    # byte in a data row fails as "must be a finite number", naming its line and column.
    text = raw.decode("latin-1")
    meta: dict = {}
    rows: list = []
    for number, line in enumerate(text.split("\n"), start=1):
        line = line.strip()
        where = f"{name}: line {number}"
        if not line or line.startswith("#"):
            _header(line, where, meta)
            continue
        fields = _fields(line)
        if not rows and not _is_number(fields[0]):
            continue  # a column header before the data
        rows.append(_row(fields, where))
        if len(rows) > 1 and not rows[-1][1] > rows[-2][1]:
            raise ValueError(
                f"{where}, column 2 (Tau) = {fields[1]!r}: must be greater than the "
                "previous row's (strictly increasing)"
            )
    if not rows:
        raise ValueError(f"{name}: no data rows: not a Stable32 Run table ({', '.join(COLUMNS)})")
    table = np.array(rows, dtype=np.float64)
    lo, devs, hi = table[:, 4], table[:, 5], table[:, 6]
    has_interval = bool((hi > lo).all())
    # The interval at confidence ci is about dev ± z·σ (z the normal quantile of
    # (1 + ci)/2; ci = 0.683 gives z = 1.0): its half-width over z is the 1-σ error.
    z = NormalDist().inv_cdf((1 + meta.get("ci", ONE_SIGMA)) / 2)
    sigma_type = meta.get("sigma_type")
    return Stable32Curve(
        statistic=SIGMA_TYPES.get((sigma_type or "").lower()),
        sigma_type=sigma_type,
        ci=meta.get("ci"),
        af=table[:, 0].astype(np.int64),
        taus=table[:, 1].copy(),
        ns=table[:, 2].astype(np.int64),
        alpha=table[:, 3].astype(np.int64),
        dev_low=lo.copy(),
        devs=devs.copy(),
        dev_high=hi.copy(),
        errs=(hi - lo) / (2 * z) if has_interval else None,
    )
