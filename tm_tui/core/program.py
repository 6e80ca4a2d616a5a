"""Waypoint programs: the model, its validation against an arm profile, and its TOML file.

A program is a name, the arm profile it was made for, a default speed and an ordered list of
waypoints. A waypoint holds joint angles (degrees), the grip opening (mm), the speed of the
move *to* it (None: the program's default) and a note. The Cartesian pose is derived from the
joints (``pose_of``), never stored, so a file can never disagree with itself.

Waypoint 1 is home (every joint 0, gripper closed), as in the design report: the arm's
counters are zeroed there, every online run starts by going there, and a program downloaded to
the arm's memory returns there at the start of every loop.

The file (one ``[[waypoint]]`` table per row, flat scalar keys so it stays diff-friendly)::

    format = "tm-tui-program"
    version = 1
    name = "Pick and place"
    description = "Carry a block from A to B"
    profile = "Microbot TeachMover"
    default_speed = 200

    [[waypoint]]
    note = "home"
    trunk_deg = 0.0
    shoulder_deg = 0.0
    elbow_deg = 0.0
    pitch_deg = 0.0
    roll_deg = 0.0
    grip_mm = 0.0

    [[waypoint]]
    trunk_deg = -20.0
    ...
    speed = 140

Values are kept to 0.0001 deg and mm (a half-step is 0.05 deg or more), so the program in
memory is exactly what its file says and a load/save round trip is byte-identical.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from tm_tui.core.arm import JOINT_NAMES, ArmProfile
from tm_tui.core.errors import ProgramFileError, TmTuiError
from tm_tui.core.history import Step, Undoable, UndoStack
from tm_tui.core.tomlio import (
    UNCHECKED,
    FileStamp,
    atomic_write_text,
    check_format,
    key_error,
    parse_toml,
    read_toml,
    reject_unknown,
    require,
    require_tables,
    same_file,
    show_value,
    text_problem,
)

PROGRAM_FORMAT = "tm-tui-program"
PROGRAM_VERSION = 1
PROGRAM_SUFFIX = ".toml"
JOINT_KEYS = tuple(f"{name}_deg" for name in JOINT_NAMES)
WAYPOINT_KEYS = ("note", "move", *JOINT_KEYS, "grip_mm", "speed", "tip_speed_mm_s")
JOINT_MOVE = "joint"  # all motors step together: the tip follows a curve
LINE_MOVE = "line"  # the tip goes straight from the previous waypoint (core/line_move.py)
MOVE_TYPES = (JOINT_MOVE, LINE_MOVE)
TOP_KEYS = ("format", "version", "name", "description", "profile", "default_speed", "waypoint")
MAX_WAYPOINTS = 9999
DECIMALS = 4  # kept precision of angles (deg) and grip (mm): 0.001 mm at the tip
HOME_Q_DEG = (0.0,) * len(JOINT_NAMES)
HOME_GRIP_MM = 0.0
_NEED_HOME = "a program needs at least one [[waypoint]] (1 is home)"

_HEADER = """\
# tm-tui waypoint program. Joint angles in degrees, grip opening in mm. Waypoint 1 is home
# (every joint 0, gripper closed). A waypoint's speed is that of the move to it (larger is
# faster); without one it moves at default_speed. Comments are not kept when tm-tui saves:
# use description and note.
"""


class ProgramEditError(TmTuiError):
    """An edit the program cannot take (deleting home, a speed out of range, ...)."""


class WaypointError(ProgramEditError):
    """A waypoint value the arm profile does not allow.

    ``number`` is the waypoint's number (1 = home) and ``key`` its file key (``shoulder_deg``).
    """

    def __init__(self, number: int, key: str, why: str):
        self.number = number
        self.key = key
        self.why = why
        super().__init__(f"waypoint {number}: {why}")


class ProgramTooLongError(ProgramEditError):
    """The program has more waypoints than the arm's memory holds steps."""


def _clean(value: float) -> float:
    # round once, here: what is in memory is what the file says; +0.0 turns -0.0 into 0.0
    return round(float(value), DECIMALS) + 0.0


@dataclass(frozen=True)
class Waypoint:
    """One row of a program: joints (deg), grip opening (mm), speed of the move to it.

    ``move`` is how the arm gets here from the previous waypoint: "joint" (every motor steps
    together, the tip follows a curve) or "line" (the tip goes straight, at ``tip_speed`` mm/s;
    None: the profile's ``lines.tip_speed_mm_s``). A line has no ``speed``: its pieces' speed
    settings come from its tip speed.
    """

    q_deg: tuple[float, float, float, float, float]
    grip_mm: float = 0.0
    speed: int | None = None  # None: the program's default speed
    note: str = ""
    move: str = JOINT_MOVE
    tip_speed: float | None = None  # mm/s, line moves only

    def __post_init__(self) -> None:
        q = tuple(_clean(v) for v in self.q_deg)
        if len(q) != len(JOINT_NAMES):
            raise ValueError(f"a waypoint needs {len(JOINT_NAMES)} joint angles, got {len(q)}")
        object.__setattr__(self, "q_deg", q)
        object.__setattr__(self, "grip_mm", _clean(self.grip_mm))
        if self.speed is not None:
            if isinstance(self.speed, bool) or int(self.speed) != self.speed:
                raise ValueError(f"speed must be a whole number, got {self.speed!r}")
            object.__setattr__(self, "speed", int(self.speed))
        object.__setattr__(self, "note", str(self.note))
        if self.tip_speed is not None:
            object.__setattr__(self, "tip_speed", _clean(self.tip_speed))

    @property
    def is_line(self) -> bool:
        return self.move == LINE_MOVE

    @classmethod
    def home(cls, speed: int | None = None, note: str = "home") -> Waypoint:
        return cls(HOME_Q_DEG, HOME_GRIP_MM, speed, note)

    @property
    def is_home(self) -> bool:
        return self.q_deg == HOME_Q_DEG and self.grip_mm == HOME_GRIP_MM

    @property
    def q_rad(self) -> tuple[float, ...]:
        return tuple(math.radians(v) for v in self.q_deg)

    def with_joint(self, joint: int | str, value: float) -> Waypoint:
        i = JOINT_NAMES.index(joint) if isinstance(joint, str) else joint
        q = list(self.q_deg)
        q[i] = value
        return replace(self, q_deg=tuple(q))


@dataclass(frozen=True)
class Program:
    """A named, ordered list of waypoints for one arm profile. Immutable: edits make new ones."""

    name: str
    profile: str
    default_speed: int
    waypoints: tuple[Waypoint, ...]
    description: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "waypoints", tuple(self.waypoints))

    @classmethod
    def new(cls, profile: ArmProfile, name: str = "untitled") -> Program:
        """A program holding only waypoint 1, home, at the profile's default speed."""
        return cls(name, profile.name, profile.speed.default, (Waypoint.home(),))

    def __len__(self) -> int:
        return len(self.waypoints)

    def speed_of(self, index: int) -> int:
        """The speed of the move to waypoint ``index`` (0-based), the default filled in."""
        sp = self.waypoints[index].speed
        return self.default_speed if sp is None else sp

    @property
    def speeds(self) -> tuple[int, ...]:
        return tuple(self.speed_of(i) for i in range(len(self.waypoints)))

    def with_waypoints(self, waypoints: Iterable[Waypoint]) -> Program:
        return replace(self, waypoints=tuple(waypoints))


# --- derived values ----------------------------------------------------------------------------


def pose_of(waypoint: Waypoint, arm) -> tuple[float, float, float, float, float]:
    """(x, y, z mm, pitch to ground deg, roll deg) of a waypoint, from ``TeachMover.pose``."""
    return arm.pose(waypoint.q_rad).as_deg()


def waypoint_at_pose(
    waypoint: Waypoint,
    arm,
    *,
    x: float | None = None,
    y: float | None = None,
    z: float | None = None,
    pitch_deg: float | None = None,
    roll_deg: float | None = None,
) -> Waypoint:
    """The waypoint moved so its tip has the given Cartesian values (the others kept).

    Uses the IK branch closest to the waypoint's own joints, so an edit of x does not flip the
    elbow. Raises ``UnreachableError`` saying why when no joint solution exists.
    """
    cur = pose_of(waypoint, arm)
    new = [
        cur[0] if x is None else x,
        cur[1] if y is None else y,
        cur[2] if z is None else z,
        cur[3] if pitch_deg is None else pitch_deg,
        cur[4] if roll_deg is None else roll_deg,
    ]
    sols = arm.ik(
        new[0],
        new[1],
        new[2],
        math.radians(new[3]),
        math.radians(new[4]),
        current=waypoint.q_rad,
    )
    return replace(waypoint, q_deg=sols[0].q_deg)


def offset_waypoint(
    waypoint: Waypoint, arm, distance_mm: float, *, straight_up: bool = False
) -> Waypoint:
    """A joint-move waypoint ``distance_mm`` back along the tool axis from ``waypoint`` (the
    hand's pitch and roll kept), or straight up: the approach and depart points. Raises
    ``UnreachableError`` when the arm cannot get there."""
    if not math.isfinite(distance_mm) or not 0 < distance_mm <= 1000:
        raise ProgramEditError(f"a distance of 0..1000 mm, not {distance_mm:g}")
    T = arm.fkine(waypoint.q_rad)
    tool = (0.0, 0.0, -1.0) if straight_up else tuple(float(v) for v in T[:3, 2])
    x, y, z = (float(T[i, 3]) - distance_mm * tool[i] for i in range(3))
    moved = waypoint_at_pose(waypoint, arm, x=x, y=y, z=z)
    return replace(moved, move=JOINT_MOVE, speed=None, tip_speed=None, note="")


# --- validation --------------------------------------------------------------------------------


def speed_problem(profile: ArmProfile, speed: int, what: str = "speed") -> str | None:
    """Why ``speed`` is not a valid speed setting for the profile, or None."""
    lo, hi = profile.speed.min, profile.speed.max
    if not lo <= speed <= hi:
        shown = show_value(speed)
        return f"{what} {shown} is outside the arm's range {lo}..{hi} (larger is faster)"
    return None


def validate_waypoint(profile: ArmProfile, waypoint: Waypoint, number: int) -> None:
    """Raise WaypointError naming the first value the profile does not allow.

    Waypoint 1 must be home: every run starts from the counters' zero.
    """
    for spec, key, value in zip(profile.joints, JOINT_KEYS, waypoint.q_deg, strict=True):
        if not math.isfinite(value):
            raise WaypointError(number, key, f"{spec.name} must be a finite number, got {value}")
        if not spec.min_deg <= value <= spec.max_deg:
            raise WaypointError(
                number,
                key,
                f"{spec.name} {value:g} deg is outside its range "
                f"{spec.min_deg:g}..{spec.max_deg:g} deg",
            )
    g = profile.grip
    if not math.isfinite(waypoint.grip_mm) or not g.min_mm <= waypoint.grip_mm <= g.max_mm:
        raise WaypointError(
            number,
            "grip_mm",
            f"grip opening {waypoint.grip_mm:g} mm is outside its range "
            f"{g.min_mm:g}..{g.max_mm:g} mm",
        )
    if waypoint.speed is not None:
        why = speed_problem(profile, waypoint.speed)
        if why:
            raise WaypointError(number, "speed", why)
    why = text_problem(waypoint.note, "the note")
    if why:
        raise WaypointError(number, "note", why)
    _validate_move(profile, waypoint, number)
    if number == 1 and not waypoint.is_home:
        key = next(
            (k for k, v in zip(JOINT_KEYS, waypoint.q_deg, strict=True) if v != 0.0), "grip_mm"
        )
        raise WaypointError(
            number,
            key,
            "waypoint 1 must be home (every joint 0 deg, grip 0 mm): the arm's counters are "
            "zeroed there and every run starts there; add your first position as waypoint 2",
        )


def _validate_move(profile: ArmProfile, waypoint: Waypoint, number: int) -> None:
    """The move type and its speed: a line has a tip speed, a joint move a speed setting."""
    from tm_tui.core.arm import TIP_SPEED_MM_S

    if waypoint.move not in MOVE_TYPES:
        raise WaypointError(
            number,
            "move",
            f'move must be "joint" or "line", got {show_value(waypoint.move)}',
        )
    if waypoint.is_line:
        if number == 1:
            raise WaypointError(
                number,
                "move",
                "the move to waypoint 1 (home) is a joint move: the arm may start anywhere",
            )
        if waypoint.speed is not None:
            raise WaypointError(
                number,
                "speed",
                "a line move has no speed setting: give its tip speed as tip_speed_mm_s (mm/s)",
            )
    elif waypoint.tip_speed is not None:
        raise WaypointError(
            number,
            "tip_speed_mm_s",
            'tip_speed_mm_s is the speed of a line move: add move = "line", or use speed',
        )
    v = waypoint.tip_speed
    lo, hi = TIP_SPEED_MM_S
    if v is not None and not (math.isfinite(v) and lo <= v <= hi):
        raise WaypointError(
            number, "tip_speed_mm_s", f"tip speed {v:g} mm/s is outside {lo:g}..{hi:g} mm/s"
        )


def validate_program(profile: ArmProfile, program: Program) -> None:
    """Raise ProgramEditError (WaypointError for a waypoint) for anything the profile forbids.

    This checks values and ranges only; the safety module checks collisions and moves.
    """
    for what, text in (("the name", program.name), ("the description", program.description)):
        why = text_problem(text, what)
        if why:
            raise ProgramEditError(why)
    why = speed_problem(profile, program.default_speed, "default speed")
    if why:
        raise ProgramEditError(why)
    if not program.waypoints:
        raise ProgramEditError("a program needs at least waypoint 1, home")
    if len(program.waypoints) > MAX_WAYPOINTS:
        raise ProgramEditError(f"{len(program.waypoints)} waypoints; at most {MAX_WAYPOINTS}")
    for number, wp in enumerate(program.waypoints, start=1):
        validate_waypoint(profile, wp, number)


def stored_step_count(profile: ArmProfile, program: Program) -> int:
    """How many steps the program takes in the arm's memory: one per joint move, one per piece
    of each line move (``core/line_move.py``; a line that cannot be planned counts as one, the
    safety check refuses it)."""
    if not any(wp.is_line for wp in program.waypoints):
        return len(program.waypoints)
    from tm_tui.core.line_move import piece_counts

    return sum(piece_counts(profile, program))


def check_fits_memory(profile: ArmProfile, program: Program) -> None:
    """Raise ProgramTooLongError when the program cannot be downloaded to the arm's memory."""
    n, cap = len(program.waypoints), profile.program_steps
    steps = stored_step_count(profile, program)
    if steps > cap:
        joints = sum(not wp.is_line for wp in program.waypoints)
        head = (
            f"the program has {n} waypoints"
            if steps == n
            else f"the program takes {steps} stored steps for {n} waypoints (its line moves "
            f"take {steps - joints})"
        )
        raise ProgramTooLongError(
            f"{head} but the arm's memory holds {cap} steps "
            f"(profile memory.program_steps); shorten it or run it online"
        )


@dataclass(frozen=True)
class _Resolved:
    """A waypoint as the safety check sees it: the program's default speed filled in, the
    note as its name (so the report says "waypoint 3 (grip block A)")."""

    q_deg: tuple[float, ...]
    grip_mm: float
    speed: int
    name: str
    via: tuple = ()  # a line move's piece ends before this waypoint
    seconds: float | None = None  # a line move's time (its pieces at their speeds)
    refused: Any = None  # a SafetyResult: the line cannot be made at all


def safety_report(
    profile: ArmProfile,
    program: Program,
    start_q_deg: Sequence[float] = HOME_Q_DEG,
    start_grip_mm: float = HOME_GRIP_MM,
):
    """``tm_tui.core.safety.check_program`` on this program: every waypoint and every move,
    from ``start_q_deg`` (home: where every run begins). Returns its ``ProgramReport``."""
    from tm_tui.core.safety import check_program

    rows = [
        _Resolved(wp.q_deg, wp.grip_mm, program.speed_of(i), wp.note)
        for i, wp in enumerate(program.waypoints)
    ]
    if any(wp.is_line for wp in program.waypoints):
        rows = _with_lines(profile, program, rows)
    return check_program(profile, rows, tuple(start_q_deg), start_grip_mm)


def _with_lines(profile: ArmProfile, program: Program, rows: list[_Resolved]) -> list[_Resolved]:
    """The rows with each line move's pieces (or why it cannot be made) for the safety check."""
    from tm_tui.core.line_move import LineMoveError, line_plans
    from tm_tui.core.safety import SafetyResult

    for i, plan in line_plans(profile, program).items():
        if isinstance(plan, LineMoveError):
            why = str(plan).split(": ", 1)[1]  # the waypoint is the row's own
            refused = SafetyResult("limit", why, fraction=plan.fraction, reason="line")
            rows[i] = replace(rows[i], refused=refused)
        else:
            rows[i] = replace(rows[i], via=plan.points[:-1], seconds=sum(plan.seconds))
    return rows


def waypoint_statuses(report) -> list[str]:
    """One status text per waypoint from a safety ``ProgramReport`` (the grid's and the CSV's
    status column): "ok", or what is wrong with the waypoint and with the move into it."""
    out = []
    for way, move in zip(report.waypoints, report.segments, strict=True):
        problems = []
        if not move.ok:
            problems.append(f"move here: {move.kind}: {move.message}")
        if not way.ok:
            problems.append(f"{way.kind}: {way.message}")
        out.append("; ".join(problems) or "ok")
    return out


def loop_check(profile: ArmProfile, program: Program):
    """The safety verdict (a ``SafetyResult``) on the move from the last waypoint back to
    waypoint 1: MODE+RUN loops a stored program, and the next online run starts by going home
    from wherever the last one ended."""
    from tm_tui.core.safety import check_segment

    last, first = program.waypoints[-1], program.waypoints[0]
    return check_segment(profile, last.q_deg, last.grip_mm, first.q_deg, first.grip_mm)


# --- files -------------------------------------------------------------------------------------


def program_from_dict(
    data: dict[str, Any], text: str, path: object, profile: ArmProfile
) -> Program:
    """Validate a parsed program file; errors name the file, line, waypoint and key."""

    fail = key_error(ProgramFileError, path, text)
    check_format(data, PROGRAM_FORMAT, PROGRAM_VERSION, fail)
    reject_unknown(data, TOP_KEYS, where="", fail=fail)

    def get(table: dict, key: str, kind: type, where: str, default: Any = ...) -> Any:
        return require(table, key, kind, where=where, fail=fail, default=default)

    default_name = "untitled" if str(path).startswith("<") else Path(str(path)).stem
    name = get(data, "name", str, "", default_name)
    description = get(data, "description", str, "", "")
    made_for = get(data, "profile", str, "", profile.name)
    default_speed = get(data, "default_speed", int, "", profile.speed.default)
    why = speed_problem(profile, default_speed, "default speed")
    if why:
        raise fail("default_speed", why)

    rows = require_tables(data, "waypoint", most=MAX_WAYPOINTS, need=_NEED_HOME, fail=fail)
    waypoints = []
    for number, row in enumerate(rows, start=1):
        where = f"waypoint.{number}"
        reject_unknown(
            row,
            WAYPOINT_KEYS,
            where=where,
            fail=fail,
            hint="the Cartesian pose is computed from the joints, not stored",
        )
        q = tuple(get(row, key, float, where) for key in JOINT_KEYS)
        grip = get(row, "grip_mm", float, where)
        speed = get(row, "speed", int, where, None)
        note = get(row, "note", str, where, "")
        move = get(row, "move", str, where, JOINT_MOVE)
        tip_speed = get(row, "tip_speed_mm_s", float, where, None)
        wp = Waypoint(q, grip, speed, note, move, tip_speed)
        try:
            validate_waypoint(profile, wp, number)
        except WaypointError as exc:
            raise fail(f"{where}.{exc.key}", str(exc)) from None
        waypoints.append(wp)
    return Program(name, made_for, default_speed, tuple(waypoints), description)


def loads_program(text: str, profile: ArmProfile, path: object = "<program>") -> Program:
    """Parse and validate program text; raises ProgramFileError."""
    return program_from_dict(parse_toml(text, path, ProgramFileError), text, path, profile)


def load_program(path: Path | str, profile: ArmProfile) -> Program:
    """Load a program file; raises ProgramFileError naming the file, line, waypoint and key."""
    data, text = read_toml(path, ProgramFileError)
    return program_from_dict(data, text, path, profile)


def _toml_str(value: str) -> str:
    # a TOML basic string: the JSON escapes are all valid TOML escapes; DEL needs one too
    import json

    return json.dumps(value, ensure_ascii=False).replace("\x7f", "\\u007f")


def _toml_float(value: float) -> str:
    text = repr(float(value))
    return text if ("." in text or "e" in text) else text + ".0"


def dumps_program(program: Program) -> str:
    """The program as file text: a fixed header comment, then one [[waypoint]] per row.

    Written by hand rather than by tomli-w, which would fold short tables into one long
    inline array; the result is checked to parse back to the same program by the tests.
    """
    out = [_HEADER]
    out.append(f"format = {_toml_str(PROGRAM_FORMAT)}\n")
    out.append(f"version = {PROGRAM_VERSION}\n")
    out.append(f"name = {_toml_str(program.name)}\n")
    if program.description:
        out.append(f"description = {_toml_str(program.description)}\n")
    out.append(f"profile = {_toml_str(program.profile)}\n")
    out.append(f"default_speed = {int(program.default_speed)}\n")
    for wp in program.waypoints:
        out.append("\n[[waypoint]]\n")
        if wp.note:
            out.append(f"note = {_toml_str(wp.note)}\n")
        if wp.is_line:  # joint moves write no key: a file from before line moves reads the same
            out.append(f"move = {_toml_str(wp.move)}\n")
        for key, value in zip(JOINT_KEYS, wp.q_deg, strict=True):
            out.append(f"{key} = {_toml_float(value)}\n")
        out.append(f"grip_mm = {_toml_float(wp.grip_mm)}\n")
        if wp.speed is not None:
            out.append(f"speed = {int(wp.speed)}\n")
        if wp.tip_speed is not None:
            out.append(f"tip_speed_mm_s = {_toml_float(wp.tip_speed)}\n")
    return "".join(out)


def save_program(
    program: Program, path: Path | str, profile: ArmProfile | None = None, *, expect=UNCHECKED
) -> FileStamp:
    """Atomic save (the file is the old one or the whole new one); returns the new file's stamp.

    With a profile, the program is checked first and nothing is written if it fails. With
    ``expect`` a file changed on disk since is not overwritten (``StaleFileError``, see
    ``atomic_write_text``).
    """
    if profile is not None:
        validate_program(profile, program)
    return atomic_write_text(path, dumps_program(program), expect=expect)


# --- CSV of the grid ---------------------------------------------------------------------------

CSV_COLUMNS = (
    "waypoint",
    *JOINT_KEYS,
    "grip_mm",
    "speed",
    "move",
    "tip_speed_mm_s",
    "x_mm",
    "y_mm",
    "z_mm",
    "ground_pitch_deg",
    "tip_roll_deg",
    "status",
    "note",
)


def program_csv(program: Program, arm, statuses: Sequence[str] | None = None) -> str:
    """The grid as CSV: joints, grip, speed (default filled in; empty for a line move), the
    move type and a line's tip speed (the profile's filled in), the derived pose, status, note.

    ``arm`` is a ``TeachMover``; ``statuses`` one text per waypoint (e.g. from the safety
    check), empty when not given.
    """
    import csv
    import io

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for i, wp in enumerate(program.waypoints):
        pose = pose_of(wp, arm)
        writer.writerow(
            [
                i + 1,
                *(f"{v:.3f}" for v in wp.q_deg),
                f"{wp.grip_mm:.3f}",
                "" if wp.is_line else program.speed_of(i),
                wp.move,
                _tip_speed(wp, arm) if wp.is_line else "",
                *(f"{v + 0.0:.3f}" for v in pose),
                statuses[i] if statuses is not None else "",
                wp.note,
            ]
        )
    return buf.getvalue()


def _tip_speed(wp: Waypoint, arm) -> str:
    v = wp.tip_speed if wp.tip_speed is not None else arm.profile.lines.tip_speed_mm_s
    return f"{v:g}"


# --- editing with undo/redo --------------------------------------------------------------------


@dataclass(frozen=True)
class Change(Step[Program]):
    """One edit: the program before and after, and the rows to select after doing/undoing it."""

    row: int | None = None  # 0-based row to select once applied (or redone)
    undo_row: int | None = None  # 0-based row to select once undone


Listener = Callable[[str, "Change | None", Program], None]
"""Called with the kind of event ("edit", "undo", "redo", "saved"), the change (None for
"saved") and the program after it."""


@dataclass
class ProgramEditor(Undoable):
    """The open program, every edit validated against the profile and undoable.

    Every edit is a ``Change`` holding whole before/after programs (they are small and
    immutable), so undo and redo can never drift from what the user saw. Listeners (the grid,
    the journal) hear about every change. Rows are 0-based here; messages say waypoint numbers.
    """

    program: Program
    profile: ArmProfile
    path: Path | None = None
    max_undo: int = 1000
    _history: UndoStack[Change] = field(init=False, repr=False)
    _saved: Program | None = field(default=None, repr=False)
    _listeners: list[Listener] = field(default_factory=list, repr=False)
    # the file as this editor last read or wrote it (UNCHECKED: not known, saves do not check)
    stamp: Any = field(default=UNCHECKED, repr=False)

    def __post_init__(self) -> None:
        validate_program(self.profile, self.program)
        self._history = UndoStack(self.max_undo)
        if self.path is not None:
            self.path = Path(self.path)
        if self._saved is None and self.path is not None:
            self._saved = self.program

    # --- opening ------------------------------------------------------------------------------

    @classmethod
    def open(cls, path: Path | str, profile: ArmProfile) -> ProgramEditor:
        # stamped before reading: a change in between makes the next save ask, never clobber
        stamp = FileStamp.of(path)
        return cls(load_program(path, profile), profile, Path(path), stamp=stamp)

    @classmethod
    def untitled(cls, profile: ArmProfile, name: str = "untitled") -> ProgramEditor:
        return cls(Program.new(profile, name), profile)

    # --- observing ----------------------------------------------------------------------------

    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """Call ``listener`` after every change; returns a function that unsubscribes."""
        self._listeners.append(listener)
        return lambda: self._listeners.remove(listener)

    def _emit(self, kind: str, change: Change | None) -> None:
        for listener in list(self._listeners):
            listener(kind, change, self.program)

    @property
    def dirty(self) -> bool:
        """True when the program differs from its file (or was never saved)."""
        return self.program != self._saved

    @property
    def saved_program(self) -> Program | None:
        return self._saved

    def file_text(self) -> str:
        """The program as its file holds it."""
        return dumps_program(self.program)

    def __len__(self) -> int:
        return len(self.program.waypoints)

    # --- the one way a program changes --------------------------------------------------------

    def apply(
        self, after: Program, label: str, row: int | None = None, undo_row: int | None = None
    ) -> Change | None:
        """Make ``after`` the program as one undoable edit; None when nothing changed."""
        if after == self.program:
            return None
        validate_program(self.profile, after)
        change = self._history.push(Change(label, self.program, after, row, undo_row))
        self.program = after
        self._emit("edit", change)
        return change

    def undo(self) -> Change | None:
        return self._travel("undo")

    def redo(self) -> Change | None:
        return self._travel("redo")

    def _travel(self, kind: str) -> Change | None:
        back = kind == "undo"
        change = self._history.undo() if back else self._history.redo()
        if change is not None:
            self.program = change.before if back else change.after
            self._emit(kind, change)
        return change

    def mark_saved(self, path: Path | str | None = None) -> None:
        if path is not None:
            self.path = Path(path)
        self._saved = self.program
        self._emit("saved", None)

    def mark_unsaved(self) -> None:
        """The program in memory is not what its file holds (e.g. work recovered from a journal
        without the file to undo back to)."""
        self._saved = None

    def save(self, path: Path | str | None = None, *, replace: bool = False) -> Path:
        """Atomically save to ``path`` (or the program's own file); returns where it went.

        Its own file is overwritten only if it is still what this editor read or last wrote,
        another file only if it does not exist yet, unless ``replace`` (the user said so);
        otherwise ``StaleFileError`` and nothing is written.
        """
        target = Path(path) if path is not None else self.path
        if target is None:
            raise ProgramEditError("this program has no file yet: give a path to save it to")
        own = self.path is not None and same_file(target, self.path)
        expect = UNCHECKED if replace else (self.stamp if own else None)
        self.stamp = save_program(self.program, target, self.profile, expect=expect)
        self.mark_saved(target)
        return target

    # --- edits --------------------------------------------------------------------------------

    def _row(self, index: int, *, home_ok: bool = True) -> Waypoint:
        n = len(self.program.waypoints)
        if not 0 <= index < n:
            raise ProgramEditError(f"there is no waypoint {index + 1} (the program has {n})")
        if index == 0 and not home_ok:
            raise ProgramEditError("waypoint 1 is home and stays first")
        return self.program.waypoints[index]

    def _with(self, rows: list[Waypoint]) -> Program:
        return self.program.with_waypoints(rows)

    def insert(self, index: int, waypoint: Waypoint) -> Change | None:
        """Insert ``waypoint`` so it becomes row ``index`` (1..len; nothing goes before home)."""
        n = len(self.program.waypoints)
        if not 1 <= index <= n:
            raise ProgramEditError(
                "waypoint 1 is home and stays first"
                if index <= 0
                else f"cannot insert at {index + 1}: the program has {n} waypoints"
            )
        rows = list(self.program.waypoints)
        rows.insert(index, waypoint)
        return self.apply(
            self._with(rows), f"insert waypoint {index + 1}", index, max(0, index - 1)
        )

    def add(self, waypoint: Waypoint) -> Change | None:
        """Append ``waypoint`` at the end."""
        return self.insert(len(self.program.waypoints), waypoint)

    def delete(self, index: int) -> Change | None:
        self._row(index, home_ok=False)
        rows = list(self.program.waypoints)
        del rows[index]
        return self.apply(
            self._with(rows), f"delete waypoint {index + 1}", min(index, len(rows) - 1), index
        )

    def duplicate(self, index: int) -> Change | None:
        """Insert a copy of row ``index`` right after it."""
        wp = self._row(index)
        rows = list(self.program.waypoints)
        rows.insert(index + 1, wp)
        return self.apply(self._with(rows), f"duplicate waypoint {index + 1}", index + 1, index)

    def move(self, index: int, offset: int) -> Change | None:
        """Move row ``index`` up (offset < 0) or down; home stays first."""
        self._row(index, home_ok=False)
        to = index + offset
        n = len(self.program.waypoints)
        if not 1 <= to < n:
            raise ProgramEditError(
                f"waypoint {index + 1} cannot move "
                + ("above home, waypoint 1" if to < 1 else "below the last waypoint")
            )
        rows = list(self.program.waypoints)
        rows.insert(to, rows.pop(index))
        word = "up" if offset < 0 else "down"
        return self.apply(self._with(rows), f"move waypoint {index + 1} {word}", to, index)

    def move_up(self, index: int) -> Change | None:
        return self.move(index, -1)

    def move_down(self, index: int) -> Change | None:
        return self.move(index, +1)

    def set(self, index: int, waypoint: Waypoint, label: str | None = None) -> Change | None:
        """Replace row ``index`` (for home only its speed and note may change)."""
        self._row(index)
        rows = list(self.program.waypoints)
        rows[index] = waypoint
        return self.apply(self._with(rows), label or f"set waypoint {index + 1}", index, index)

    def set_position(self, index: int, q_deg: Sequence[float], grip_mm: float) -> Change | None:
        """Set Waypoint: the row takes the given joints and grip, keeping its speed and note."""
        wp = self._row(index)
        return self.set(index, replace(wp, q_deg=tuple(q_deg), grip_mm=grip_mm))

    def set_joint(self, index: int, joint: int | str, value_deg: float) -> Change | None:
        wp = self._row(index)
        name = joint if isinstance(joint, str) else JOINT_NAMES[joint]
        return self.set(
            index,
            wp.with_joint(joint, value_deg),
            f"set waypoint {index + 1} {name} to {_clean(value_deg):g} deg",
        )

    def set_grip(self, index: int, grip_mm: float) -> Change | None:
        wp = self._row(index)
        return self.set(
            index,
            replace(wp, grip_mm=grip_mm),
            f"set waypoint {index + 1} grip to {_clean(grip_mm):g} mm",
        )

    def set_speed(self, index: int, speed: int | None) -> Change | None:
        """The speed of the move to row ``index``; None uses the program's default."""
        wp = self._row(index)
        text = "the default" if speed is None else str(speed)
        return self.set(
            index, replace(wp, speed=speed), f"set waypoint {index + 1} speed to {text}"
        )

    def set_move(self, index: int, move: str) -> Change | None:
        """How the arm gets to row ``index``: "joint" or "line" (a line has no speed setting,
        a joint move no tip speed: the other one is dropped)."""
        wp = self._row(index)
        if move not in MOVE_TYPES:
            raise ProgramEditError(f'a move is "joint" or "line", not {move!r}')
        line = move == LINE_MOVE
        new = replace(
            wp,
            move=move,
            speed=None if line else wp.speed,
            tip_speed=wp.tip_speed if line else None,
        )
        return self.set(index, new, f"waypoint {index + 1}: a {move} move")

    def set_tip_speed(self, index: int, mm_s: float | None) -> Change | None:
        """The tip speed (mm/s) of the line move to row ``index``; None: the profile's."""
        wp = self._row(index, home_ok=False)
        if not wp.is_line:
            raise ProgramEditError(
                f"waypoint {index + 1} is a joint move: its speed is a setting; make it a line "
                "move first for a tip speed"
            )
        text = "the default" if mm_s is None else f"{_clean(mm_s):g} mm/s"
        return self.set(
            index, replace(wp, tip_speed=mm_s), f"set waypoint {index + 1} tip speed to {text}"
        )

    def approach(
        self, index: int, arm, distance_mm: float, *, straight_up: bool = False
    ) -> Change | None:
        """TeachVAL's APPROS: insert before row ``index`` a waypoint ``distance_mm`` back along
        the tool axis (or straight up) from it, and make the move from there a line, so the
        hand comes straight in. Raises ``UnreachableError`` when the arm cannot get there."""
        wp = self._row(index, home_ok=False)
        above = offset_waypoint(wp, arm, distance_mm, straight_up=straight_up)
        rows = list(self.program.waypoints)
        rows[index] = replace(wp, move=LINE_MOVE, speed=None)
        way = "straight up" if straight_up else "along the tool axis"
        rows.insert(index, replace(above, note=f"approach: {_clean(distance_mm):g} mm {way}"))
        label = f"approach waypoint {index + 1} from {_clean(distance_mm):g} mm {way}"
        return self.apply(self._with(rows), label, index, index)

    def depart(
        self, index: int, arm, distance_mm: float, *, straight_up: bool = False
    ) -> Change | None:
        """TeachVAL's DEPARTS: insert after row ``index`` a waypoint ``distance_mm`` back along
        the tool axis (or straight up), reached by a line: the hand leaves straight out."""
        wp = self._row(index, home_ok=False)
        above = offset_waypoint(wp, arm, distance_mm, straight_up=straight_up)
        rows = list(self.program.waypoints)
        way = "straight up" if straight_up else "along the tool axis"
        note = f"depart: {_clean(distance_mm):g} mm {way}"
        rows.insert(index + 1, replace(above, move=LINE_MOVE, note=note))
        label = f"depart from waypoint {index + 1} by {_clean(distance_mm):g} mm {way}"
        return self.apply(self._with(rows), label, index + 1, index)

    def set_note(self, index: int, note: str) -> Change | None:
        wp = self._row(index)
        return self.set(index, replace(wp, note=note), f"set waypoint {index + 1} note")

    def set_pose(self, index: int, arm, **cartesian: float | None) -> Change | None:
        """Edit a Cartesian cell (x, y, z, pitch_deg, roll_deg): the joints follow by IK.

        Raises ``UnreachableError`` (nothing changes) when the arm cannot get there.
        """
        wp = self._row(index, home_ok=False)
        new = waypoint_at_pose(wp, arm, **cartesian)
        what = ", ".join(f"{k} to {v:g}" for k, v in cartesian.items() if v is not None)
        return self.set(index, new, f"set waypoint {index + 1} {what}")

    def set_cell(self, index: int, column: str, value: Any, arm=None) -> Change | None:
        """Edit one grid cell by column name: a joint name, grip, speed, note, or the derived
        x, y, z, ground_pitch, tip_roll (those need ``arm``, a TeachMover)."""
        if column in JOINT_NAMES:
            return self.set_joint(index, column, float(value))
        if column == "grip":
            return self.set_grip(index, float(value))
        if column == "speed":
            return self.set_speed(index, None if value is None else int(value))
        if column == "note":
            return self.set_note(index, str(value))
        if column == "move":
            return self.set_move(index, str(value))
        if column == "tip_speed":
            return self.set_tip_speed(index, None if value is None else float(value))
        cart = {"x": "x", "y": "y", "z": "z", "ground_pitch": "pitch_deg", "tip_roll": "roll_deg"}
        if column in cart:
            if arm is None:
                raise ValueError("a Cartesian cell needs the arm's kinematics (arm=TeachMover)")
            return self.set_pose(index, arm, **{cart[column]: float(value)})
        raise ValueError(f"no grid column {column!r}")

    def rename(self, name: str) -> Change | None:
        return self.apply(replace(self.program, name=name), "rename the program")

    def set_description(self, text: str) -> Change | None:
        return self.apply(replace(self.program, description=text), "set the description")

    def set_default_speed(self, speed: int) -> Change | None:
        return self.apply(
            replace(self.program, default_speed=int(speed)), f"set the default speed to {speed}"
        )

    def replace_program(self, program: Program, label: str) -> Change | None:
        """Replace the whole program as one undoable edit (e.g. recovered work)."""
        return self.apply(program, label, 0, 0)
