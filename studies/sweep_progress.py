"""Progress of a study on standard error: cases done, failed, reused and the time left.

The time left assumes the cases still to compute take as long on average as those computed so
far in this run (:func:`vbi.progress.time_left_s` with cases in place of simulated time). On a
terminal the line is rewritten in place after every case; elsewhere (a log file) a line is
printed at most every ``interval_s`` and at the end.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import TextIO

from vbi.progress import time_left_s


def _clock(seconds: float) -> str:
    if seconds != seconds or seconds == float("inf"):
        return "?"
    if seconds < 60.0:
        return f"{seconds:.1f} s"
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f"{h}:{m:02d}:{s:02d}" if h else f"{m}:{s:02d}"


class StudyProgress:
    """Count the cases of a study and print a progress line to ``stream``.

    Parameters
    ----------
    name : str
        The study's name (printed first).
    total : int
        Cases of the study.
    reused : int
        Cases already in the folder (not computed again).
    stream : file, optional
        Default ``sys.stderr``; ``None`` with ``quiet``: nothing is printed.
    interval_s : float, optional
        Least wall time between two lines off a terminal [s] (default 10).
    """

    def __init__(
        self,
        name: str,
        total: int,
        *,
        reused: int = 0,
        stream: TextIO | None = None,
        quiet: bool = False,
        interval_s: float = 10.0,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.name, self.total, self.reused = name, int(total), int(reused)
        self.done = self.failed = 0
        self.stream = None if quiet else (sys.stderr if stream is None else stream)
        try:
            self.tty = bool(self.stream is not None and self.stream.isatty())
        except (AttributeError, ValueError):
            self.tty = False
        self.interval_s, self.clock = interval_s, clock
        self.start = clock()
        self._last = -float("inf")

    def line(self) -> str:
        """``"study NAME: 5/16 cases (4 done, 1 failed, 2 reused), wall 3.2 s, left ~8.1 s"``."""
        computed = self.done + self.failed
        wall = self.clock() - self.start
        todo = self.total - self.reused
        left = time_left_s(computed, todo, wall) if todo else 0.0
        return (
            f"study {self.name}: {self.reused + computed}/{self.total} cases ({self.done} done, "
            f"{self.failed} failed, {self.reused} reused), wall {_clock(wall)}, "
            f"left ~{_clock(left)}"
        )

    def case(self, status: str) -> None:
        """Count a computed case (``"done"`` or ``"failed"``) and print if it is time."""
        if status == "done":
            self.done += 1
        else:
            self.failed += 1
        now = self.clock()
        if self.tty or now - self._last >= self.interval_s:
            self._last = now
            self._write()

    def _write(self) -> None:
        if self.stream is None:
            return
        try:
            if self.tty:
                self.stream.write(f"\r\x1b[K{self.line()}")
            else:
                self.stream.write(self.line() + "\n")
            self.stream.flush()
        except (OSError, ValueError):
            pass  # a closed stream must not stop the study

    def close(self) -> None:
        """Print the final line."""
        if self.stream is None:
            return
        if self.tty:
            self._write()
            try:
                self.stream.write("\n")
            except (OSError, ValueError):
                pass
        else:
            self._write()
