"""Hand-typed commands: what the serial console runs on the controller's lane. No Textual.

``execute(ops, command)`` carries out one parsed command line through ``ArmOperations``, so it
gets the same timeouts and bookkeeping as the rest of the app (the symbol after @ARM, the
character delay after @DELAY). Commands that move the arm are checked like any other move, from
counters read first:

- @STEP: the target is the counters read plus the typed relative counts (the ops' safety hook);
- @RUN: every stored step, from where the arm stands (``ArmOperations.run_stored``);
- @CLOSE: a full close (``ArmOperations.close_gripper``);
- @QWRITE: the stored step itself (a MOVE step's target must be in range and clear of the
  table and the arm), since MODE+RUN on the pendant plays it with no check of ours; a step with
  any other opcode cannot be checked at all (MOVE is the only documented one), so it is held
  back like a refused move.

@RESET does not move the arm, but away from home it is as dangerous: it zeroes the counters
where the arm stands, and every later check takes that pose as home. So the counters are read
first, and away from home the reset is held back like a refused move until the user confirms.

A refused move comes back as ``Blocked`` (nothing was sent). If the user confirms an override,
``execute_override`` sends the exact line, but only if the check still fails the same way from
where the arm stands now (for @STEP: from the very same counters, since the move is relative);
otherwise it raises ``StaleCheckError`` and the user checks again.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from tm_tui.core.errors import CollisionError, JointLimitError, StepRangeError, TmTuiError
from tm_tui.protocol import commands as cmd
from tm_tui.protocol.commands import CommandLine, QWriteRecord
from tm_tui.protocol.errors import CommandError, ProgramMemoryError
from tm_tui.protocol.operations import (
    STATUS_BYTES,
    ArmOperations,
    ArmPosition,
    check_stored_speeds,
)

SAFETY_ERRORS = (CollisionError, JointLimitError, StepRangeError)


class StaleCheckError(TmTuiError):
    """The arm (or its program) changed between the refused check and the override."""


class UncheckedOpcodeError(TmTuiError):
    """A typed @QWRITE step whose opcode is not MOVE: nothing tm-tui knows can check it."""


@dataclass(frozen=True)
class Done:
    """A command carried out; ``position`` is where the arm is afterwards, when known."""

    command: CommandLine
    position: ArmPosition | None = None
    program: tuple[QWriteRecord, ...] | None = None  # what @QDUMP read
    overridden: bool = False


@dataclass(frozen=True)
class Blocked:
    """A move the safety check refused; nothing was sent."""

    command: CommandLine
    reason: str  # the check's words
    kind: str  # "collision", "limit", "reset" (away from home) or "opcode" (not a MOVE step)
    move: str  # which move: "the move", "stored step 3", "closing the gripper"
    start: tuple[int, ...] | None = None  # the counters it was checked from (@STEP, @RESET)
    target: tuple[int, ...] | None = None  # where a @STEP would end
    overridable: bool = True  # False: a counter would overflow; no confirmation helps

    @property
    def signature(self) -> tuple[str, str, str]:
        return (self.move, self.kind, self.reason)


def _blocked(command: CommandLine, exc: TmTuiError, move: str, **kw) -> Blocked:
    result = getattr(exc, "result", None)
    default = "collision" if isinstance(exc, CollisionError) else "limit"
    if isinstance(exc, UncheckedOpcodeError):
        default = "opcode"
    kind = getattr(result, "kind", default)
    reason = getattr(result, "message", None) or str(exc).split("\n")[0]
    overridable = getattr(result, "reason", "") != "step_range" and not (
        isinstance(exc, StepRangeError) and result is None
    )
    return Blocked(command, reason, kind, move, overridable=overridable, **kw)


def check_speed(ops: ArmOperations, command: CommandLine, speed: int | None = None) -> None:
    """A typed @STEP's (or @QWRITE's) speed must be in the profile's usable range (it is
    never clamped)."""
    sm = ops.profile.speed
    speed = command.speed if speed is None else speed
    if not sm.min <= speed <= sm.max:
        raise CommandError(
            f"speed {speed} is outside this arm's usable range {sm.min}..{sm.max} "
            f"(speed.min/max in the profile); nothing was sent"
        )


def _step_target(here: Sequence[int], rel: Sequence[int]) -> tuple[int, ...]:
    return tuple(int(h) + int(r) for h, r in zip(here, rel, strict=True))


def _check_symbol(ops: ArmOperations, command: CommandLine) -> None:
    """Refuse a line for another arm on the chain: its check would read this one."""
    if command.symbol != ops.symbol:
        raise CommandError(
            f"{command.text!r} is for the arm answering {command.symbol!r}, but tm-tui talks to "
            f"the arm answering {ops.symbol!r}; choose that arm first (or type the line with "
            f"{ops.symbol})"
        )


def execute(ops: ArmOperations, command: CommandLine) -> Done | Blocked:
    """Carry out one hand-typed command (blocking: call it on the lane)."""
    _check_symbol(ops, command)
    w = command.word
    if w == cmd.STEP:
        check_speed(ops, command)
        here = ops.read_position()
        target = _step_target(here.steps, command.rel_steps)
        try:
            pos = ops.move_steps(target, command.speed, out=command.out, start=here.steps)
        except SAFETY_ERRORS as exc:  # raised by the check, before any byte of the @STEP
            return _blocked(command, exc, "the move", start=here.steps, target=target)
        return Done(command, pos)
    if w == cmd.RUN:
        try:
            return Done(command, ops.run_stored())
        except SAFETY_ERRORS as exc:
            return _blocked(command, exc, getattr(exc, "move", "the program"))
    if w == cmd.CLOSE:
        try:
            return Done(command, ops.close_gripper().position)
        except SAFETY_ERRORS as exc:
            return _blocked(command, exc, getattr(exc, "move", "closing the gripper"))
    if w == cmd.READ:
        return Done(command, ops.read_position())
    if w == cmd.QDUMP:
        return Done(command, program=tuple(ops.read_program()))
    if w == cmd.RESET:
        here = ops.read_position()
        if any(here.steps):
            return _reset_away_from_home(command, here.steps)
        ops.zero_here()
        return Done(command, ops.position_of((0,) * 6))
    if w == cmd.SET:
        ops.hand_to_pendant()
    elif w == cmd.ARM:
        ops.set_symbol(command.new_symbol)
    elif w == cmd.DELAY:
        ops.set_char_delay(command.args[0])
    elif w == cmd.QWRITE:
        refusal = _qwrite_refusal(ops, command)
        if refusal is not None:
            return _blocked(command, refusal[1], refusal[0])
        line = command.encode()
        ops.link.transact(line, expect_lines=1, timeout=ops.timeout(line, STATUS_BYTES))
    else:  # pragma: no cover - parse_command knows only the ten words
        raise CommandError(f"unknown command {w}")
    return Done(command)


RESET_HAZARD = (
    "@RESET zeroes the counters here and cuts motor current: every later check will take "
    "this pose as home (calibrate at home: pose the arm there with the pendant first)"
)


def _reset_away_from_home(command: CommandLine, here: Sequence[int]) -> Blocked:
    return Blocked(command, RESET_HAZARD, "reset", "the arm is not at home", start=tuple(here))


def _qwrite_refusal(ops: ArmOperations, command: CommandLine) -> tuple[str, TmTuiError] | None:
    """Why a typed @QWRITE's step is unsafe to store (None: it is a safe MOVE step).
    The moves between stored steps depend on the rest of memory; @RUN checks those."""
    record = QWriteRecord.from_words(command.args)
    if record.opcode != cmd.OPCODE_MOVE:
        return f"stored step {record.step}", UncheckedOpcodeError(
            f"opcode {record.opcode} is not MOVE ({cmd.OPCODE_MOVE}), the only documented "
            f"one: what the arm does with it is unknown, so tm-tui cannot check it"
        )
    check_speed(ops, command, record.speed)
    pose = tuple(record.positions)
    return _first_refusal(ops, [pose, pose], [f"stored step {record.step}"], from_actual=False)


def _first_refusal(
    ops: ArmOperations,
    chain: Sequence[Sequence[int]],
    names: Sequence[str],
    *,
    from_actual: bool = True,
) -> tuple[str, TmTuiError] | None:
    for i, name in enumerate(names):
        try:  # the first move starts where the arm stands; later ones at planned steps
            ops.check(tuple(chain[i]), tuple(chain[i + 1]), from_actual=from_actual and i == 0)
        except SAFETY_ERRORS as exc:
            return name, exc
    return None


def execute_override(ops: ArmOperations, blocked: Blocked) -> Done:
    """Send a refused move after the user confirmed it (blocking: call it on the lane).

    The arm is read again first: the line goes out only if the check fails exactly as the
    user was shown (or no longer fails); otherwise ``StaleCheckError``, and nothing is sent.
    """
    if not blocked.overridable:
        raise CommandError(f"{blocked.command.text}: {blocked.reason}; this cannot be overridden")
    c = blocked.command
    _check_symbol(ops, c)  # the arm chosen may have changed while the dialog was open
    line = c.encode()
    here = ops.read_position()
    if c.word == cmd.STEP:
        if blocked.start is not None and tuple(here.steps) != tuple(blocked.start):
            raise StaleCheckError(
                f"the arm has moved since {c.text} was checked (counters "
                f"{list(blocked.start)} then, {list(here.steps)} now); nothing was sent: "
                f"send it again to check it from here"
            )
        target = _step_target(here.steps, c.rel_steps)
        move_s = ops.move_seconds(here.steps, target, c.speed)
        ops.link.transact(line, expect_lines=1, timeout=ops.timeout(line, STATUS_BYTES, move_s))
        return Done(c, ops.position_of(target, here.inputs, here.key), overridden=True)
    if c.word == cmd.RUN:
        program = [r for r in ops.read_program() if r.opcode == cmd.OPCODE_MOVE]
        if not program:
            raise ProgramMemoryError("the arm's program memory is empty: download a program first")
        check_stored_speeds(ops.profile, program)
        chain = [here.steps, *(r.positions for r in program)]
        _same_refusal(ops, blocked, chain, [f"stored step {r.step}" for r in program])
        move_s = sum(
            ops.move_seconds(chain[i], chain[i + 1], r.speed) for i, r in enumerate(program)
        )
        ops.link.transact(line, expect_lines=1, timeout=ops.timeout(line, STATUS_BYTES, move_s))
        return Done(c, ops.position_of(chain[-1], here.inputs), overridden=True)
    if c.word == cmd.CLOSE:
        closed = list(here.steps)
        closed[5] = min(closed[5], closed[2])  # as close_gripper checks it: a full close
        _same_refusal(ops, blocked, [here.steps, closed], ["closing the gripper"])
        move_s = ops.move_seconds(here.steps, closed, ops.profile.speed.default)
        timeout = ops.timeout(line, STATUS_BYTES, move_s)
        ops.link.transact(line, expect_lines=1, timeout=timeout, ok=(0, 1))
        return Done(c, ops.read_position(), overridden=True)
    if c.word == cmd.RESET:
        if tuple(here.steps) != tuple(blocked.start or ()) and any(here.steps):
            raise StaleCheckError(
                f"the arm has moved since {c.text} was checked (counters "
                f"{list(blocked.start or ())} then, {list(here.steps)} now); nothing was sent: "
                f"send it again to check it from here"
            )
        ops.zero_here()
        return Done(c, ops.position_of((0,) * 6), overridden=True)
    if c.word == cmd.QWRITE:
        # the check of a stored step depends only on its words and the profile: it cannot
        # have changed since the user saw it, so the confirmed line is the checked line
        ops.link.transact(line, expect_lines=1, timeout=ops.timeout(line, STATUS_BYTES))
        return Done(c, here, overridden=True)
    raise CommandError(f"{c.text} does not move the arm: there is nothing to override")


def _same_refusal(
    ops: ArmOperations, blocked: Blocked, chain: Sequence[Sequence[int]], names: Sequence[str]
) -> None:
    refusal = _first_refusal(ops, chain, names)
    if refusal is None:
        return  # safe from here now: the override is not even needed
    now = _blocked(blocked.command, refusal[1], refusal[0])
    if now.signature != blocked.signature:
        raise StaleCheckError(
            f"the arm or its program has changed since {blocked.command.text} was checked: "
            f"now {now.move} is refused ({now.reason}); nothing was sent: send it again to "
            f"check it from here"
        )
