"""Safety-check figures: one pose, the longest move the ranges allow, a 50-waypoint program."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tm_tui.bench import Figure, median_time

# The longest safe move found over the joint ranges (every joint and the grip end to end, save
# the shoulder, whose -35 deg always meets the table): the worst case a check has to sample.
WORST_START = ((-90.0, -20.0, 0.0, 45.0, -360.0), 0.0)
WORST_END = ((90.0, 137.0, -132.0, -54.0, 360.0), 76.2)


@dataclass(frozen=True)
class _Waypoint:
    q_deg: tuple[float, ...]
    grip_mm: float
    speed: int | None = None


def safe_program(profile, n: int, seed: int = 4) -> list[_Waypoint]:
    """n random waypoints (seeded) whose poses and moves from home are all safe: every move
    is then sampled end to end, as in a program that passes."""
    from tm_tui.core.safety import check_pose, check_segment

    rng = np.random.default_rng(seed)
    lo, hi = np.array(profile.limits_deg).T
    out: list[_Waypoint] = []
    q, g = (0.0,) * 5, 0.0
    while len(out) < n:
        q1 = tuple(float(v) for v in rng.uniform(lo, hi))
        g1 = float(rng.uniform(profile.grip.min_mm, profile.grip.max_mm))
        if check_pose(profile, q1, g1) and check_segment(profile, q, g, q1, g1):
            out.append(_Waypoint(q1, g1))
            q, g = q1, g1
    return out


def run(quick: bool = False) -> list[Figure]:
    from tm_tui.core.arm import default_profile
    from tm_tui.core.safety import (
        check_pose,
        check_program,
        check_segment,
        check_steps,
        clearances_batch,
    )
    from tm_tui.core.steps import steps_from_joints

    def timed(fn, number: int) -> float:
        """Median seconds per call; quick runs do a tenth of the calls, three times."""
        if quick:
            return median_time(fn, number=max(1, number // 10), repeat=3)
        return median_time(fn, number=number)

    profile = default_profile()
    q, g = (10.0, 30.0, -60.0, -20.0, 15.0), 20.0
    one_q, one_g = np.array([q]), np.array([g])
    rng = np.random.default_rng(2)
    lo, hi = np.array(profile.limits_deg).T
    Q = rng.uniform(lo, hi, (10000, 5))
    G = rng.uniform(profile.grip.min_mm, profile.grip.max_mm, 10000)
    figures = [
        Figure(
            "pose check (pure float math)",
            timed(lambda: check_pose(profile, q, g), 20000) * 1e6,
            "us",
            50,
        ),
        Figure(
            "pose clearances through numpy (N=1), for comparison",
            timed(lambda: clearances_batch(profile, one_q, one_g), 1000) * 1e6,
            "us",
        ),
        Figure(
            "batch clearances throughput",
            10000 / timed(lambda: clearances_batch(profile, Q, G), 10),
            "poses/s",
            None,
            True,
        ),
    ]

    worst = check_segment(profile, *WORST_START, *WORST_END)
    assert worst.kind == "ok", worst.message  # a collision would stop the sweep early
    s0 = steps_from_joints(profile, *WORST_START)
    s1 = steps_from_joints(profile, *WORST_END)
    dip = ((0.0, 17.53, -80.62, 18.09, 0.0), 0.0), ((0.0, 17.53, -80.62, -71.91, 0.0), 0.0)
    assert check_segment(profile, *dip[0], *dip[1]).kind == "collision"
    program = safe_program(profile, 50)
    report = check_program(profile, program)
    assert report.ok
    samples = sum(s.samples for s in report.segments)
    figures += [
        Figure(
            f"worst-case segment ({worst.samples} samples, all clear)",
            timed(lambda: check_segment(profile, *WORST_START, *WORST_END), 100) * 1e3,
            "ms",
            2,
        ),
        Figure(
            "check_move of that segment from motor counters",
            timed(lambda: check_steps(profile, s0, s1), 100) * 1e3,
            "ms",
            2,
        ),
        Figure(
            "colliding segment (first contact bisected)",
            timed(lambda: check_segment(profile, *dip[0], *dip[1]), 100) * 1e3,
            "ms",
            2,
        ),
        Figure(
            f"50-waypoint program, all safe ({samples} samples)",
            timed(lambda: check_program(profile, program), 10) * 1e3,
            "ms",
            100,
        ),
    ]
    figures.append(_line_figure(profile, timed))
    return figures


def _line_figure(profile, timed) -> Figure:
    """Cutting a long line move into pieces (core/line_move.py), not from its cache: what an
    edit of a line's waypoint costs before the safety check sweeps the pieces."""
    import math

    from tm_tui.core.line_move import _plan
    from tm_tui.core.program import Waypoint
    from tm_tui.core.teachmover import TeachMover

    arm = TeachMover(profile)

    def at(x: float, y: float, z: float, move: str = "joint") -> Waypoint:
        q = arm.ik(x, y, z, math.radians(-90), 0.0)[0].q_deg
        return Waypoint(q, 0.0, None, "", move)

    a, b = at(150, -100, 40), at(300, 100, 120, "line")
    tol = profile.lines.tolerance_mm
    plan = _plan.__wrapped__(profile, a, b, 3, tol)
    return Figure(
        f"line move cut ({plan.length_mm:.0f} mm, {plan.pieces} pieces, uncached)",
        timed(lambda: _plan.__wrapped__(profile, a, b, 3, tol), 20) * 1e3,
        "ms",
        20,
    )
