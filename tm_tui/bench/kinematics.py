"""Kinematics figures: FK single and batch, IK single, core import time."""

from __future__ import annotations

import math
import statistics
import subprocess
import sys

import numpy as np

from tm_tui.bench import Figure, median_time


def run(quick: bool = False) -> list[Figure]:
    from tm_tui.core.teachmover import TeachMover

    arm = TeachMover()
    q = [0.1, 0.4, -0.8, 0.3, 0.2]
    n = 2000 if quick else 20000
    figures = [
        Figure(
            "FK single, TeachMover closed form",
            median_time(lambda: arm.fkine(q), number=n) * 1e6,
            "us",
            10,
        ),
        Figure(
            "FK single, generic D-H chain (5 links)",
            median_time(lambda: arm.chain.fkine(q), number=n) * 1e6,
            "us",
        ),
    ]
    rng = np.random.default_rng(1)
    N = 10000
    Q = rng.uniform(-1.5, 1.5, (N, 5))
    t = median_time(lambda: arm.chain.fkine_batch(Q), number=3 if quick else 20)
    figures.append(Figure("FK batch throughput (N=10000)", N / t, "configs/s", 2_000_000, True))
    target = (300.0, 0.0, 150.0, math.radians(-45), 0.0)
    figures.append(
        Figure(
            "IK single (all branches)",
            median_time(lambda: arm.ik(*target), number=n) * 1e6,
            "us",
            10,
        )
    )
    figures.append(
        Figure(
            "import tm_tui.core (fresh interpreter)", core_import_ms(3 if quick else 7), "ms", 150
        )
    )
    return figures


def core_import_ms(repeat: int) -> float:
    code = (
        "import time; t = time.perf_counter(); import tm_tui.core.teachmover, tm_tui.core.dh; "
        "print((time.perf_counter() - t) * 1000)"
    )
    times = []
    for _ in range(repeat):
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, check=True
        )
        times.append(float(out.stdout.strip()))
    return statistics.median(times)
