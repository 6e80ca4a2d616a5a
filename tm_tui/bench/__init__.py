"""Benchmarks for ``tm-tui bench``. Each module here has ``run(quick: bool) -> list[Figure]``
(a suite that takes more options lists them in ``OPTIONS``); a module whose name starts with
``_`` is a helper the suites share, not a suite.

Figures are printed, never asserted by tests: wall-clock times vary with the machine.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Figure:
    name: str
    value: float
    unit: str
    target: float | None = None
    higher_is_better: bool = False
    skipped: str = ""  # why it could not be measured here (the value is then NaN)
    low: float | None = None  # the range of the samples the value is the median of
    high: float | None = None

    @property
    def meets_target(self) -> bool | None:
        if self.target is None or self.skipped:
            return None
        return self.value >= self.target if self.higher_is_better else self.value <= self.target

    @property
    def target_text(self) -> str:
        if self.target is None:
            return ""
        return f"{'>=' if self.higher_is_better else '<='} {number_text(self.target)} {self.unit}"

    @property
    def range_text(self) -> str:
        """``(low-high)`` of the samples behind the median, "" when there is no range."""
        if self.low is None or self.high is None or self.low == self.high or self.skipped:
            return ""
        return f"({number_text(self.low)}-{number_text(self.high)})"


def number_text(value: float) -> str:
    """Figures as people read them: 2,000,000 rather than 2e+06, 0.194 rather than 0.19400."""
    return f"{value:,.0f}" if abs(value) >= 1000 else f"{value:.3g}"


def median_time(fn: Callable[[], object], *, number: int, repeat: int = 7) -> float:
    """Median over ``repeat`` runs of the mean time (s) of ``number`` calls of fn."""
    fn()  # warm up caches and lazy imports
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        runs.append((time.perf_counter() - t0) / number)
    return statistics.median(runs)
