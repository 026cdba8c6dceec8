"""The text progress bar of the campaign functions (pyalign.montecarlo, pyalign.distributed)."""

from __future__ import annotations

import time
from typing import Optional, TextIO


class Progress:
    """A text progress bar on ``stream`` (None: silent): runs done of the total, shards if
    counted, elapsed time and an ETA (elapsed × runs left / runs done), redrawn in place
    on a terminal, else a line per tenth of the work; :meth:`close` adds the throughput."""

    def __init__(
        self, jobs: int, steps: int, stream: Optional[TextIO], shards: Optional[int] = None
    ) -> None:
        self.shards, self.jobs, self.steps = shards, jobs, steps
        self.stream = stream
        self.tty = stream is not None and stream.isatty()
        self.start = time.perf_counter()
        self.done_shards = self.done_jobs = 0
        self.shown_tenths = -1
        self._show()

    def advance(self, jobs: int) -> None:
        """One more shard of ``jobs`` runs done."""
        self.done_shards += 1
        self.done_jobs += jobs
        self._show()

    def update(self, done_jobs: int) -> None:
        """``done_jobs`` runs done so far (the in-process campaign's count)."""
        if done_jobs != self.done_jobs:
            self.done_jobs = done_jobs
            self._show()

    def _show(self) -> None:
        if self.stream is None:
            return
        frac = self.done_jobs / self.jobs if self.jobs else 1.0
        tenths = int(frac * 10)
        if not self.tty and tenths == self.shown_tenths:
            return
        self.shown_tenths = tenths
        width = 30
        fill = int(frac * width)
        elapsed = time.perf_counter() - self.start
        shards = f" {self.done_shards}/{self.shards} shards," if self.shards is not None else ""
        eta = (
            f", ETA {elapsed * (self.jobs - self.done_jobs) / self.done_jobs:.0f} s"
            if 0 < self.done_jobs < self.jobs
            else ""
        )
        line = (
            f"pyalign: [{'#' * fill}{'.' * (width - fill)}]{shards}"
            f" {self.done_jobs}/{self.jobs} runs, {elapsed:.0f} s{eta}"
        )
        self.stream.write(("\r" + line) if self.tty else (line + "\n"))
        self.stream.flush()

    def abort(self) -> None:
        """The work stopped (an exception): end the bar's line on a terminal."""
        if self.tty and self.stream is not None:
            self.stream.write("\n")
            self.stream.flush()

    def close(self) -> None:
        if self.stream is None:
            return
        secs = max(time.perf_counter() - self.start, 1e-9)
        end = "\n" if self.tty else ""
        self.stream.write(
            f"{end}pyalign: {self.jobs} runs in {secs:.1f} s"
            f" ({self.steps / secs:.3e} run-steps/s)\n"
        )
        self.stream.flush()
