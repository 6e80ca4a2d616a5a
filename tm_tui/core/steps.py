"""Joint angles and grip to the TeachMover's motor half-steps, and back.

This module (with ``tm_tui.protocol``) is the only place the arm's native units appear.
Angles are degrees and the grip opening millimetres here, as in waypoint programs.

The cable drive couples the joints: each wrist and elbow motor follows its link's absolute angle
to the ground, and the gripper motor must move with the elbow motor to keep the opening. The arm
counts positive steps as downward rotation, the model counts positive angles as upward:

    s1 = k1 q1;  s2 = -k2 q2;  s3 = -k3 (q2 + q3);  s4 = -k4 (q2 + q3 + q4 + q5)
    s5 = -k5 (q2 + q3 + q4 - q5);  s6 = s3 + kg g

Absolute targets are rounded to integers once; a relative move is ``target - current`` of
integers, so a long sequence never drifts.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from tm_tui.core.arm import MM_PER_INCH, ArmProfile
from tm_tui.core.errors import JointLimitError, StepRangeError

MOTORS = 6
MOTOR_NAMES = ("trunk", "shoulder", "elbow", "wrist left", "wrist right", "gripper")
INT16_MIN, INT16_MAX = -32768, 32767
LIMIT_TOL_DEG = 1e-4  # rounding noise from IK near a limit (one half-step is ~0.05 deg)


def _constants(profile: ArmProfile) -> tuple[float, float, float, float, float, float]:
    k = [j.steps_per_deg for j in profile.joints]
    return k[0], k[1], k[2], k[3], k[4], profile.grip.steps_per_inch / MM_PER_INCH


def steps_float(profile: ArmProfile, q_deg: Sequence[float], grip_mm: float) -> np.ndarray:
    """Unrounded absolute half-steps (6,) for joints (deg) and grip (mm)."""
    return steps_float_batch(profile, np.asarray(q_deg, float)[None, :], np.array([grip_mm]))[0]


def steps_float_batch(profile: ArmProfile, Q_deg: np.ndarray, grip_mm: np.ndarray) -> np.ndarray:
    """Vectorised ``steps_float``: (N, 5) joints and (N,) grips to (N, 6) half-steps."""
    k1, k2, k3, k4, k5, kg = _constants(profile)
    Q = np.asarray(Q_deg, float)
    q1, q2, q3, q4, q5 = Q.T
    s = np.empty((Q.shape[0], MOTORS))
    s[:, 0] = k1 * q1
    s[:, 1] = -k2 * q2
    s[:, 2] = -k3 * (q2 + q3)
    s[:, 3] = -k4 * (q2 + q3 + q4 + q5)
    s[:, 4] = -k5 * (q2 + q3 + q4 - q5)
    s[:, 5] = s[:, 2] + kg * np.asarray(grip_mm, float)
    return s


def joints_from_steps_batch(profile: ArmProfile, S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, 6) half-steps (integers or not) to (N, 5) joints in degrees and (N,) grip in mm."""
    k1, k2, k3, k4, k5, kg = _constants(profile)
    S = np.asarray(S, float)
    s1, s2, s3, s4, s5, s6 = S.T
    q1 = s1 / k1
    q2 = -s2 / k2
    q23 = -s3 / k3
    a = -s4 / k4  # q2 + q3 + q4 + q5
    b = -s5 / k5  # q2 + q3 + q4 - q5
    q5 = (a - b) / 2
    q4 = (a + b) / 2 - q23
    Q = np.column_stack((q1, q2, q23 - q2, q4, q5))
    return Q, (s6 - s3) / kg


def joints_from_steps(profile: ArmProfile, steps: Sequence[int]) -> tuple[tuple[float, ...], float]:
    """Motor counters (as @READ returns them) to joints (deg) and grip (mm)."""
    Q, g = joints_from_steps_batch(profile, np.asarray(steps, float)[None, :])
    return tuple(float(v) for v in Q[0]), float(g[0])


def check_joint_ranges(profile: ArmProfile, q_deg: Sequence[float], grip_mm: float) -> None:
    """Raise JointLimitError naming the first joint (or the grip) outside the profile's ranges."""
    if len(q_deg) != len(profile.joints):
        raise ValueError(f"expected {len(profile.joints)} joint angles, got {len(q_deg)}")
    for spec, value in zip(profile.joints, q_deg, strict=True):
        if not spec.min_deg - LIMIT_TOL_DEG <= value <= spec.max_deg + LIMIT_TOL_DEG:
            raise JointLimitError(spec.name, float(value), spec.min_deg, spec.max_deg, "deg")
    g = profile.grip
    if not g.min_mm - 1e-6 <= grip_mm <= g.max_mm + 1e-6:
        raise JointLimitError("grip", float(grip_mm), g.min_mm, g.max_mm, "mm")


def steps_from_joints(
    profile: ArmProfile, q_deg: Sequence[float], grip_mm: float, *, check: bool = True
) -> tuple[int, int, int, int, int, int]:
    """Absolute half-step targets (rounded once) for joints (deg) and grip (mm).

    Raises JointLimitError outside the profile's ranges (unless ``check`` is False) and
    StepRangeError for a count that a 16-bit counter cannot hold.
    """
    if check:
        check_joint_ranges(profile, q_deg, grip_mm)
    raw = steps_float(profile, q_deg, grip_mm)
    steps = tuple(int(round(v)) for v in raw)
    for name, value in zip(MOTOR_NAMES, steps, strict=True):
        if not INT16_MIN <= value <= INT16_MAX:
            raise StepRangeError(
                f"the {name} motor would need {value} half-steps; a counter holds "
                f"{INT16_MIN}..{INT16_MAX}"
            )
    return steps  # type: ignore[return-value]


def relative_steps(target: Sequence[int], current: Sequence[int]) -> tuple[int, ...]:
    """The @STEP arguments that take the counters from ``current`` to ``target`` exactly."""
    if len(target) != MOTORS or len(current) != MOTORS:
        raise ValueError("expected six motor counts")
    return tuple(int(t) - int(c) for t, c in zip(target, current, strict=True))
