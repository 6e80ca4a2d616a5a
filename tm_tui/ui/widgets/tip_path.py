"""The tip's path in the views: the curve of a joint move, the line of a line move.

What is drawn is the path the motors really make (``core/plan.py``'s moves, each a straight
line in half-step space, sampled through the forward kinematics), so a line move shows its
pieces' small bows and each piece's ends are marked. ``TipPathMode`` says what to show: the
move into the selected waypoint, or every move of the program; ``compare`` adds, for the
selected move's two waypoints, both the joint-move curve and the straight line, so the
difference is visible.

Plain numpy (no Textual): the views get primitives to add to their scene.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from tm_tui.core.arm import ArmProfile
from tm_tui.core.program import Program
from tm_tui.ui.widgets.views import Marker, Polyline, Primitive, Scene

OFF, MOVE, PROGRAM = "off", "move", "program"
MODES = (OFF, MOVE, PROGRAM)  # what the tip-path key cycles through
JOINT_PATH_STYLE = "magenta"  # the curve a joint move makes
LINE_PATH_STYLE = "bright_green"  # a line move's path (and the ideal line when comparing)
PIECE_END_STYLE = "bright_white"
SAMPLES = 24  # per move: a braille view has a few hundred dots across


@dataclass(frozen=True)
class TipPathMode:
    """What the views show of the tip's path (the session holds one)."""

    mode: str = OFF  # off, move (the selected waypoint's), program (every move)
    compare: bool = False  # the joint curve and the straight line of the selected move
    row: int = 0  # the selected waypoint (0-based): its move is the one from row - 1

    @property
    def shown(self) -> bool:
        return self.mode != OFF or self.compare


@dataclass(frozen=True)
class MovePath:
    """The tip's path into one waypoint: (N, 3) points, the (K, 3) ends of its pieces (a
    joint move has one piece), and whether it is a line."""

    points: np.ndarray
    ends: np.ndarray
    line: bool


def _tips(profile: ArmProfile, steps: np.ndarray) -> np.ndarray:
    from tm_tui.core.line_move import executed_path

    return executed_path(profile, steps, SAMPLES)


@lru_cache(maxsize=8)
def program_paths(profile: ArmProfile, program: Program) -> tuple[MovePath | None, ...]:
    """The executed tip path into each waypoint (None for waypoint 1, reached from wherever
    the arm stands, and for every move when the program cannot be planned)."""
    from tm_tui.core.plan import ZERO_STEPS, plan_moves
    from tm_tui.core.program import ProgramEditError

    n = len(program.waypoints)
    try:
        moves = plan_moves(profile, program)
    except ProgramEditError:  # a refused line, a waypoint out of range: nothing to draw
        return (None,) * n
    out: list[MovePath | None] = [None] * n
    prev = np.array(ZERO_STEPS, float)
    i = 0
    while i < len(moves):
        m = moves[i]
        group = moves[i : i + m.pieces]
        steps = np.array([prev, *(g.target for g in group)], float)
        if m.number > 1:
            pts = _tips(profile, steps)  # SAMPLES + 1 points per piece, its ends included
            ends = np.vstack([pts[:1], pts[SAMPLES :: SAMPLES + 1]])
            out[m.number - 1] = MovePath(pts, ends, program.waypoints[m.number - 1].is_line)
        prev = steps[-1]
        i += m.pieces
    return tuple(out)


def comparison(profile: ArmProfile, program: Program, row: int) -> tuple[np.ndarray, np.ndarray]:
    """For the move into ``row``: the joint-move curve between its two waypoints (as the motors
    would make it) and the straight line between their tips."""
    from tm_tui.core.steps import steps_float_batch

    a, b = program.waypoints[row - 1], program.waypoints[row]
    S = np.round(
        steps_float_batch(
            profile, np.array([a.q_deg, b.q_deg], float), np.array([a.grip_mm, b.grip_mm])
        )
    )
    curve = _tips(profile, S)
    return curve, curve[[0, -1]]


def tip_path_items(profile: ArmProfile, program: Program, view: TipPathMode) -> list[Primitive]:
    """The primitives to add to a view's scene for ``view`` (none when it is off)."""
    if not view.shown or len(program.waypoints) < 2:
        return []
    paths = program_paths(profile, program)
    row = min(max(view.row, 0), len(program.waypoints) - 1)
    rows = range(len(paths)) if view.mode == PROGRAM else ([row] if view.mode == MOVE else [])
    items: list[Primitive] = []
    for i in rows:
        path = paths[i]
        if path is None:
            continue
        style = LINE_PATH_STYLE if path.line else JOINT_PATH_STYLE
        items.append(Polyline(path.points, style=style, priority=4))
        for end in path.ends:
            items.append(Marker(end, "+", 2.0, PIECE_END_STYLE, 5))
    if view.compare and row > 0:
        curve, line = comparison(profile, program, row)
        items.append(Polyline(curve, style=JOINT_PATH_STYLE, priority=4))
        items.append(Polyline(line, style=LINE_PATH_STYLE, priority=4))
    return items


def with_tip_path(scene: Scene, profile: ArmProfile, program: Program, view: TipPathMode) -> Scene:
    """``scene`` with the tip path added (the same scene when there is none to show)."""
    items = tip_path_items(profile, program, view)
    return Scene.of([*scene.items, *items], scene.still) if items else scene


def mode_of(session) -> TipPathMode:
    """The session's tip-path settings (``Session.tip_path``, ``tip_compare``, ``path_row``)."""
    return TipPathMode(session.tip_path, session.tip_compare, session.path_row)
