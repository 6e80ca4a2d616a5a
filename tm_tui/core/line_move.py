"""Straight-line moves: the tip goes straight from the previous waypoint to this one.

The arm only makes joint moves: all motors step together, linearly in half-step space, so the
tip follows a curve (``core/plan.py``). A line move (``move = "line"``, TeachVAL's MOVES) is cut
into pieces, each a joint move between two poses on the line found by IK, with pitch, roll and
grip shared out along it in the same proportion as the distance. Between the piece ends the tip
strays from the line, and that stray is measured on the path the motors really make: each piece
runs from its rounded half-step target to the next, linearly in step space, sampled through the
forward kinematics (not only at the split points). A line takes the fewest EQUAL pieces whose
executed path stays within ``profile.lines.tolerance_mm`` of the straight line (found by trying
1, 2, 3, ... pieces: rounding makes the stray not strictly shrink with more pieces).

A line is refused before anything moves (``LineMoveError``, saying where along it) when a pose
on it is out of reach or out of a joint's range, or when it passes a singularity, where the
joints would have to turn without bound for a steady tip: a straight elbow (the edge of the
reach: the elbow cannot straighten further, nor bend without the tip leaving the line) and the
tip over the trunk axis (the trunk would have to spin round). The pose is checked every
millimetre (and every degree of pitch and roll) along the line.

Speed: a line has a tip speed (mm/s). Each piece takes (its length / the tip speed) and gets the
fastest speed setting of the speed model that is no faster than that (``SpeedModel
.speed_for_rate``), so the tip never goes faster than asked (slower only at the arm's top rate).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from tm_tui.core.arm import ArmProfile
from tm_tui.core.errors import UnreachableError
from tm_tui.core.program import Program, ProgramEditError, Waypoint
from tm_tui.core.steps import joints_from_steps_batch, steps_float_batch

SINGULAR_ELBOW_DEG = 5.0  # an elbow this close to straight is at the edge of the reach
SINGULAR_AXIS_MM = 20.0  # a tip this close to the trunk axis needs the trunk to spin round
FLIP_DEG = 20.0  # a joint turning this far between two checks 1 mm apart: the arm would flip
CHECK_MM = 1.0  # the line's poses are checked this far apart along it ...
CHECK_DEG = 1.0  # ... and this far apart in pitch and roll
MAX_CHECKS = 5000
MAX_PIECES = 400
STRAY_SAMPLE_MM = 0.5  # the executed path of a piece is sampled about this often
END_MATCH_DEG = 1e-3  # the line's last pose must be the waypoint's own joints


class LineMoveError(ProgramEditError):
    """A line move the arm cannot make: ``number`` is the waypoint it goes to, ``fraction``
    (0..1) and ``distance_mm`` (from the previous waypoint) say where along it, ``reason`` is
    "unreachable", "singular", "branch" or "pieces"."""

    def __init__(self, number: int, why: str, fraction: float, distance_mm: float, reason: str):
        self.number = number
        self.why = why
        self.fraction = fraction
        self.distance_mm = distance_mm
        self.reason = reason
        where = f"{fraction * 100:.0f} % of the way, {distance_mm:.0f} mm from waypoint"
        where += f" {number - 1}"
        super().__init__(f"waypoint {number}: the line from waypoint {number - 1} {why} ({where})")


@dataclass(frozen=True)
class LinePlan:
    """A line move cut into joint moves. ``points`` are the piece ends (joints deg, grip mm),
    the last one the waypoint itself; ``speeds`` and ``seconds`` are per piece."""

    number: int
    points: tuple[tuple[tuple[float, ...], float], ...]
    speeds: tuple[int, ...]
    seconds: tuple[float, ...]
    length_mm: float
    stray_mm: float  # the furthest the executed tip path comes from the line
    tip_speed: float

    @property
    def pieces(self) -> int:
        return len(self.points)


@dataclass(frozen=True)
class ExecutedStep:
    """One joint move the arm really makes: a joint waypoint, or one piece of a line.

    Has what ``protocol.operations.WaypointLike`` needs (``q_deg``, ``grip_mm``, ``speed``), so
    a run streams the pieces and a download stores each one as a step.
    """

    q_deg: tuple[float, ...]
    grip_mm: float
    speed: int
    index: int  # 0-based waypoint this step moves to
    piece: int = 1
    pieces: int = 1

    @property
    def number(self) -> int:
        return self.index + 1

    @property
    def label(self) -> str:
        head = f"waypoint {self.number}"
        return head if self.pieces == 1 else f"{head}, line piece {self.piece} of {self.pieces}"


# --- kinematics, vectorised --------------------------------------------------------------------


def tips_mm(profile: ArmProfile, Q_deg: np.ndarray) -> np.ndarray:
    """(N, 5) joints (deg) to (N, 3) tip positions (mm): ``TeachMover.pose``, for many at once."""
    g = profile.geometry
    Q = np.radians(np.asarray(Q_deg, float))
    q1, q2 = Q[:, 0], Q[:, 1]
    q23 = q2 + Q[:, 2]
    q234 = q23 + Q[:, 3]
    reach = (
        g.upper_arm_mm * np.cos(q2) + g.forearm_mm * np.cos(q23) + g.wrist_to_tip_mm * np.cos(q234)
    )
    z = (
        g.base_height_mm
        + g.upper_arm_mm * np.sin(q2)
        + g.forearm_mm * np.sin(q23)
        + g.wrist_to_tip_mm * np.sin(q234)
    )
    return np.column_stack((reach * np.cos(q1), reach * np.sin(q1), z))


def distance_to_segment(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (mm) of each of the (N, 3) points from the segment a-b."""
    ab = b - a
    n2 = float(ab @ ab)
    if n2 <= 1e-18:
        return np.linalg.norm(points - a, axis=1)
    t = np.clip((points - a) @ ab / n2, 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1)


def executed_path(profile: ArmProfile, targets: np.ndarray, samples_per_piece: int) -> np.ndarray:
    """(M, 3) tip positions along the joint moves between consecutive half-step ``targets``
    ((n + 1, 6) counters), each sampled ``samples_per_piece`` + 1 times, ends included."""
    t = np.linspace(0.0, 1.0, samples_per_piece + 1)
    a, b = targets[:-1], targets[1:]
    S = (a[:, None, :] + (b - a)[:, None, :] * t[None, :, None]).reshape(-1, 6)
    Q, _ = joints_from_steps_batch(profile, S)
    return tips_mm(profile, Q)


# --- planning one line -------------------------------------------------------------------------


class _Line:
    """The ideal line between two waypoints: tip, pitch, roll and grip at each fraction s."""

    def __init__(self, profile: ArmProfile, start: Waypoint, end: Waypoint, number: int):
        from tm_tui.core.teachmover import TeachMover

        self.profile = profile
        self.arm = TeachMover(profile)
        self.number = number
        self.start, self.end = start, end
        p0, p1 = self.arm.pose(start.q_rad), self.arm.pose(end.q_rad)
        self.a = np.array(p0.xyz)
        self.b = np.array(p1.xyz)
        self.angles0 = np.array([p0.pitch, p0.roll])
        self.angles1 = np.array([p1.pitch, p1.roll])
        self.length = float(np.linalg.norm(self.b - self.a))

    def fail(self, s: float, why: str, reason: str) -> LineMoveError:
        return LineMoveError(self.number, why, s, s * self.length, reason)

    def ik(self, s: float, current: Sequence[float]):
        """The IK solution at fraction s closest to ``current`` (radians)."""
        x, y, z = self.a + s * (self.b - self.a)
        pitch, roll = self.angles0 + s * (self.angles1 - self.angles0)
        try:
            return self.arm.ik(x, y, z, pitch, roll, current=current)[0]
        except UnreachableError as exc:
            raise self.fail(s, f"leaves the arm's reach: {exc}", "unreachable") from None

    def grip(self, s: float) -> float:
        return self.start.grip_mm + s * (self.end.grip_mm - self.start.grip_mm)

    def walk(self) -> tuple[np.ndarray, np.ndarray]:
        """Check the line's poses every CHECK_MM / CHECK_DEG: (K,) fractions and (K, 5) joints
        in radians. Raises LineMoveError at the first pose the arm cannot take."""
        turn = np.degrees(np.abs(self.angles1 - self.angles0)).max()
        k = max(16, math.ceil(self.length / CHECK_MM), math.ceil(turn / CHECK_DEG))
        k = min(k, MAX_CHECKS)
        fractions = np.linspace(0.0, 1.0, k + 1)
        qs = np.empty((k + 1, 5))
        prev = self.start.q_rad
        branch = None
        for i, s in enumerate(fractions):
            sol = self.ik(float(s), prev)
            q = sol.q
            if abs(math.degrees(q[2])) < SINGULAR_ELBOW_DEG:
                raise self.fail(
                    s,
                    "straightens the elbow (a singularity: the edge of the arm's reach, where "
                    "the joints cannot keep the tip on a line); keep the line further in",
                    "singular",
                )
            x, y, _ = self.a + s * (self.b - self.a)
            if math.hypot(x, y) < SINGULAR_AXIS_MM:
                raise self.fail(
                    s,
                    "passes over the trunk axis (a singularity: the trunk would have to spin "
                    "round); go round it with a joint move",
                    "singular",
                )
            jump = max(abs(math.degrees(a - b)) for a, b in zip(q, prev, strict=True))
            if i > 0 and (sol.branch != branch or jump > FLIP_DEG):
                raise self.fail(
                    s,
                    f"would make the arm flip from {branch} to {sol.branch} (a singularity)",
                    "singular",
                )
            branch = sol.branch
            qs[i] = q
            prev = q
        end_q = np.degrees(qs[-1])
        if np.abs(end_q - np.array(self.end.q_deg)).max() > END_MATCH_DEG:
            raise self.fail(
                1.0,
                f"arrives {branch}, not in the waypoint's own configuration: make it a joint "
                "move, or set the waypoint by its x, y, z",
                "branch",
            )
        return fractions, qs

    def pieces(self, n: int, fractions: np.ndarray, qs: np.ndarray) -> np.ndarray:
        """(n + 1, 6) unrounded half-steps of n equal pieces' ends (the waypoints at both ends)."""
        Q = [np.array(self.start.q_deg)]
        G = [self.start.grip_mm]
        for k in range(1, n):
            s = k / n
            near = qs[int(np.argmin(np.abs(fractions - s)))]
            Q.append(np.degrees(self.ik(s, near).q))
            G.append(self.grip(s))
        Q.append(np.array(self.end.q_deg))
        G.append(self.end.grip_mm)
        return steps_float_batch(self.profile, np.array(Q), np.array(G))


def _piece_joints(profile: ArmProfile, steps: np.ndarray, end: Waypoint):
    """The piece ends as (joints deg, grip mm): the IK poses; the last is the waypoint's own."""
    Q, G = joints_from_steps_batch(profile, steps)
    out = [(tuple(float(v) for v in q), float(g)) for q, g in zip(Q[1:-1], G[1:-1], strict=True)]
    out.append((tuple(end.q_deg), float(end.grip_mm)))
    return tuple(out)


@lru_cache(maxsize=512)
def _plan(
    profile: ArmProfile, start: Waypoint, end: Waypoint, number: int, tolerance: float
) -> LinePlan:
    line = _Line(profile, start, end, number)
    fractions, qs = line.walk()
    tip_speed = end.tip_speed if end.tip_speed is not None else profile.lines.tip_speed_mm_s
    for n in range(1, MAX_PIECES + 1):
        raw = line.pieces(n, fractions, qs)
        targets = np.round(raw)
        m = max(4, math.ceil(line.length / n / STRAY_SAMPLE_MM))
        stray = float(distance_to_segment(executed_path(profile, targets, m), line.a, line.b).max())
        if stray <= tolerance:
            break
    else:
        raise line.fail(
            0.0,
            f"needs more than {MAX_PIECES} pieces to stay within {tolerance:g} mm of the line",
            "pieces",
        )
    travel = np.abs(np.diff(targets, axis=0)).max(axis=1).astype(int)
    sm = profile.speed
    speeds, seconds = [], []
    for half_steps in travel:
        if line.length <= 1e-9 or half_steps == 0:
            sp = sm.default  # a turn of the hand on the spot: no tip speed to keep
        else:
            sp = sm.speed_for_rate(half_steps * tip_speed / (line.length / n))
        speeds.append(sp)
        seconds.append(sm.move_seconds(int(half_steps), sp))
    # the pieces' inner ends as the unrounded IK joints: rounded once, later, like any waypoint
    points = _piece_joints(profile, raw, end)
    return LinePlan(
        number, points, tuple(speeds), tuple(seconds), line.length, stray, float(tip_speed)
    )


def plan_line(
    profile: ArmProfile,
    start: Waypoint,
    end: Waypoint,
    number: int,
    tolerance_mm: float | None = None,
) -> LinePlan:
    """The line move from ``start`` to ``end`` (waypoint ``number``, 1-based) cut into pieces.

    Raises LineMoveError when the arm cannot make it. Cached: a program's lines are planned
    again only when they change.
    """
    tol = profile.lines.tolerance_mm if tolerance_mm is None else float(tolerance_mm)
    return _plan(profile, start, end, int(number), tol)


# --- a whole program ---------------------------------------------------------------------------


def line_plans(profile: ArmProfile, program: Program) -> dict[int, LinePlan | LineMoveError]:
    """Every line move of the program by 0-based waypoint index: its plan, or why it cannot run."""
    out: dict[int, LinePlan | LineMoveError] = {}
    rows = program.waypoints
    for i, wp in enumerate(rows):
        if wp.is_line and i > 0:
            try:
                out[i] = plan_line(profile, rows[i - 1], wp, i + 1)
            except LineMoveError as exc:
                out[i] = exc
    return out


def executed_steps(profile: ArmProfile, program: Program) -> list[ExecutedStep]:
    """Every joint move the arm makes for the program, in order: one per joint waypoint, one
    per piece of each line. Raises LineMoveError for a line the arm cannot make."""
    plans = line_plans(profile, program)
    out: list[ExecutedStep] = []
    for i, wp in enumerate(program.waypoints):
        plan = plans.get(i)
        if isinstance(plan, LineMoveError):
            raise plan
        if plan is None:
            out.append(ExecutedStep(wp.q_deg, wp.grip_mm, program.speed_of(i), i))
            continue
        for k, ((q, g), sp) in enumerate(zip(plan.points, plan.speeds, strict=True), start=1):
            out.append(ExecutedStep(q, g, sp, i, k, plan.pieces))
    return out


def piece_counts(profile: ArmProfile, program: Program) -> list[int]:
    """Joint moves per waypoint: 1 for a joint move, the pieces of a line (1 if it is refused)."""
    plans = line_plans(profile, program)
    return [
        plan.pieces if isinstance(plan, LinePlan) else 1
        for plan in (plans.get(i) for i in range(len(program.waypoints)))
    ]
