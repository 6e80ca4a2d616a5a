"""Shared by the line-move tests: waypoints by pose, random lines within reach, and the tip's
stray from a line measured independently of ``core/line_move.py`` (scalar FK of the counters)."""

from __future__ import annotations

import math

import numpy as np

from tm_tui.core.arm import default_profile
from tm_tui.core.errors import UnreachableError
from tm_tui.core.line_move import LineMoveError, plan_line
from tm_tui.core.program import Waypoint
from tm_tui.core.safety import check_pieces
from tm_tui.core.steps import joints_from_steps
from tm_tui.core.teachmover import TeachMover

PROFILE = default_profile()
ARM = TeachMover(PROFILE)


def at_pose(x, y, z, pitch=-90.0, roll=0.0, grip=0.0, move="joint", note="", current=None):
    """The waypoint whose tip is at (x, y, z) mm, pitch and roll in degrees."""
    cur = None if current is None else current.q_rad
    sol = ARM.ik(x, y, z, math.radians(pitch), math.radians(roll), current=cur)[0]
    return Waypoint(tuple(round(v, 4) for v in sol.q_deg), grip, None, note, move)


def tip(q_deg):
    return np.array(ARM.pose([math.radians(v) for v in q_deg]).xyz)


def stray_mm(counters, a, b, samples_per_move=200):
    """Furthest the tip comes from the segment a-b while the motors step linearly from each
    counter set to the next (one @STEP each), sampled ``samples_per_move`` times per move."""
    worst = 0.0
    ab = b - a
    for s0, s1 in zip(counters[:-1], counters[1:], strict=True):
        s0, s1 = np.array(s0, float), np.array(s1, float)
        for t in np.linspace(0.0, 1.0, samples_per_move + 1):
            q, _ = joints_from_steps(PROFILE, s0 + t * (s1 - s0))
            p = tip(q)
            u = min(1.0, max(0.0, float((p - a) @ ab / (ab @ ab))))
            worst = max(worst, float(np.linalg.norm(p - (a + u * ab))))
    return worst


def random_lines(count, seed=16):
    """``count`` (start, end) waypoint pairs whose line the arm can make and that pass the
    safety check: random tip positions in front of the arm, random pitch, roll and grip."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        poses = []
        for _ in range(2):
            r, th = rng.uniform(170, 330), rng.uniform(-60, 60)
            poses.append(
                (
                    r * math.cos(math.radians(th)),
                    r * math.sin(math.radians(th)),
                    rng.uniform(40, 220),
                    rng.uniform(-90, 0),
                    rng.uniform(-45, 45),
                    rng.uniform(0, 40),
                )
            )
        try:
            a = at_pose(*poses[0])
            b = at_pose(*poses[1], move="line", current=a)
            plan = plan_line(PROFILE, a, b, 3)
        except (UnreachableError, LineMoveError):
            continue
        if check_pieces(PROFILE, [(a.q_deg, a.grip_mm), *plan.points]).ok:
            out.append((a, b))
    return out
