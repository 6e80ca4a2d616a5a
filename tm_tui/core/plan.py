"""What a program does on the arm: motor targets, relative moves, their durations, a timeline.

Each waypoint's absolute half-step target is rounded once (``steps_from_joints``); a move is
``target - previous target`` of integers, so the counters after a run are exactly the last
waypoint's target, however long the program. The encoding of these numbers as serial lines
lives in ``tm_tui.protocol`` (``tmc.py``); the numbers are decided here.

All six motors of one @STEP start and finish together, so a move is a straight line in motor
steps (and so in joint angles, a linear map of them), taking as long as its longest travel
needs at its speed. ``Timeline`` samples that motion for the animation and for progress.

A line move (``core/line_move.py``) is several such moves, one per piece: every function here
works on the executed steps (``executed_steps``), so the @STEP lines, the stored steps, the run
time and the animation all hold the pieces.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from tm_tui.core.arm import ArmProfile
from tm_tui.core.errors import JointLimitError, StepRangeError
from tm_tui.core.line_move import executed_steps
from tm_tui.core.program import Program, ProgramEditError, check_fits_memory
from tm_tui.core.steps import joints_from_steps_batch, relative_steps, steps_from_joints

ZERO_STEPS = (0, 0, 0, 0, 0, 0)


@dataclass(frozen=True)
class Move:
    """The move to one waypoint, or one piece of a line move to it."""

    number: int  # the waypoint's number, 1 = home
    speed: int
    target: tuple[int, ...]  # absolute half-steps after the move
    relative: tuple[int, ...]  # the @STEP arguments
    seconds: float  # how long the arm takes (the profile's speed model)
    piece: int = 1  # of a line move: which piece (1..pieces)
    pieces: int = 1

    @property
    def longest(self) -> int:
        return max(abs(v) for v in self.relative)


def waypoint_targets(profile: ArmProfile, program: Program) -> list[tuple[int, ...]]:
    """Absolute half-step targets of every waypoint (the @QWRITE positions).

    Raises ProgramEditError naming the waypoint when one is out of range or not encodable.
    """
    out = []
    for number, wp in enumerate(program.waypoints, start=1):
        try:
            out.append(steps_from_joints(profile, wp.q_deg, wp.grip_mm))
        except (JointLimitError, StepRangeError) as exc:
            raise ProgramEditError(f"waypoint {number}: {exc}") from None
    return out


def plan_moves(
    profile: ArmProfile, program: Program, start_steps: Sequence[int] = ZERO_STEPS
) -> list[Move]:
    """One move per waypoint, from ``start_steps`` (the counters now; zero = at home).

    The first move goes to waypoint 1, home: from anywhere, an online run starts at home.
    """
    moves = []
    current = tuple(int(v) for v in start_steps)
    targets = _step_targets(profile, program)  # first: names a waypoint out of range
    for step, target in zip(executed_steps(profile, program), targets, strict=True):
        rel = relative_steps(target, current)
        secs = profile.speed.move_seconds(max(abs(v) for v in rel), step.speed)
        moves.append(Move(step.number, step.speed, target, rel, secs, step.piece, step.pieces))
        current = target
    return moves


def _step_targets(profile: ArmProfile, program: Program) -> list[tuple[int, ...]]:
    """Absolute half-step targets of every executed step (a line's pieces included)."""
    waypoint_targets(profile, program)  # a waypoint out of range is named as the waypoint
    out = []
    for step in executed_steps(profile, program):
        try:
            out.append(steps_from_joints(profile, step.q_deg, step.grip_mm))
        except (JointLimitError, StepRangeError) as exc:
            raise ProgramEditError(f"{step.label}: {exc}") from None
    return out


@dataclass(frozen=True)
class DownloadStep:
    """One step of a program in the arm's memory (one @QWRITE)."""

    step: int  # from 1
    speed: int
    positions: tuple[int, ...]  # absolute half-steps


def plan_download(profile: ArmProfile, program: Program) -> list[DownloadStep]:
    """The @QWRITE steps of a program; ProgramTooLongError when memory cannot hold it."""
    check_fits_memory(profile, program)
    return [
        DownloadStep(i + 1, step.speed, target)
        for i, (target, step) in enumerate(
            zip(_step_targets(profile, program), executed_steps(profile, program), strict=True)
        )
    ]


def run_seconds(moves: Sequence[Move]) -> float:
    return sum(m.seconds for m in moves)


def program_seconds(profile: ArmProfile, program: Program, start: int = 0) -> float | None:
    """THE run-time estimate of a program, shown wherever a run time is (the Waypoints title,
    the run dialog, the animation, ``tm-tui check``): the profile's speed model over every
    move, the move to home first, from the arrival at waypoint ``start + 1`` (0-based
    ``start``; 0: the whole run from home). None when a waypoint cannot be reached (the
    program cannot run; the safety check says which one)."""
    try:
        moves = plan_moves(profile, program)
    except ProgramEditError:
        return None
    return run_seconds(moves[start + 1 :] if start else moves)


def format_seconds(seconds: float) -> str:
    """A duration as every screen and the CLI show it: one rounding (a tenth of a second), so
    the same run never reads 6.5 s in one place and 7 s in another."""
    return f"{seconds:.1f} s"


@dataclass(frozen=True)
class Frame:
    """Where the arm is at one instant of a run."""

    t: float
    q_deg: tuple[float, ...]
    grip_mm: float
    index: int  # 0-based index of the waypoint being moved to
    fraction: float  # of that move done, 0..1

    @property
    def number(self) -> int:
        return self.index + 1


class Timeline:
    """The motion of a run through time, exactly as the arm's motors make it.

    ``at(t)`` (one frame) and ``sample(ts)`` (vectorised) interpolate in motor steps between
    the rounded targets, so the animation shows the half-step positions the arm will reach.
    ``min_move_s`` gives zero-length moves (two equal waypoints) a visible beat.
    """

    def __init__(
        self,
        profile: ArmProfile,
        program: Program,
        start_steps: Sequence[int] = ZERO_STEPS,
        *,
        min_move_s: float = 0.0,
    ):
        self.profile = profile
        self.moves = plan_moves(profile, program, start_steps)
        self._points = np.array([start_steps, *(m.target for m in self.moves)], float)
        # a line's pieces share their waypoint: a frame's index is the waypoint's
        self._waypoint_of = np.array([m.number - 1 for m in self.moves], int)
        self._arrivals = [i for i, m in enumerate(self.moves) if m.piece == m.pieces]
        durations = [max(m.seconds, min_move_s if m.pieces == 1 else 0.0) for m in self.moves]
        self._ends = np.cumsum(durations)
        self.duration = float(self._ends[-1]) if len(durations) else 0.0
        self._arm_seconds = np.array([m.seconds for m in self.moves], float)
        self._arm_ends = np.cumsum(self._arm_seconds)

    def arm_seconds_at(self, t: float) -> float:
        """How far the arm's own clock is at animation time ``t``: the visible beat of a
        zero-length move (``min_move_s``) takes no time on the arm, so a run shown as taking
        6.5 s in the title also reads 6.5 s at the end of its animation."""
        if not len(self.moves):
            return 0.0
        idx, frac = self._locate(np.array([t]))
        i = int(idx[0])
        before = float(self._arm_ends[i - 1]) if i > 0 else 0.0
        return before + float(frac[0]) * float(self._arm_seconds[i])

    @cached_property
    def waypoint_times(self) -> tuple[float, ...]:
        """When the arm arrives at each waypoint (the end of a line's last piece)."""
        return tuple(float(self._ends[i]) for i in self._arrivals)

    def _locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.clip(np.asarray(t, float), 0.0, self.duration)
        idx = np.searchsorted(self._ends, t, side="left")
        idx = np.minimum(idx, len(self._ends) - 1)
        start = np.where(idx > 0, self._ends[np.maximum(idx - 1, 0)], 0.0)
        span = self._ends[idx] - start
        frac = np.where(span > 0, (t - start) / np.where(span > 0, span, 1.0), 1.0)
        return idx, np.clip(frac, 0.0, 1.0)

    def sample(self, ts: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
        """(N, 5) joints (deg) and (N,) grips (mm) at the times ``ts`` (s)."""
        idx, frac = self._locate(np.asarray(ts, float))
        a, b = self._points[idx], self._points[idx + 1]
        steps = a + (b - a) * frac[:, None]
        return joints_from_steps_batch(self.profile, steps)

    def at(self, t: float) -> Frame:
        idx, frac = self._locate(np.array([t]))
        Q, G = self.sample([t])
        return Frame(
            min(max(float(t), 0.0), self.duration),
            tuple(float(v) for v in Q[0]),
            float(G[0]),
            int(self._waypoint_of[int(idx[0])]),
            self._fraction_of_waypoint(int(idx[0]), float(frac[0])),
        )

    def _fraction_of_waypoint(self, move: int, frac: float) -> float:
        """How much of the move to the waypoint is done: a line's pieces count together."""
        m = self.moves[move]
        if m.pieces == 1:
            return frac
        first = move - (m.piece - 1)
        start = float(self._ends[first - 1]) if first > 0 else 0.0
        span = float(self._ends[first + m.pieces - 1]) - start
        here = float(self._ends[move - 1]) if move > 0 else 0.0
        now = here + frac * (float(self._ends[move]) - here)
        return 1.0 if span <= 0 else min(1.0, max(0.0, (now - start) / span))

    def index_at(self, t: float) -> int:
        """0-based index of the waypoint being moved to at time ``t``."""
        return min(bisect.bisect_left(self.waypoint_times, t), len(self.waypoint_times) - 1)
