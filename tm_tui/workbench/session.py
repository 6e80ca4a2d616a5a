"""The live session: the one source of truth the panes observe. Plain Python, no Textual.

It holds the model arm (joints in radians, grip in mm), the target and whether it can be
reached, the IK branch in use, the jog step, the live-link flag, the connection and the arm's
actual pose (drawn as a ghost), and the waypoints recorded so far.

One keyboard jog, arrow by arrow (each is one call; the file it happens in on the right):

    key: Textual hands it on in the order typed                     ui/keys.py
    -> CommandPane.action_jog_axis (or action_jog on the selected row)
                                                                    ui/command/pane.py
    -> Session.jog_axis -> set_target (core IK, each solution
       safety-checked) -> _accept -> _flush                         workbench/session.py
    -> the app's one observer publishes session_changed; each widget's
       on_session_change callback runs at once: the views redraw    ui/widgets/session_signal.py
    -> if live-linked: ArmController.move                           workbench/controller.py
    -> ArmLane.submit(key="move"): a waiting move is replaced, so a burst
       of jogs ends at the newest target; one job at a time, on a worker
                                                                    workbench/lane.py
    -> ArmOperations.move_to: read the counters, check the path, one
       @STEP in flight -> reply                                     protocol/operations.py
    -> ArmController._actual: an ArmMoved event to its sink         workbench/controller.py
    -> TmTuiApp.deliver: posted as the ArmMoved message             ui/app.py, ui/arm_messages.py
    -> TmTuiApp._arm_moved (@on, UI thread) -> ArmMoved.apply       ui/app.py, workbench/events.py
    -> Session.set_actual (the ghost) -> _flush -> the views redraw
                                                                    workbench/session.py

Observers are plain callables ``fn(topics: frozenset[str])``; they run on the thread that
changed the session. Every method here is meant for the UI thread: the arm controller's worker
never calls one. It hands typed events (``events.py``) to the sink it was given, the app's
``deliver``, which posts each as a Textual message rather than blocking in
``call_from_thread``; the app applies it on the UI thread, so observers never run on a worker.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from enum import StrEnum
from typing import TYPE_CHECKING, Protocol

from tm_tui.core.arm import ArmProfile, default_profile
from tm_tui.core.errors import UnreachableError
from tm_tui.core.program import Waypoint  # the program model's row: q_deg, grip_mm, speed, note
from tm_tui.core.teachmover import Pose, TeachMover
from tm_tui.workbench.message_log import MessageLog

if TYPE_CHECKING:
    from collections.abc import Iterable
    from pathlib import Path

    from tm_tui.core.journal import Journal
    from tm_tui.core.program import Program, ProgramEditor

# topics observers hear about
POSE = "pose"  # model joints / grip changed
TARGET = "target"  # target or its status changed
SETTINGS = "settings"  # step size, IK branch preference, live link, display options
CONNECTION = "connection"  # connection kind / arm state / its message
ACTUAL = "actual"  # the arm's actual pose (ghost)
WAYPOINTS = "waypoints"  # the open program: its rows, file, saved state
STOP = "stop"  # Esc: the emergency stop (animations and runs end)
MESSAGE = "message"  # the latest status line for the user

AXES = ("x", "y", "z", "pitch", "roll")
AXIS_UNITS = {"x": "mm", "y": "mm", "z": "mm", "pitch": "deg", "roll": "deg"}
GRIP = 5  # jog_joint index of the gripper (after the five joints)


@dataclass(frozen=True)
class StepSize:
    name: str
    mm: float  # Cartesian and grip step
    deg: float  # joint, pitch and roll step


STEP_SIZES = (
    StepSize("fine", 0.5, 0.5),
    StepSize("medium", 2.0, 2.0),
    StepSize("coarse", 10.0, 10.0),
)


class TargetStatus(StrEnum):
    OK = "ok"
    UNREACHABLE = "unreachable"  # too far, too close, below the table: yellow X
    LIMIT = "limit"  # only outside a joint's range: yellow X
    COLLISION = "collision"  # the arm would hit the table, its base or itself: red X

    @property
    def style(self) -> str:
        return {"ok": "green", "unreachable": "yellow", "limit": "yellow", "collision": "red"}[
            self.value
        ]


@dataclass(frozen=True)
class Target:
    """Where the user asked the tip to be (mm, deg), and whether the model could follow."""

    x: float
    y: float
    z: float
    pitch: float  # to ground, degrees
    roll: float  # degrees
    status: TargetStatus = TargetStatus.OK
    reason: str = ""

    @property
    def xyz(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.z)

    @property
    def values(self) -> tuple[float, float, float, float, float]:
        return (self.x, self.y, self.z, self.pitch, self.roll)

    @property
    def ok(self) -> bool:
        return self.status is TargetStatus.OK


# what to do about "no arm connected": said first, as a one-line message cuts the rest off
PICK_PORT = "F5 then Ctrl+O picks a port"


class ArmState(StrEnum):
    OFFLINE = "offline"  # no arm connected
    CONNECTING = "connecting"
    IDLE = "idle"
    MOVING = "moving"
    ERROR = "error"


@dataclass(frozen=True)
class Connection:
    kind: str = "none"  # "virtual", "port" or "none"
    device: str = ""  # pty path or port name
    state: ArmState = ArmState.OFFLINE
    message: str = ""
    guard: str = ""  # a tm-tui guard's status in a few words ("guarded, held by you"), if any

    @property
    def label(self) -> str:
        if self.kind == "virtual":
            return "virtual arm"
        if self.kind == "port":
            return self.device
        return "no arm"

    @property
    def connected(self) -> bool:
        return self.state in (ArmState.IDLE, ArmState.MOVING)


@dataclass(frozen=True)
class Message:
    text: str
    level: str = "info"  # info, warning, error


@dataclass(frozen=True)
class SafetyVerdict:
    kind: str  # ok, limit, collision
    message: str = ""


SafetyCheck = Callable[[ArmProfile, Sequence[float], float], SafetyVerdict]


class ArmPort(Protocol):
    """What the session needs from the arm controller (it runs each on its worker)."""

    def move(self, q_deg: Sequence[float], grip_mm: float) -> None: ...
    def implement(self, q_deg: Sequence[float], grip_mm: float) -> None: ...
    def read(self, adopt: bool) -> None: ...
    def stop(self) -> None: ...
    def moving(self) -> bool: ...


def _default_check(profile: ArmProfile, q_deg: Sequence[float], grip_mm: float) -> SafetyVerdict:
    # imported at the first check, not with the session: the app's first frame makes no
    # move, and the safety model is a sizeable module to load on a slow classroom PC
    from tm_tui.core.safety import check_pose

    return check_pose(profile, q_deg, grip_mm)  # its SafetyResult has the same kind / message


Observer = Callable[[frozenset[str]], None]


class Session:
    """The model arm and everything the panes show about it."""

    def __init__(self, profile: ArmProfile | None = None, *, check: SafetyCheck | None = None):
        self.profile = profile or default_profile()
        self.arm = TeachMover(self.profile)
        self._check = check or _default_check
        self._observers: list[Observer] = []
        self._pending: set[str] = set()
        self._hold = 0
        self._q: tuple[float, ...] = tuple(math.radians(v) for v in self.profile.home_deg)
        self._grip = self.profile.grip.min_mm
        self._branch = "elbow up"
        self._step_index = 0
        self._live_link = False
        self._triads = False
        # the tip's path in the views (ui/widgets/tip_path.py): off, move or program; the
        # joint curve and the line side by side; the Waypoints grid's selected row
        self.tip_path = "off"
        self.tip_compare = False
        self.path_row = 0
        self._connection = Connection()
        self._actual: tuple[tuple[float, ...], float] | None = None  # (q_deg, grip_mm)
        self._program: ProgramEditor | None = None  # made on first use (waypoints section)
        self._journal: Journal | None = None
        self._message = Message("")
        self.messages = MessageLog()  # every message in full, for the message history
        self._port: ArmPort | None = None
        self.speed = self.profile.speed.default
        self._target = self._target_at_pose()

    # --- observing -----------------------------------------------------------------------------

    def subscribe(self, fn: Observer) -> Callable[[], None]:
        """Call ``fn(topics)`` after every change; returns a function that unsubscribes."""
        self._observers.append(fn)
        return lambda: self._observers.remove(fn) if fn in self._observers else None

    def _changed(self, *topics: str) -> None:
        self._pending.update(topics)
        if not self._hold:
            self._flush()

    def _flush(self) -> None:
        if not self._pending:
            return
        topics = frozenset(self._pending)
        self._pending.clear()
        for fn in list(self._observers):
            fn(topics)

    class _Batch:
        def __init__(self, session: Session):
            self.s = session

        def __enter__(self):
            self.s._hold += 1

        def __exit__(self, *exc):
            self.s._hold -= 1
            if not self.s._hold:
                self.s._flush()

    def batch(self) -> Session._Batch:
        """``with session.batch():`` many changes, one notification."""
        return Session._Batch(self)

    # --- state (read-only views) ---------------------------------------------------------------

    @property
    def q(self) -> tuple[float, ...]:
        """Model joints, radians."""
        return self._q

    @property
    def q_deg(self) -> tuple[float, ...]:
        return tuple(math.degrees(v) for v in self._q)

    @property
    def grip_mm(self) -> float:
        return self._grip

    @property
    def pose(self) -> Pose:
        return self.arm.pose(self._q)

    @property
    def target(self) -> Target:
        return self._target

    @property
    def branch(self) -> str:
        return self._branch

    @property
    def step(self) -> StepSize:
        return STEP_SIZES[self._step_index]

    @property
    def live_link(self) -> bool:
        return self._live_link

    @property
    def triads(self) -> bool:
        return self._triads

    @property
    def connection(self) -> Connection:
        return self._connection

    @property
    def actual(self) -> tuple[tuple[float, ...], float] | None:
        """The arm's actual joints (deg) and grip (mm) from its last reply, or None."""
        return self._actual

    @property
    def ghost_differs(self) -> bool:
        """True when the arm is known to stand somewhere else than the model shows."""
        if self._actual is None:
            return False
        q_deg, grip = self._actual
        dq = max(abs(a - b) for a, b in zip(q_deg, self.q_deg, strict=True))
        return dq > 0.25 or abs(grip - self._grip) > 0.5

    @property
    def message(self) -> Message:
        return self._message

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.arm.joint_names

    def joint_limits_deg(self, i: int) -> tuple[float, float]:
        if i == GRIP:
            return self.profile.grip.min_mm, self.profile.grip.max_mm
        spec = self.profile.joints[i]
        return spec.min_deg, spec.max_deg

    # --- messages ------------------------------------------------------------------------------

    def say(self, text: str, level: str = "info") -> None:
        self._message = Message(text, level)
        self.messages.add(text, level)
        self._changed(MESSAGE)

    # --- jogging -------------------------------------------------------------------------------

    def jog_joint(self, i: int, delta: float) -> bool:
        """Move joint ``i`` (0-4, degrees) or the grip (``GRIP``, mm) by ``delta``.

        A joint stops at its limit (a jog past it ends on it); pushing further says so. A pose
        that would collide is refused: the model stays put and the target shows a red X.
        """
        if i == GRIP:
            return self.set_grip(self._grip + delta)
        lo, hi = self.joint_limits_deg(i)
        q = list(self.q_deg)
        new = min(max(q[i] + delta, lo), hi)
        if abs(new - q[i]) < 1e-9:
            name = self.joint_names[i]
            at = hi if delta > 0 else lo
            self._reject(self.pose, TargetStatus.LIMIT, f"{name} is at its limit ({at:g} deg)")
            return False
        q[i] = new
        return self._accept(q, self._grip, None)

    def jog_axis(self, axis: str, delta: float) -> bool:
        """Move the target along x, y, z (mm) or turn its pitch or roll (deg) by ``delta``.

        The jog starts from the target, not the model, so a target that went out of reach can
        be walked back in.
        """
        values = list(self._target.values)
        values[AXES.index(axis)] += delta
        return self.set_target(*values)

    def set_target(
        self,
        x: float,
        y: float,
        z: float,
        pitch: float | None = None,
        roll: float | None = None,
        *,
        grip_mm: float | None = None,
    ) -> bool:
        """Aim the tip at (x, y, z) mm with pitch to ground and roll (deg), and the grip at
        ``grip_mm`` (None: as it is); True if the model arm could follow (else it stays at its
        last valid pose and the target says why)."""
        pitch = self._target.pitch if pitch is None else pitch
        roll = self._target.roll if roll is None else roll
        grip = self._grip if grip_mm is None else grip_mm
        want = Target(x, y, z, pitch, roll)
        try:
            solutions = self.arm.ik(x, y, z, math.radians(pitch), math.radians(roll), self._q)
        except UnreachableError as exc:
            status = TargetStatus.LIMIT if exc.reason == "joint_limit" else TargetStatus.UNREACHABLE
            return self._reject(want, status, str(exc))
        # keep the branch in use when it still reaches; otherwise the closest configuration
        solutions.sort(key=lambda s: s.branch != self._branch)
        verdict = None
        for sol in solutions:
            q_deg = [math.degrees(v) for v in sol.q]
            verdict = self._check(self.profile, q_deg, grip)
            if verdict.kind == "ok":
                return self._accept(q_deg, grip, sol.branch, target=want)
        assert verdict is not None
        status = TargetStatus.COLLISION if verdict.kind == "collision" else TargetStatus.LIMIT
        return self._reject(want, status, verdict.message)

    def go_to_typed(self, text: str) -> bool:
        """A target typed on one line (``x=300 z=100 pitch=-90``, ``q2=30 grip=25``): what is
        not typed stays as it is (Cartesian: the target's, joints: the model's). It goes
        through the same IK, limits and safety check as a jog; True if the model follows.
        A line that cannot be read changes nothing and says which word is wrong."""
        from tm_tui.core.typed_target import TargetSyntaxError, parse_target

        try:
            typed = parse_target(text)
        except TargetSyntaxError as exc:
            self.say(f"not a target: {exc}", "warning")
            return False
        grip = typed.grip_mm
        if grip is not None:
            lo, hi = self.joint_limits_deg(GRIP)
            if not lo - 1e-6 <= grip <= hi + 1e-6:
                why = f"grip would be {grip:g} mm, outside its range {lo:g}..{hi:g} mm"
                return self._reject(self.pose, TargetStatus.LIMIT, why)
        if typed.kind == "cartesian":
            values = dict(zip(AXES, self._target.values, strict=True)) | typed.cartesian
            ok = self.set_target(*(values[a] for a in AXES), grip_mm=grip)
        else:
            q = list(self.q_deg)
            for i, value in typed.joints.items():
                q[i] = value
            ok = self.set_joints(q, grip)
        if ok:
            self.say(f"went to the typed target: {text.strip()}")
        return ok

    def set_target_in_view(self, kind: str, u: float, v: float) -> bool:
        """A click in a view: set the two coordinates of that view's plane, keep the third."""
        t = self._target
        if kind == "top":
            return self.set_target(u, v, t.z)
        if kind == "front":
            return self.set_target(u, t.y, v)
        if kind == "lateral":
            h = self._q[0]
            return self.set_target(u * math.cos(h), u * math.sin(h), v)
        return False

    def set_grip(self, grip_mm: float) -> bool:
        lo, hi = self.joint_limits_deg(GRIP)
        new = min(max(grip_mm, lo), hi)
        if abs(new - self._grip) < 1e-9:
            edge = "closed" if grip_mm < lo else "fully open"
            if lo <= grip_mm <= hi:
                return True
            self.say(f"the gripper is {edge} ({new:g} mm)", "warning")
            return False
        return self._accept(self.q_deg, new, self._branch, target=self._target_keep_values())

    def set_joints(self, q_deg: Sequence[float], grip_mm: float | None = None) -> bool:
        """Put the model at joints (deg) and grip (mm), e.g. from a waypoint or the arm."""
        grip = self._grip if grip_mm is None else grip_mm
        for i, value in enumerate(q_deg):
            lo, hi = self.joint_limits_deg(i)
            if not lo - 1e-6 <= value <= hi + 1e-6:
                name = self.joint_names[i]
                self._reject(
                    self.arm.pose([math.radians(v) for v in q_deg]),
                    TargetStatus.LIMIT,
                    f"{name} would be {value:.1f} deg, outside its range {lo:g}..{hi:g} deg",
                )
                return False
        return self._accept(list(q_deg), grip, None)

    def home(self) -> bool:
        """The report's Home button: every joint 0, gripper closed."""
        ok = self.set_joints(self.profile.home_deg, self.profile.grip.min_mm)
        if ok:
            self.say("home: every joint at 0, gripper closed")
        return ok

    # --- the two outcomes of every change ------------------------------------------------------

    def _accept(
        self,
        q_deg: Sequence[float],
        grip: float,
        branch: str | None,
        *,
        target: Target | None = None,
    ) -> bool:
        """Safety-check a pose; take it (and tell the observers and the live link) or refuse."""
        verdict = self._check(self.profile, q_deg, grip)
        if verdict.kind != "ok":
            status = TargetStatus.COLLISION if verdict.kind == "collision" else TargetStatus.LIMIT
            pose = target or self.arm.pose([math.radians(v) for v in q_deg])
            return self._reject(pose, status, verdict.message)
        with self.batch():
            self._q = tuple(math.radians(v) for v in q_deg)
            self._grip = float(grip)
            self._branch = branch or self._branch_of(self._q)
            self._target = target if target is not None else self._target_at_pose()
            if self._message.level != "info" and self._message.text:
                self._message = Message("")
                self._pending.add(MESSAGE)
            self._changed(POSE, TARGET)
        if self._live_link and self._port is not None:
            self._port.move(self.q_deg, self._grip)
        return True

    def _reject(self, where: Pose | Target, status: TargetStatus, reason: str) -> bool:
        if isinstance(where, Pose):
            p = where
            where = Target(p.x, p.y, p.z, math.degrees(p.pitch), math.degrees(p.roll))
        self._target = replace(where, status=status, reason=reason)
        with self.batch():
            self._changed(TARGET)
            self.say(reason, "error" if status is TargetStatus.COLLISION else "warning")
        return False

    def _target_at_pose(self) -> Target:
        p = self.pose
        return Target(p.x, p.y, p.z, math.degrees(p.pitch), math.degrees(p.roll))

    def _target_keep_values(self) -> Target:
        return replace(self._target, status=TargetStatus.OK, reason="")

    def _branch_of(self, q: Sequence[float]) -> str:
        """Name the IK branch that configuration q belongs to."""
        p = self.arm.pose(q)
        try:
            sols = self.arm.ik(p.x, p.y, p.z, p.pitch, p.roll, current=q)
        except UnreachableError:
            return self._branch
        return sols[0].branch if sols else self._branch

    # --- settings ------------------------------------------------------------------------------

    def cycle_step(self) -> StepSize:
        self._step_index = (self._step_index + 1) % len(STEP_SIZES)
        self._changed(SETTINGS)
        return self.step

    def set_step(self, name: str) -> None:
        self._step_index = [s.name for s in STEP_SIZES].index(name)
        self._changed(SETTINGS)

    def branches(self) -> list[str]:
        """The IK branches that reach the current target without collision."""
        t = self._target
        try:
            sols = self.arm.ik(t.x, t.y, t.z, math.radians(t.pitch), math.radians(t.roll), self._q)
        except UnreachableError:
            return []
        out = []
        for s in sols:
            if self._check(self.profile, s.q_deg, self._grip).kind == "ok" and s.branch not in out:
                out.append(s.branch)
        return out

    def cycle_branch(self) -> str:
        """Switch to the next IK branch reaching the same target (if there is one)."""
        names = self.branches()
        if len(names) < 2:
            only = names[0] if names else self._branch
            self.say(f"only one IK branch reaches this target ({only})")
            return self._branch
        i = names.index(self._branch) if self._branch in names else -1
        self._branch = names[(i + 1) % len(names)]
        t = self._target
        self.set_target(t.x, t.y, t.z, t.pitch, t.roll)
        self.say(f"IK branch: {self._branch}")
        self._changed(SETTINGS)
        return self._branch

    def toggle_triads(self) -> bool:
        self._triads = not self._triads
        self._changed(SETTINGS)
        return self._triads

    def cycle_tip_path(self) -> str:
        """The tip's path in every view: off -> the selected move -> the whole program."""
        modes = ("off", "move", "program")
        self.tip_path = modes[(modes.index(self.tip_path) + 1) % len(modes)]
        words = {
            "off": "off",
            "move": "the move to the selected waypoint",
            "program": "every move of the program",
        }
        self.say(f"tip path: {words[self.tip_path]}")
        self._changed(SETTINGS)
        return self.tip_path

    def toggle_tip_compare(self) -> bool:
        """Show the joint-move curve and the straight line of the selected move together."""
        self.tip_compare = not self.tip_compare
        self.say(
            "comparing the joint curve (magenta) with the straight line (green) into the "
            "selected waypoint"
            if self.tip_compare
            else "comparison off"
        )
        self._changed(SETTINGS)
        return self.tip_compare

    def select_path_row(self, row: int) -> None:
        """The Waypoints grid's selected row: the move whose tip path the views show."""
        if row != self.path_row:
            self.path_row = row
            if self.tip_path == "move" or self.tip_compare:  # redraw only when it shows
                self._changed(SETTINGS)

    # --- the program (waypoints) ---------------------------------------------------------------
    #
    # The session owns the open program: a core ``ProgramEditor`` (every edit validated and
    # undoable) and its ``Journal`` (every edit fsynced to disk, so a crash loses nothing). The
    # Command pane's ``r`` and the Waypoints grid edit the same editor; observers hear WAYPOINTS.

    @property
    def editor(self) -> ProgramEditor:
        """The open program's editor (an untitled program holding home until one is opened)."""
        if self._program is None:
            from tm_tui.core.program import ProgramEditor

            self.use_editor(ProgramEditor.untitled(self.profile))
        assert self._program is not None
        return self._program

    @property
    def program(self) -> Program:
        return self.editor.program

    @property
    def journal(self) -> Journal | None:
        return self._journal

    @property
    def waypoints(self) -> tuple[Waypoint, ...]:
        """The positions after waypoint 1 (home), in order: what ``run_sequence`` takes (it
        goes home first by itself)."""
        return self.program.waypoints[1:]

    def unsaved_changes(self) -> bool:
        """True when closing the program would lose edits: it differs from its file, or (never
        saved) from a new program."""
        editor = self._program
        if editor is None:
            return False
        if editor.path is None and editor.saved_program is None:
            from tm_tui.core.program import Program

            return editor.program != Program.new(self.profile, editor.program.name)
        return editor.dirty

    def use_editor(self, editor: ProgramEditor, journal: Journal | None = None) -> None:
        """Make ``editor`` the open program, journaled (by ``journal``, already attached, or a
        new one). The previous program's journal is released first: see ``end_program``."""
        from tm_tui.core.journal import Journal

        self.end_program()
        self._program = editor
        if journal is None:
            journal = Journal(editor.path)
            journal.attach(editor, on_problem=lambda text: self.say(text, "warning"))
        self._journal = journal
        editor.subscribe(self._program_changed)
        self._changed(WAYPOINTS)

    def _program_changed(self, kind: str, change, program) -> None:
        if self._journal is not None and self._journal.problem and kind != "saved":
            self.say(self._journal.problem, "warning")
        self._changed(WAYPOINTS)

    def end_program(self, keep_unsaved: bool = True) -> None:
        """Close the open program's journal: kept for recovery when the program has unsaved
        changes and ``keep_unsaved``, removed otherwise (the changes are then thrown away)."""
        editor, journal = self._program, self._journal
        self._program = self._journal = None
        if journal is not None:
            if editor is not None and editor.dirty and keep_unsaved:
                journal.close()
            else:
                journal.discard()

    def new_program(self, name: str = "untitled") -> None:
        from tm_tui.core.program import ProgramEditor

        self.use_editor(ProgramEditor.untitled(self.profile, name))
        self.say("a new program: waypoint 1 is home")

    def open_program(self, path: str | Path) -> None:
        """Open a program file; raises ``ProgramFileError`` (the file, line and key) and keeps
        the open program when it cannot."""
        from tm_tui.core.program import ProgramEditor

        editor = ProgramEditor.open(path, self.profile)
        self.use_editor(editor)
        n = len(editor.program.waypoints)
        self.say(f"opened {editor.path} ({n} waypoint{'s' * (n != 1)})")

    def save_program(self, path: str | Path | None = None, *, replace: bool = False) -> Path:
        """Save atomically (to ``path`` or the program's file); the journal then goes. Raises
        ``ProgramEditError`` (no file yet, an invalid program), ``StaleFileError`` (the file
        changed on disk since this session read or wrote it, or ``path`` exists: ``replace``
        overwrites it anyway) or ``OSError``, and writes nothing then."""
        target = self.editor.save(path, replace=replace)
        self.say(f"saved {target}")
        return target

    def reload_program(self) -> Path:
        """Open the program's file again as it is on disk now. This session's version stays in
        its journal, released (not deleted), so the start-up offer and ``tm-tui recover`` give
        it back. Raises ``ProgramFileError``, or ``JournalError`` when that version cannot be
        kept; the open program is unchanged then."""
        from tm_tui.core.program import ProgramEditError, ProgramEditor

        editor, journal = self.editor, self._journal
        if editor.path is None:
            raise ProgramEditError("this program has no file to reload")
        fresh = ProgramEditor.open(editor.path, self.profile)
        if journal is not None:
            if journal.path is None:  # nothing journaled since the last save: keep it now
                journal.record(editor.program, "kept when the file changed on disk")
            journal.close()
        self._program = self._journal = None
        self.use_editor(fresh)
        self.say(
            f"reloaded {fresh.path} as it is on disk; your version is kept for recovery "
            "(tm-tui recover, or the offer at the next start)"
        )
        return fresh.path

    def record_waypoint(self, note: str = "") -> Waypoint:
        """Append the model's current pose to the program (the report's Set Waypoint)."""
        from tm_tui.core.program import ProgramEditError

        wp = Waypoint(tuple(self.q_deg), self._grip, None, note)
        with self.batch():
            try:
                self.editor.add(wp)
            except ProgramEditError as exc:
                self.say(f"not recorded: {exc}", "warning")
            else:
                self.say(f"recorded waypoint {len(self.program.waypoints)}")
        return wp

    def set_waypoints(self, waypoints: Iterable[Waypoint]) -> None:
        """Replace every position after home, as one undoable edit."""
        program = self.program.with_waypoints([self.program.waypoints[0], *waypoints])
        self.editor.replace_program(program, "replace the waypoints")

    def preview_pose(self, q_deg: Sequence[float], grip_mm: float) -> None:
        """Show a pose on the model without checking or sending it (an animation of a checked
        program): the views follow, the arm does not, even with the live link on."""
        with self.batch():
            self._q = tuple(math.radians(v) for v in q_deg)
            self._grip = float(grip_mm)
            self._branch = self._branch_of(self._q)
            self._target = self._target_at_pose()
            self._changed(POSE, TARGET)

    # --- the arm -------------------------------------------------------------------------------

    def attach(self, port: ArmPort | None) -> None:
        """Connect the session to an arm controller (None: none)."""
        self._port = port

    def set_connection(self, connection: Connection) -> None:
        """From the controller: connection kind, arm state and message."""
        self._connection = connection
        if not connection.connected and self._live_link:
            self._live_link = False
            self._pending.add(SETTINGS)
        self._changed(CONNECTION)

    def set_arm_state(
        self, state: ArmState, message: str | None = None, guard: str | None = None
    ) -> None:
        c = self._connection
        self.set_connection(
            replace(
                c,
                state=state,
                message=c.message if message is None else message,
                guard=c.guard if guard is None else guard,
            )
        )

    def set_actual(self, q_deg: Sequence[float] | None, grip_mm: float = 0.0) -> None:
        """From the controller: where the arm actually is (its last reply)."""
        self._actual = None if q_deg is None else (tuple(float(v) for v in q_deg), float(grip_mm))
        self._changed(ACTUAL)

    def _need_arm(self, what: str) -> bool:
        if self._port is None or not self._connection.connected:
            self.say(
                f"cannot {what}: no arm connected, {PICK_PORT} "
                f"({self._connection.message or 'offline'})",
                "warning",
            )
            return False
        return True

    def set_live_link(self, on: bool) -> bool:
        """Live link: every accepted jog is sent to the arm (newest pose wins, one in flight).

        Turning it on first sends the model's pose, so the arm and the screen agree from then on.
        """
        if on and not self._need_arm("turn on the live link"):
            return False
        self._live_link = on
        with self.batch():
            self._changed(SETTINGS)
            self.say("live link on: the arm follows every jog" if on else "live link off")
        if on and self._port is not None:
            self._port.move(self.q_deg, self._grip)
        return True

    def toggle_live_link(self) -> bool:
        self.set_live_link(not self._live_link)
        return self._live_link

    def implement(self) -> bool:
        """Move the arm to the model's pose (read actual, check the path, move)."""
        if not self._need_arm("implement the pose"):
            return False
        assert self._port is not None
        self._port.implement(self.q_deg, self._grip)
        if self._target.ok:
            self.say("implementing the current pose on the arm")
        else:  # one message: a second would hide this one
            self.say(
                "implementing the last valid pose on the arm (the target is not valid)", "warning"
            )
        return True

    def read_from_arm(self) -> bool:
        """Set the model to the arm's actual pose (poses taught with the pendant)."""
        if not self._need_arm("read the arm"):
            return False
        assert self._port is not None
        self._port.read(adopt=True)
        return True

    def adopt_actual(self) -> bool:
        """From the controller after a read: the model takes the arm's actual pose."""
        if self._actual is None:
            return False
        q_deg, grip = self._actual
        ok = self.set_joints(q_deg, grip)
        if ok:
            self.say("the model now shows the arm's actual pose")
        return ok

    def anything_moving(self) -> bool:
        """Is the arm moving, or a move or a run queued for it (what Esc stops)?"""
        if self._connection.state is ArmState.MOVING:
            return True
        return self._port is not None and self._port.moving()

    def emergency_stop(self) -> None:
        """Stop everything now: drop waiting moves, end sequences, live link off. The arm
        stays where it is."""
        with self.batch():
            if self._live_link:
                self._live_link = False
                self._changed(SETTINGS)
            if self._port is not None:
                self._port.stop()
            self._pending.add(STOP)
            self.say(
                "STOPPED: waiting moves dropped, live link off; the arm stays where it is", "error"
            )
