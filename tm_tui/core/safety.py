"""Safety before motion: joint ranges, the table, the base and the arm itself, along the path.

The report's Virtual Command simulates every move from the arm's actual configuration and cancels
it if anything collides (chapter 4.5). This module is that simulation: the protocol layer calls
``check_move`` before a move reaches the wire, the UI calls ``check_pose`` to mark a target, and
``tm-tui check`` calls ``check_program``.

The model (dimensions from ``profile.collision``, see ``CollisionModel``):

- Capsules (a segment with a radius) around the centre lines: upper arm (shoulder to elbow),
  forearm (elbow to wrist), wrist (pitch axis to the finger roots) and two fingers, the last
  ``finger_length_mm`` of the hand, spread apart by the grip opening (the finger's end caps and
  inner faces are the capsule's surface, so at grip 0 the fingers touch and the tips are the
  tool tip). At roll 0 the fingers open sideways, across the arm's plane: they slide along the
  D-H tool frame's y axis (Paul's sliding vector).
- The table: the plane z = ``table_z_mm``; nothing but the base may come closer to it than
  ``table_margin_mm``.
- The base column: a cylinder of ``base_radius_mm`` around the trunk axis, from the table up to
  ``base_top_mm``.
- Tested pairs: every link and finger against the table; the forearm, wrist and fingers against
  the base column; the wrist and fingers against the upper arm; the fingers against the forearm.
  Links that meet at a joint (base-upper arm, upper arm-forearm, forearm-wrist, wrist-fingers)
  are not tested: their joint limits keep them apart and their capsules overlap at the joint.

Both obstacles are symmetric about the trunk axis, so no distance depends on the trunk angle:
everything is computed in the arm's vertical plane (r, z), with the fingers in parallel planes
offset sideways. Every distance is in closed form. One approximation: for a finger against the
base column the column's top rim counts as square-edged, which errs on the safe side by at most
``finger_radius_mm`` (ball-rounded rim versus square rim).

Along a path: the motors move together, linearly in half-step space, so a move is sampled in
step space densely enough that no point of the model moves more than ``path_step_mm`` between
samples. A graze that begins and ends between two samples can be missed only if it is
shallower than half of that against the table or base (a whole ``path_step_mm`` between two
moving parts); the table margin and the radii are larger. The first colliding sample is then
refined by bisection, so ``fraction`` and the pose are where contact begins.

Angles are degrees and the grip millimetres at this module's boundary (as in waypoint programs and
``core/steps.py``); ``check_pose_rad`` takes radians like ``TeachMover``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from tm_tui.core.arm import MM_PER_INCH, ArmProfile
from tm_tui.core.errors import (
    CollisionError,
    JointLimitError,
    StepRangeError,
    TmTuiError,
    UnreachableError,
)
from tm_tui.core.steps import (
    INT16_MAX,
    INT16_MIN,
    LIMIT_TOL_DEG,
    MOTOR_NAMES,
    MOTORS,
    joints_from_steps_batch,
    steps_float_batch,
)

TABLE = "table"
BASE = "base"
UPPER_ARM = "upper arm"
FOREARM = "forearm"
WRIST = "wrist"
LEFT_FINGER = "left finger"
RIGHT_FINGER = "right finger"
LINKS = (UPPER_ARM, FOREARM, WRIST, LEFT_FINGER, RIGHT_FINGER)

# Every tested (part, obstacle) pair, in the order of the clearance vectors below.
PAIRS: tuple[tuple[str, str], ...] = (
    (UPPER_ARM, TABLE),
    (FOREARM, TABLE),
    (WRIST, TABLE),
    (LEFT_FINGER, TABLE),
    (RIGHT_FINGER, TABLE),
    (FOREARM, BASE),
    (WRIST, BASE),
    (LEFT_FINGER, BASE),
    (RIGHT_FINGER, BASE),
    (WRIST, UPPER_ARM),
    (LEFT_FINGER, UPPER_ARM),
    (RIGHT_FINGER, UPPER_ARM),
    (LEFT_FINGER, FOREARM),
    (RIGHT_FINGER, FOREARM),
)
N_PAIRS = len(PAIRS)

GRIP_TOL_MM = 1e-6  # as steps.check_joint_ranges
CHUNK = 2048  # samples evaluated at once: bounds memory on a very long or finely sampled move
_BISECT = 14  # refinements of the first contact: the sample spacing over 2**14
_PARALLEL = 1e-12  # relative size of a segment-pair determinant treated as parallel


# --- results -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class SafetyResult:
    """The verdict on a pose or a move. Truthy when safe.

    ``kind`` is "ok", "limit" (outside a joint, grip or counter range: the UI's yellow X) or
    "collision" (the red X). ``message`` says what and where in words a student can act on.
    ``parts`` names the colliding pair (part, obstacle), or the joint for a limit. ``fraction``
    (0..1 along a move, None for a pose), ``q_deg`` and ``grip_mm`` locate where it happens (for
    a move: where contact begins; for a safe move: its closest approach). ``depth_mm`` is the
    deepest the pose or move would go into it. ``clearance_mm`` is the smallest clearance over
    every tested pair (negative: a depth) and ``closest`` its pair, for safe results too.
    ``samples`` is how many poses of a move were checked.
    """

    kind: str
    message: str
    parts: tuple[str, ...] | None = None
    fraction: float | None = None
    q_deg: tuple[float, ...] | None = None
    grip_mm: float | None = None
    depth_mm: float | None = None
    clearance_mm: float | None = None
    closest: tuple[str, str] | None = None
    samples: int = 1
    # (joint or motor, value, low, high, unit) for a "limit" result
    limit: tuple[str, float, float, float, str] | None = None
    reason: str = "ok"  # "ok", "joint_limit", "step_range", "collision", "line"

    def __bool__(self) -> bool:
        return self.kind == "ok"

    @property
    def ok(self) -> bool:
        return self.kind == "ok"

    def error(self) -> TmTuiError | None:
        """The typed error this result stands for (None when safe); it carries ``.result``."""
        if self.kind == "ok":
            return None
        err: TmTuiError
        if self.kind == "collision":
            err = CollisionError(self.message)
        elif self.reason == "line":  # a line move the arm cannot make (core/line_move.py)
            err = UnreachableError("line", self.message)
        elif self.reason == "step_range" or self.limit is None:
            err = StepRangeError(self.message)
        else:
            err = JointLimitError(*self.limit)
            err.args = (self.message,)  # keep the context ("the target: ...") in str(err)
        err.result = self  # type: ignore[attr-defined]
        return err

    def raise_if_unsafe(self) -> SafetyResult:
        """Raise ``CollisionError``, ``JointLimitError`` or ``StepRangeError`` unless safe."""
        err = self.error()
        if err is not None:
            raise err
        return self


@dataclass(frozen=True)
class ProgramReport:
    """Per-waypoint and per-move verdicts of a waypoint program.

    ``segments[i]`` is the move into ``waypoints[i]``: from the start pose for i = 0, from
    waypoint i - 1 otherwise. ``seconds[i]`` is its estimated duration at the waypoint's speed.
    """

    waypoints: list[SafetyResult]
    segments: list[SafetyResult]
    labels: list[str] = field(default_factory=list)
    start_label: str = "home"
    seconds: list[float] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return all(self.waypoints) and all(self.segments)

    def __bool__(self) -> bool:
        return self.ok

    def _label(self, i: int) -> str:
        return self.labels[i] if i < len(self.labels) else str(i + 1)

    def _move_label(self, i: int) -> str:
        start = self.start_label if i == 0 else self._label(i - 1).split(" ")[0]
        return f"move {start} -> {self._label(i).split(' ')[0]}"

    def failures(self) -> list[tuple[str, int, SafetyResult]]:
        """(what, index, result) for each unsafe waypoint ("waypoint") or move ("move")."""
        out = []
        for i, (seg, way) in enumerate(zip(self.segments, self.waypoints, strict=True)):
            if not seg:
                out.append(("move", i, seg))
            if not way:
                out.append(("waypoint", i, way))
        return out

    def lines(self) -> list[str]:
        """One line per move and per waypoint, in the order the arm would go."""
        from tm_tui.core.plan import format_seconds  # the one rounding of a duration

        out = []
        for i, (seg, way) in enumerate(zip(self.segments, self.waypoints, strict=True)):
            secs = f", {format_seconds(self.seconds[i])}" if i < len(self.seconds) else ""
            out.append(f"{self._move_label(i)}: {_verdict(seg, secs)}")
            out.append(f"waypoint {self._label(i)}: {_verdict(way, '')}")
        return out

    @property
    def summary(self) -> str:
        n = len(self.waypoints)
        bad = self.failures()
        head = f"{n} waypoint{'s' * (n != 1)}, {n} move{'s' * (n != 1)}"
        if not bad:
            return f"{head}: all safe"
        where = ", ".join(
            f"{self._move_label(i) if what == 'move' else 'waypoint ' + self._label(i)} ({r.kind})"
            for what, i, r in bad[:4]
        )
        more = f" and {len(bad) - 4} more" if len(bad) > 4 else ""
        return f"{head}: {len(bad)} problem{'s' * (len(bad) != 1)}: {where}{more}"


def _verdict(result: SafetyResult, extra: str) -> str:
    if result:
        return f"ok{extra}: {result.message.removeprefix('safe: ')}"
    head = "OUT OF RANGE" if result.kind == "limit" else "COLLISION"
    return f"{head}: {result.message}"


# --- the model, prepared once per profile -------------------------------------------------------


class _Model:
    """Profile numbers the checks use, flattened into attributes for fast scalar math."""

    def __init__(self, profile: ArmProfile):
        g, c = profile.geometry, profile.collision
        self.profile = profile
        self.H = g.base_height_mm
        self.La = g.upper_arm_mm
        self.Lb = g.forearm_mm
        self.L2 = g.wrist_to_tip_mm
        self.rf = c.finger_radius_mm
        self.Lw = g.wrist_to_tip_mm - c.finger_length_mm  # wrist capsule: pitch axis to roots
        # finger centre line, so that each finger's capsule spans exactly [Lw, L2] of the hand
        self.f0 = self.Lw + self.rf
        self.f1 = g.wrist_to_tip_mm - self.rf
        self.r_ua = c.upper_arm_radius_mm
        self.r_fa = c.forearm_radius_mm
        self.r_w = c.wrist_radius_mm
        self.R = c.base_radius_mm
        self.T = c.base_top_mm
        # the base column grown by a finger's radius (with a square rim, see the module doc)
        self.Rf = c.base_radius_mm + c.finger_radius_mm
        self.Tf = c.base_top_mm + c.finger_radius_mm
        self.table_z = c.table_z_mm
        self.margin = c.table_margin_mm
        self.floor = c.table_z_mm + c.table_margin_mm
        self.path_step = c.path_step_mm
        self.joint_names = tuple(j.name for j in profile.joints)
        self.limits = tuple((j.min_deg, j.max_deg) for j in profile.joints)
        self.grip_limits = (profile.grip.min_mm, profile.grip.max_mm)
        k = [j.steps_per_deg for j in profile.joints]
        kg = profile.grip.steps_per_inch / MM_PER_INCH
        # How far a joint read back from integer counters may lie from the angle that was
        # rounded to them (half a step on each motor, through the coupling of core/steps.py).
        self.quantum_deg = (
            0.5 / k[0],
            0.5 / k[1],
            0.5 / k[2] + 0.5 / k[1],
            0.25 / k[3] + 0.25 / k[4] + 0.5 / k[2],
            0.25 / k[3] + 0.25 / k[4],
        )
        self.quantum_mm = 1.0 / kg
        # Can some pose inside the ranges need a count beyond 16 bits? (never for the TeachMover,
        # so the per-pose counter check is skipped unless a profile makes it possible)
        corners = np.array(np.meshgrid(*[np.array(lim) for lim in self.limits])).reshape(5, -1).T
        grips = np.array(self.grip_limits)
        S = steps_float_batch(
            profile, np.repeat(corners, 2, axis=0), np.tile(grips, corners.shape[0])
        )
        self.may_overflow = bool(np.any(S < INT16_MIN) or np.any(S > INT16_MAX))

    def levers(self, h_max: float) -> tuple[float, float, float, float]:
        """Furthest any centre-line point lies from the shoulder, elbow, pitch and roll axes."""
        hand = self.L2 + h_max
        return (self.La + self.Lb + hand, self.Lb + hand, hand, h_max)


_MODELS: dict[int, _Model] = {}


def _model(profile: ArmProfile) -> _Model:
    # keyed by identity: hashing a whole profile on every pose check would cost more than the check
    m = _MODELS.get(id(profile))
    if m is None or m.profile is not profile:
        if len(_MODELS) > 16:
            _MODELS.clear()
        m = _MODELS[id(profile)] = _Model(profile)
    return m


# --- the chain at a pose, once for every consumer -------------------------------------------


def _chain(m: _Model, q2, q3, q4, q5, g, cos, sin) -> tuple:
    """Where the arm's parts are in its plane at a pose (r out from the trunk axis, z up).

    One description for all three consumers: the check of one pose (floats, ``cos`` and ``sin``
    from ``math``: several times faster than numpy for one pose), the check of many poses at
    once (arrays, from ``numpy``) and the capsules the views draw. Returns the elbow (er, ez),
    wrist (wr, wz) and knuckle (kr, kz) points, the fingers' centre line from (fr0, fz0) to
    (fr1, fz1) along the hand's axis, and the right finger's offset from that line: (o_r, o_z)
    in the plane and ``side`` across it (the left finger's offsets are the negatives). Angles
    in radians, grip in mm; the trunk does not matter (see the module doc).
    """
    a = q2 + q3
    er = m.La * cos(q2)
    ez = m.H + m.La * sin(q2)
    wr = er + m.Lb * cos(a)
    wz = ez + m.Lb * sin(a)
    a = a + q4
    c234, s234 = cos(a), sin(a)
    h = 0.5 * g + m.rf  # finger centre line to the hand's axis
    # The right finger is offset by +h along the tool's y axis: in the arm's plane that is
    # (h s5 s234, -h s5 c234), sideways -h c5.
    hs5 = h * sin(q5)
    return (
        er,
        ez,
        wr,
        wz,
        wr + m.Lw * c234,
        wz + m.Lw * s234,
        wr + m.f0 * c234,
        wz + m.f0 * s234,
        wr + m.f1 * c234,
        wz + m.f1 * s234,
        hs5 * s234,
        -hs5 * c234,
        -h * cos(q5),
    )


# --- scalar geometry (one pose: pure float math is several times faster than numpy) ----------


def _pt_rect(r: float, z: float, W: float, T: float) -> float:
    """Signed distance from (r, z) to the column section {|r| <= W, z <= T}."""
    dr = abs(r) - W
    dz = z - T
    if dr > 0.0:
        return math.hypot(dr, dz) if dz > 0.0 else dr
    return dz if dz > 0.0 else max(dr, dz)


def _pt_seg(px: float, pz: float, ar: float, az: float, dr: float, dz: float) -> float:
    """Distance from (px, pz) to the segment from (ar, az) along (dr, dz)."""
    t = ((px - ar) * dr + (pz - az) * dz) / (dr * dr + dz * dz)
    t = 0.0 if t < 0.0 else 1.0 if t > 1.0 else t
    return math.hypot(ar + t * dr - px, az + t * dz - pz)


def _seg_rect(r0: float, z0: float, r1: float, z1: float, W: float, T: float) -> float:
    """Smallest signed distance from the segment (r0, z0)-(r1, z1) to {|r| <= W, z <= T}.

    Inside, the signed distance is max(r - W, -r - W, z - T), piecewise linear along the
    segment, so its least value lies at an end or where two of the three pieces cross. Outside,
    the closest pair of a segment and a convex region always includes a vertex of one of them: a
    segment end, or one of the column's two top corners.
    """
    dr = r1 - r0
    dz = z1 - z0
    g = min(max(abs(r0) - W, z0 - T), max(abs(r1) - W, z1 - T))
    for num, den in ((-r0, dr), (W - T - r0 + z0, dr - dz), (T - W - r0 - z0, dr + dz)):
        if den != 0.0:
            t = num / den
            if 0.0 < t < 1.0:
                v = max(abs(r0 + t * dr) - W, z0 + t * dz - T)
                if v < g:
                    g = v
    if g < 0.0:
        return g
    return min(
        _pt_rect(r0, z0, W, T),
        _pt_rect(r1, z1, W, T),
        _pt_seg(W, T, r0, z0, dr, dz),
        _pt_seg(-W, T, r0, z0, dr, dz),
    )


def _seg_seg2(
    p1x: float,
    p1z: float,
    q1x: float,
    q1z: float,
    p2x: float,
    p2z: float,
    q2x: float,
    q2z: float,
) -> float:
    """Squared distance between two segments in the plane (closest points, Ericson 5.1.9)."""
    d1x, d1z = q1x - p1x, q1z - p1z
    d2x, d2z = q2x - p2x, q2z - p2z
    rx, rz = p1x - p2x, p1z - p2z
    a = d1x * d1x + d1z * d1z
    e = d2x * d2x + d2z * d2z
    f = d2x * rx + d2z * rz
    c = d1x * rx + d1z * rz
    b = d1x * d2x + d1z * d2z
    den = a * e - b * b
    s = 0.0
    if den > _PARALLEL * a * e:
        s = (b * f - c * e) / den
        s = 0.0 if s < 0.0 else 1.0 if s > 1.0 else s
    t = (b * s + f) / e
    if t < 0.0:
        t = 0.0
        s = -c / a
        s = 0.0 if s < 0.0 else 1.0 if s > 1.0 else s
    elif t > 1.0:
        t = 1.0
        s = (b - c) / a
        s = 0.0 if s < 0.0 else 1.0 if s > 1.0 else s
    dx = rx + d1x * s - d2x * t
    dz = rz + d1z * s - d2z * t
    return dx * dx + dz * dz


def _clearances(m: _Model, q2: float, q3: float, q4: float, q5: float, g: float) -> list[float]:
    """Clearance (mm, negative = depth of a collision) of each pair in PAIRS at one pose.

    Joint angles in radians, grip in mm.
    """
    er, ez, wr, wz, kr, kz, fr0, fz0, fr1, fz1, o_r, o_z, side = _chain(
        m, q2, q3, q4, q5, g, math.cos, math.sin
    )
    H = m.H
    y2 = side * side
    lr0, lz0, lr1, lz1 = fr0 - o_r, fz0 - o_z, fr1 - o_r, fz1 - o_z
    rr0, rz0, rr1, rz1 = fr0 + o_r, fz0 + o_z, fr1 + o_r, fz1 + o_z
    floor = m.floor
    rf = m.rf
    low_f = min(fz0, fz1)
    if y2 < m.Rf * m.Rf:
        Wf = math.sqrt(m.Rf * m.Rf - y2)
        base_l = _seg_rect(lr0, lz0, lr1, lz1, Wf, m.Tf)
        base_r = _seg_rect(rr0, rz0, rr1, rz1, Wf, m.Tf)
    else:  # the fingers' planes pass beside the (grown) column
        base_l = base_r = math.sqrt(y2) - m.Rf
    return [
        min(H, ez) - m.r_ua - floor,
        min(ez, wz) - m.r_fa - floor,
        min(wz, kz) - m.r_w - floor,
        low_f - o_z - rf - floor,
        low_f + o_z - rf - floor,
        _seg_rect(er, ez, wr, wz, m.R, m.T) - m.r_fa,
        _seg_rect(wr, wz, kr, kz, m.R, m.T) - m.r_w,
        base_l,
        base_r,
        math.sqrt(_seg_seg2(wr, wz, kr, kz, 0.0, H, er, ez)) - m.r_w - m.r_ua,
        math.sqrt(_seg_seg2(lr0, lz0, lr1, lz1, 0.0, H, er, ez) + y2) - rf - m.r_ua,
        math.sqrt(_seg_seg2(rr0, rz0, rr1, rz1, 0.0, H, er, ez) + y2) - rf - m.r_ua,
        math.sqrt(_seg_seg2(lr0, lz0, lr1, lz1, er, ez, wr, wz) + y2) - rf - m.r_fa,
        math.sqrt(_seg_seg2(rr0, rz0, rr1, rz1, er, ez, wr, wz) + y2) - rf - m.r_fa,
    ]


# --- the same geometry, vectorised over many poses -----------------------------------------------


def _seg_rect_np(r0, z0, r1, z1, W, T) -> np.ndarray:
    """``_seg_rect`` for arrays (broadcasting)."""
    dr = r1 - r0
    dz = z1 - z0
    g = np.minimum(np.maximum(np.abs(r0) - W, z0 - T), np.maximum(np.abs(r1) - W, z1 - T))
    with np.errstate(divide="ignore", invalid="ignore"):
        for num, den in ((-r0, dr), (W - T - r0 + z0, dr - dz), (T - W - r0 - z0, dr + dz)):
            # a parallel pair gives inf or nan: clipped to an end, or dropped by fmin
            t = np.clip(num / den, 0.0, 1.0)
            g = np.fmin(g, np.maximum(np.abs(r0 + t * dr) - W, z0 + t * dz - T))

    def pt_rect(r, z):
        er = np.abs(r) - W
        ez = z - T
        return np.hypot(np.maximum(er, 0.0), np.maximum(ez, 0.0)) + np.minimum(
            np.maximum(er, ez), 0.0
        )

    inv = 1.0 / (dr * dr + dz * dz)

    def corner(px):
        t = np.clip(((px - r0) * dr + (T - z0) * dz) * inv, 0.0, 1.0)
        return np.hypot(r0 + t * dr - px, z0 + t * dz - T)

    apart = np.minimum(
        np.minimum(pt_rect(r0, z0), pt_rect(r1, z1)), np.minimum(corner(W), corner(-W))
    )
    return np.where(g < 0.0, g, apart)


def _seg_seg2_np(p1x, p1z, q1x, q1z, p2x, p2z, q2x, q2z) -> np.ndarray:
    """``_seg_seg2`` for arrays (broadcasting)."""
    d1x, d1z = q1x - p1x, q1z - p1z
    d2x, d2z = q2x - p2x, q2z - p2z
    rx, rz = p1x - p2x, p1z - p2z
    a = d1x * d1x + d1z * d1z
    e = d2x * d2x + d2z * d2z
    f = d2x * rx + d2z * rz
    c = d1x * rx + d1z * rz
    b = d1x * d2x + d1z * d2z
    den = a * e - b * b
    ok = den > _PARALLEL * a * e
    s = np.where(ok, np.clip((b * f - c * e) / np.where(ok, den, 1.0), 0.0, 1.0), 0.0)
    t = (b * s + f) / e
    tc = np.clip(t, 0.0, 1.0)
    s = np.where(t == tc, s, np.clip((tc * b - c) / a, 0.0, 1.0))
    dx = rx + d1x * s - d2x * tc
    dz = rz + d1z * s - d2z * tc
    return dx * dx + dz * dz


def _clearances_np(m: _Model, q2, q3, q4, q5, g) -> np.ndarray:
    """(len(PAIRS), N) clearances for N poses (radians, grip mm): ``_clearances`` vectorised."""
    er, ez, wr, wz, kr, kz, fr0, fz0, fr1, fz1, o_r, o_z, side = _chain(
        m, q2, q3, q4, q5, g, np.cos, np.sin
    )
    H = m.H
    y2 = side * side
    n = q2.shape[0]
    D = np.empty((N_PAIRS, n))
    floor = m.floor
    rf = m.rf
    low_f = np.minimum(fz0, fz1)
    D[0] = np.minimum(ez, H) - (m.r_ua + floor)
    D[1] = np.minimum(ez, wz) - (m.r_fa + floor)
    D[2] = np.minimum(wz, kz) - (m.r_w + floor)
    D[3] = low_f - o_z - (rf + floor)
    D[4] = low_f + o_z - (rf + floor)

    # the column: forearm, wrist, left finger, right finger in one stacked call
    Wf2 = m.Rf * m.Rf - y2
    Wf = np.sqrt(np.maximum(Wf2, 0.0))
    zero = np.zeros(n)
    R0 = np.stack((er, wr, fr0 - o_r, fr0 + o_r))
    Z0 = np.stack((ez, wz, fz0 - o_z, fz0 + o_z))
    R1 = np.stack((wr, kr, fr1 - o_r, fr1 + o_r))
    Z1 = np.stack((wz, kz, fz1 - o_z, fz1 + o_z))
    W = np.stack((zero + m.R, zero + m.R, Wf, Wf))
    T = np.array([m.T, m.T, m.Tf, m.Tf])[:, None]
    base = _seg_rect_np(R0, Z0, R1, Z1, W, T)
    base[0] -= m.r_fa
    base[1] -= m.r_w
    beside = Wf2 <= 0.0
    if beside.any():
        base[2:, beside] = np.sqrt(y2[beside]) - m.Rf
    D[5:9] = base

    # self: wrist-upper arm, fingers-upper arm, fingers-forearm in one stacked call
    hz = zero + H
    P1x = np.stack((wr, fr0 - o_r, fr0 + o_r, fr0 - o_r, fr0 + o_r))
    P1z = np.stack((wz, fz0 - o_z, fz0 + o_z, fz0 - o_z, fz0 + o_z))
    Q1x = np.stack((kr, fr1 - o_r, fr1 + o_r, fr1 - o_r, fr1 + o_r))
    Q1z = np.stack((kz, fz1 - o_z, fz1 + o_z, fz1 - o_z, fz1 + o_z))
    P2x = np.stack((zero, zero, zero, er, er))
    P2z = np.stack((hz, hz, hz, ez, ez))
    Q2x = np.stack((er, er, er, wr, wr))
    Q2z = np.stack((ez, ez, ez, wz, wz))
    d2 = _seg_seg2_np(P1x, P1z, Q1x, Q1z, P2x, P2z, Q2x, Q2z)
    d2[1:] += y2
    radii = np.array([m.r_w + m.r_ua, rf + m.r_ua, rf + m.r_ua, rf + m.r_fa, rf + m.r_fa])
    D[9:] = np.sqrt(d2) - radii[:, None]
    return D


def clearances_batch(profile: ArmProfile, Q_deg: np.ndarray, grip_mm: np.ndarray) -> np.ndarray:
    """(len(PAIRS), N) clearance in mm of every tested pair for N poses (degrees, mm).

    Negative values are collision depths. Joint ranges are not checked here.
    """
    Q = np.radians(np.asarray(Q_deg, float))
    return _clearances_np(_model(profile), Q[:, 1], Q[:, 2], Q[:, 3], Q[:, 4], np.asarray(grip_mm))


def clearances(profile: ArmProfile, q_deg: Sequence[float], grip_mm: float) -> dict[tuple, float]:
    """Clearance in mm of every tested (part, obstacle) pair at one pose (negative = depth)."""
    m = _model(profile)
    _, q2, q3, q4, q5 = (math.radians(float(v)) for v in q_deg)
    return dict(zip(PAIRS, _clearances(m, q2, q3, q4, q5, float(grip_mm)), strict=True))


# --- drawing help ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Capsule:
    """One part of the model in world coordinates (mm): the segment p0-p1 grown by radius."""

    name: str
    p0: tuple[float, float, float]
    p1: tuple[float, float, float]
    radius: float


def collision_capsules(
    profile: ArmProfile, q_deg: Sequence[float], grip_mm: float
) -> list[Capsule]:
    """The arm's capsules at a pose (degrees, mm), in the base frame: for views that draw the
    model the checks use. The base column is ``profile.collision.base_radius_mm`` around the
    z axis up to ``base_top_mm``; the table is z = ``table_z_mm``."""
    m = _model(profile)
    q1, q2, q3, q4, q5 = (math.radians(float(v)) for v in q_deg)
    c1, s1 = math.cos(q1), math.sin(q1)
    er, ez, wr, wz, kr, kz, fr0, fz0, fr1, fz1, o_r, o_z, side = _chain(
        m, q2, q3, q4, q5, float(grip_mm), math.cos, math.sin
    )

    def world(r: float, z: float, y: float = 0.0) -> tuple[float, float, float]:
        return (r * c1 - y * s1, r * s1 + y * c1, z)

    def finger(r: float, z: float, sign: float) -> tuple[float, float, float]:
        return world(r + sign * o_r, z + sign * o_z, sign * side)

    return [
        Capsule(UPPER_ARM, world(0.0, m.H), world(er, ez), m.r_ua),
        Capsule(FOREARM, world(er, ez), world(wr, wz), m.r_fa),
        Capsule(WRIST, world(wr, wz), world(kr, kz), m.r_w),
        Capsule(LEFT_FINGER, finger(fr0, fz0, -1.0), finger(fr1, fz1, -1.0), m.rf),
        Capsule(RIGHT_FINGER, finger(fr0, fz0, 1.0), finger(fr1, fz1, 1.0), m.rf),
    ]


# --- messages ----------------------------------------------------------------------------------


def _mm(value: float) -> str:
    return f"{value:.1f}" if abs(value) < 9.95 else f"{value:.0f}"


def _where(fraction: float | None) -> str:
    if fraction is None:
        return ""
    if fraction <= 0.0:
        return " at the start of the move"
    if fraction >= 1.0:
        return " at the end of the move"
    return f" {min(99, max(1, round(fraction * 100)))}% of the way through the move"


# the other finger's pair, to say "the fingers" when both are equally involved (roll 0)
_TWIN = {3: 4, 4: 3, 7: 8, 8: 7, 10: 11, 11: 10, 12: 13, 13: 12}


def _who(i: int, D: Sequence[float]) -> str:
    """The part of pair i as a student would name it, given all clearances D at that pose."""
    j = _TWIN.get(i)
    if j is not None and abs(D[i] - D[j]) < 0.05:
        return "fingers"
    return PAIRS[i][0]


def _collision_text(m: _Model, pair: tuple[str, str], clearance: float, who: str = "") -> str:
    part, other = pair
    part = who or part
    depth = -clearance
    if other == TABLE:
        lowest = m.floor + clearance  # the part's lowest surface
        if lowest < m.table_z:
            return f"the {part} would go {_mm(m.table_z - lowest)} mm below the table"
        return (
            f"the {part} would come within {_mm(lowest - m.table_z)} mm of the table "
            f"(keep it {m.margin:g} mm clear)"
        )
    if other == BASE:
        return f"the {part} would enter the base column ({_mm(depth)} mm deep)"
    return f"the {part} would hit the {other} ({_mm(depth)} mm deep)"


# --- limits ------------------------------------------------------------------------------------


def _limit_violation(
    m: _Model, q_deg: Sequence[float], grip: float, tol_q: Sequence[float], tol_g: float
) -> tuple[str, float, float, float, str] | None:
    """The first joint (or the grip) outside its range, as (name, value, low, high, unit)."""
    if len(q_deg) != len(m.limits):
        raise ValueError(f"expected {len(m.limits)} joint angles, got {len(q_deg)}")
    for name, v, (lo, hi), tol in zip(m.joint_names, q_deg, m.limits, tol_q, strict=True):
        if not lo - tol <= v <= hi + tol:  # written so that nan fails too
            return (name, float(v), lo, hi, "deg")
    lo, hi = m.grip_limits
    if not lo - tol_g <= grip <= hi + tol_g:
        return ("grip", float(grip), lo, hi, "mm")
    return None


def _limit_result(
    violation: tuple[str, float, float, float, str],
    prefix: str,
    q: Sequence[float],
    grip: float,
    fraction: float | None,
) -> SafetyResult:
    name, value, lo, hi, unit = violation
    text = f"{name} would be {value:.2f} {unit}, outside its range {lo:g}..{hi:g} {unit}"
    return SafetyResult(
        "limit",
        prefix + text,
        parts=(name,),
        fraction=fraction,
        q_deg=tuple(float(v) for v in q),
        grip_mm=float(grip),
        limit=violation,
        reason="joint_limit",
    )


def _counter_result(
    m: _Model, q_deg: Sequence[float], grip: float, prefix: str
) -> SafetyResult | None:
    """A "limit" result if a motor count at this pose would not fit in 16 bits."""
    if not m.may_overflow:
        return None
    S = steps_float_batch(m.profile, np.asarray(q_deg, float)[None, :], np.array([grip]))[0]
    for name, value in zip(MOTOR_NAMES, S, strict=True):
        count = round(float(value))
        if not INT16_MIN <= count <= INT16_MAX:
            return SafetyResult(
                "limit",
                f"{prefix}the {name} motor would need {count} half-steps; "
                f"a counter holds {INT16_MIN}..{INT16_MAX}",
                parts=(f"{name} motor",),
                q_deg=tuple(float(v) for v in q_deg),
                grip_mm=float(grip),
                limit=(f"{name} motor", float(count), INT16_MIN, INT16_MAX, "half-steps"),
                reason="step_range",
            )
    return None


# --- poses -------------------------------------------------------------------------------------


def _pose_result(m: _Model, q_deg: Sequence[float], grip: float, q_rad: Sequence[float]):
    violation = _limit_violation(m, q_deg, grip, (LIMIT_TOL_DEG,) * 5, GRIP_TOL_MM)
    if violation is not None:
        return _limit_result(violation, "", q_deg, grip, None)
    counter = _counter_result(m, q_deg, grip, "")
    if counter is not None:
        return counter
    D = _clearances(m, q_rad[1], q_rad[2], q_rad[3], q_rad[4], grip)
    i = min(range(N_PAIRS), key=D.__getitem__)
    q = tuple(float(v) for v in q_deg)
    if D[i] < 0.0:
        return SafetyResult(
            "collision",
            _collision_text(m, PAIRS[i], D[i], _who(i, D)),
            parts=PAIRS[i],
            q_deg=q,
            grip_mm=grip,
            depth_mm=-D[i],
            clearance_mm=D[i],
            closest=PAIRS[i],
            reason="collision",
        )
    return SafetyResult(
        "ok",
        f"safe: {_mm(D[i])} mm between the {_who(i, D)} and the {PAIRS[i][1]}",
        q_deg=q,
        grip_mm=grip,
        clearance_mm=D[i],
        closest=PAIRS[i],
    )


def check_pose(profile: ArmProfile, q_deg: Sequence[float], grip_mm: float) -> SafetyResult:
    """Is the pose (joints in degrees, grip opening in mm) inside the ranges and collision-free?"""
    grip = float(grip_mm)
    return _pose_result(_model(profile), q_deg, grip, [math.radians(v) for v in q_deg])


def check_pose_rad(profile: ArmProfile, q_rad: Sequence[float], grip_mm: float) -> SafetyResult:
    """``check_pose`` with the joints in radians (as ``TeachMover`` uses them)."""
    grip = float(grip_mm)
    return _pose_result(_model(profile), [math.degrees(v) for v in q_rad], grip, q_rad)


# --- moves -------------------------------------------------------------------------------------


def _sample_count(m: _Model, q0: np.ndarray, q1: np.ndarray, g0: float, g1: float) -> int:
    """Samples (ends included) so that no centre-line point moves more than path_step between.

    A point's speed is at most the sum over joints of |joint rate| x its distance from that
    joint's axis; the trunk is left out because no distance depends on it.
    """
    dq = np.radians(np.abs(np.asarray(q1, float) - np.asarray(q0, float)))
    h_max = 0.5 * max(g0, g1) + m.rf
    lever = m.levers(h_max)
    travel = float(dq[1] * lever[0] + dq[2] * lever[1] + dq[3] * lever[2] + dq[4] * lever[3])
    travel += 0.5 * abs(g1 - g0)
    if not math.isfinite(travel):
        raise ValueError("a move needs finite joint values")
    return max(1, math.ceil(travel / m.path_step)) + 1


def _sweep(m: _Model, S0: np.ndarray, S1: np.ndarray, n: int, from_actual: bool) -> SafetyResult:
    """Collision check of the straight step-space move S0 -> S1 at n samples (ends included)."""
    profile = m.profile
    dS = S1 - S0
    floor: np.ndarray | None = None
    d0 = np.zeros(N_PAIRS)
    best = (math.inf, 0, 0, None)  # smallest clearance seen: value, pair, sample, all pairs
    for start in range(0, n, CHUNK):
        idx = np.arange(start, min(n, start + CHUNK))
        t = idx / (n - 1) if n > 1 else np.zeros(1)
        Q, G = joints_from_steps_batch(profile, S0 + t[:, None] * dS)
        Qr = np.radians(Q)
        D = _clearances_np(m, Qr[:, 1], Qr[:, 2], Qr[:, 3], Qr[:, 4], G)
        if floor is None:
            # From where the arm actually stands, a collision it is already in (a finger inside
            # the table margin after pendant jogging) may lessen but not deepen: otherwise the
            # app could never move it out. Anything else must stay clear.
            d0 = D[:, 0]
            floor = np.where(from_actual & (d0 < 0.0), d0 - 1e-6, 0.0)
        bad = D < floor[:, None]
        hit = bad.any(axis=0)
        if hit.any():
            j = int(np.argmax(hit))
            return _collision_along(m, S0, dS, n, idx[j], D[:, j:], bad[:, j:], floor, d0)
        k = np.unravel_index(int(np.argmin(D)), D.shape)
        if D[k] < best[0]:
            best = (float(D[k]), int(k[0]), int(idx[k[1]]), D[:, k[1]])
    value, pair, sample, at = best
    q, g = _pose_at(profile, S0, dS, sample / (n - 1) if n > 1 else 0.0)
    if floor is not None and (floor < 0).any():
        i = int(np.argmin(floor))
        message = f"safe: {_already(i, floor, d0)}, and this move does not take it deeper"
    else:
        message = (
            f"safe: {_mm(value)} mm between the {_who(pair, at)} and the {PAIRS[pair][1]} "
            "at the closest"
        )
    return SafetyResult(
        "ok",
        message,
        q_deg=q,
        grip_mm=g,
        clearance_mm=value,
        closest=PAIRS[pair],
        samples=n,
    )


def _already(i: int, floor: np.ndarray, d0: np.ndarray) -> str:
    """How far pair i already is into its obstacle where the arm stands ("the fingers start...")."""
    zone = {TABLE: "table margin", BASE: "base column"}.get(PAIRS[i][1], PAIRS[i][1])
    return f"the {_who(i, d0)} start{'s' * (_who(i, d0) != 'fingers')} " + (
        f"{_mm(-(float(floor[i]) + 1e-6))} mm into the {zone}"
    )


def _pose_at(profile: ArmProfile, S0, dS, t: float) -> tuple[tuple[float, ...], float]:
    Q, G = joints_from_steps_batch(profile, (S0 + t * dS)[None, :])
    return tuple(float(v) for v in Q[0]), float(G[0])


def _collision_along(m, S0, dS, n, first, D, bad, floor, d0) -> SafetyResult:
    """Describe the first collision of a sweep; D and bad start at its first colliding sample."""
    over = np.where(bad, floor[:, None] - D, -np.inf)  # how far past its allowed floor
    pair = int(np.argmax(over[:, 0]))
    run = bad[pair]
    end = int(np.argmin(run)) if not run.all() else run.size  # the colliding run of that pair
    j_deep = int(np.argmin(D[pair, :end]))
    deepest = float(D[pair, j_deep])
    t_hit = first / (n - 1) if n > 1 else 0.0
    if first > 0:
        # contact began between the previous sample (clear) and this one: bisect for it
        lo, hi = (first - 1) / (n - 1), t_hit
        for _ in range(_BISECT):
            mid = 0.5 * (lo + hi)
            q, g = _pose_at(m.profile, S0, dS, mid)
            qr = [math.radians(v) for v in q]
            Dm = _clearances(m, qr[1], qr[2], qr[3], qr[4], g)
            if any(d < f for d, f in zip(Dm, floor, strict=True)):
                hi = mid
            else:
                lo = mid
        t_hit = hi
    q, g = _pose_at(m.profile, S0, dS, t_hit)
    text = _collision_text(m, PAIRS[pair], deepest, _who(pair, D[:, j_deep])) + _where(t_hit)
    if floor[pair] < 0:
        text += f"; {_already(pair, floor, d0)}, and a move from there may only lessen that"
    return SafetyResult(
        "collision",
        text,
        parts=PAIRS[pair],
        fraction=t_hit,
        q_deg=q,
        grip_mm=g,
        depth_mm=-deepest,
        clearance_mm=deepest,
        closest=PAIRS[pair],
        samples=n,
        reason="collision",
    )


def check_segment(
    profile: ArmProfile,
    q0_deg: Sequence[float],
    grip0_mm: float,
    q1_deg: Sequence[float],
    grip1_mm: float,
    *,
    from_actual: bool = False,
) -> SafetyResult:
    """Check the move between two poses (degrees, mm) as the arm makes it: both ends inside the
    ranges, and no collision anywhere along the straight line in motor-step space.

    ``from_actual``: the start is where the arm already stands, so it is not held to the ranges,
    and a collision it is already in may lessen along the move but not deepen.
    """
    m = _model(profile)
    g0, g1 = float(grip0_mm), float(grip1_mm)
    tol = (LIMIT_TOL_DEG,) * 5
    if not from_actual:
        v = _limit_violation(m, q0_deg, g0, tol, GRIP_TOL_MM)
        if v is not None:
            return _limit_result(v, "the start is out of range: ", q0_deg, g0, 0.0)
    v = _limit_violation(m, q1_deg, g1, tol, GRIP_TOL_MM)
    if v is not None:
        return _limit_result(v, "the target is out of range: ", q1_deg, g1, 1.0)
    for q, g, where in ((q0_deg, g0, "the start"), (q1_deg, g1, "the target")):
        if where == "the start" and from_actual:
            continue
        counter = _counter_result(m, q, g, f"{where}: ")
        if counter is not None:
            return counter
    S = steps_float_batch(profile, np.array([q0_deg, q1_deg], float), np.array([g0, g1]))
    n = _sample_count(m, np.asarray(q0_deg, float), np.asarray(q1_deg, float), g0, g1)
    return _sweep(m, S[0], S[1], n, from_actual)


def check_steps(
    profile: ArmProfile,
    start_steps: Sequence[int],
    end_steps: Sequence[int],
    *,
    from_actual: bool = True,
) -> SafetyResult:
    """``check_move`` as a result: the move between two sets of motor counters (as @READ gives
    them). By default the start is where the arm actually stands (see ``check_segment``);
    ``from_actual=False`` holds the start to every rule too (a move between two planned steps).
    """
    if len(start_steps) != MOTORS or len(end_steps) != MOTORS:
        raise ValueError("expected six motor counts for the start and for the target")
    m = _model(profile)
    for name, value in zip(MOTOR_NAMES, end_steps, strict=True):
        if not INT16_MIN <= int(value) <= INT16_MAX:
            return SafetyResult(
                "limit",
                f"the target: the {name} motor would need {int(value)} half-steps; "
                f"a counter holds {INT16_MIN}..{INT16_MAX}",
                parts=(f"{name} motor",),
                fraction=1.0,
                limit=(f"{name} motor", float(value), INT16_MIN, INT16_MAX, "half-steps"),
                reason="step_range",
            )
    S = np.array([start_steps, end_steps], float)
    Q, G = joints_from_steps_batch(profile, S)
    # a target rounded to whole half-steps may read back a hair past a limit it was set on
    ends = ((1, "the target"),) if from_actual else ((0, "the start"), (1, "the target"))
    for i, where in ends:
        v = _limit_violation(m, Q[i], float(G[i]), m.quantum_deg, m.quantum_mm + GRIP_TOL_MM)
        if v is not None:
            return _limit_result(v, f"{where} is out of range: ", Q[i], G[i], float(i))
    n = _sample_count(m, Q[0], Q[1], float(G[0]), float(G[1]))
    return _sweep(m, S[0], S[1], n, from_actual)


def check_move(
    profile: ArmProfile,
    start_steps: Sequence[int],
    end_steps: Sequence[int],
    *,
    from_actual: bool = True,
) -> None:
    """Raise ``CollisionError`` / ``JointLimitError`` / ``StepRangeError`` (with the reason, and
    the ``SafetyResult`` as ``.result``) if moving the arm from its actual counters
    ``start_steps`` to ``end_steps`` is unsafe; return None if it is safe.

    This is what the protocol layer calls before any move reaches the wire. From where the arm
    actually stands, a collision it is already in may lessen but not deepen (so it can always
    be moved out); pass ``from_actual=False`` for a move between two planned steps.
    """
    check_steps(profile, start_steps, end_steps, from_actual=from_actual).raise_if_unsafe()


# --- programs ----------------------------------------------------------------------------------


def check_program(
    profile: ArmProfile,
    waypoints: Iterable[Any],
    start_q_deg: Sequence[float] = (0.0, 0.0, 0.0, 0.0, 0.0),
    start_grip_mm: float = 0.0,
) -> ProgramReport:
    """Check every waypoint (``.q_deg``, ``.grip_mm``, optional ``.speed`` and ``.name``) and
    every move between them, starting with the move from ``start_q_deg`` (home by default).

    A line move is checked as the arm makes it: a waypoint's optional ``.via`` holds the ends
    of its line's pieces before the waypoint itself ((joints deg, grip mm) each), and every
    piece is swept as the joint move it is; ``.seconds`` then gives its time. ``.refused`` is a
    ``SafetyResult`` for a line the arm cannot make at all (out of reach, a singularity)."""
    ways = list(waypoints)
    start = tuple(float(v) for v in start_q_deg)
    start_label = "home" if all(v == 0.0 for v in start) else "start"
    results: list[SafetyResult] = []
    segments: list[SafetyResult] = []
    labels: list[str] = []
    seconds: list[float] = []
    prev_q, prev_g, prev_ok = start, float(start_grip_mm), True
    prev_pose = SafetyResult("ok", "the start")
    prev_label = start_label
    for i, w in enumerate(ways):
        q = tuple(float(v) for v in w.q_deg)
        g = float(w.grip_mm)
        name = getattr(w, "name", None) or getattr(w, "label", None)
        label = f"{i + 1} ({name})" if name else str(i + 1)
        labels.append(label)
        pose = check_pose(profile, q, g)
        results.append(pose)
        if not prev_ok:
            seg = SafetyResult(
                "limit",
                f"not checked: it starts at {prev_label}, which is out of range",
                parts=prev_pose.parts,
                fraction=0.0,
                limit=prev_pose.limit,
                reason=prev_pose.reason,
            )
        elif pose.kind == "limit":
            seg = SafetyResult(
                "limit",
                f"not checked: it ends at waypoint {label.split(' ')[0]}, which is out of range",
                parts=pose.parts,
                fraction=1.0,
                limit=pose.limit,
                reason=pose.reason,
            )
        elif getattr(w, "refused", None) is not None:
            seg = w.refused
        else:
            via = list(getattr(w, "via", ()))
            seg = check_pieces(profile, [(prev_q, prev_g), *via, (q, g)])
        segments.append(seg)
        if getattr(w, "seconds", None) is not None:
            seconds.append(float(w.seconds))
        else:
            speed = getattr(w, "speed", None)
            speed = profile.speed.default if speed is None else int(speed)
            seconds.append(_move_seconds(profile, prev_q, prev_g, q, g, speed))
        prev_q, prev_g, prev_ok, prev_pose = q, g, pose.kind != "limit", pose
        prev_label = f"waypoint {label.split(' ')[0]}"
    return ProgramReport(results, segments, labels, start_label, seconds)


def check_pieces(
    profile: ArmProfile, points: Sequence[tuple[Sequence[float], float]]
) -> SafetyResult:
    """Check the joint moves between consecutive ``points`` ((joints deg, grip mm) each): the
    pieces of a line move. The verdict is the first unsafe piece's (its ``fraction`` along
    the whole line, its message saying which piece), or the closest approach of all."""
    n = len(points) - 1
    if n == 1:
        (q0, g0), (q1, g1) = points
        return check_segment(profile, q0, g0, q1, g1)
    best: SafetyResult | None = None
    samples = 0
    for k in range(n):
        (q0, g0), (q1, g1) = points[k], points[k + 1]
        r = check_segment(profile, q0, g0, q1, g1)
        samples += r.samples
        frac = (k + (r.fraction if r.fraction is not None else 0.0)) / n
        if not r:
            return replace(
                r, message=f"piece {k + 1} of {n} of the line: {r.message}", fraction=frac
            )
        if best is None or (r.clearance_mm or 0.0) < (best.clearance_mm or 0.0):
            best = replace(r, fraction=frac)
    assert best is not None
    text = best.message.removeprefix("safe: ")
    return replace(best, message=f"safe: {text} (a line in {n} pieces)", samples=samples)


def _move_seconds(profile: ArmProfile, q0, g0: float, q1, g1: float, speed: int) -> float:
    S = steps_float_batch(profile, np.array([q0, q1], float), np.array([g0, g1]))
    travel = np.abs(np.round(S[1]) - np.round(S[0])).max()
    return profile.speed.move_seconds(int(travel), speed)
