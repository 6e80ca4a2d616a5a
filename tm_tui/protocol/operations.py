"""What the app does with an arm: read it, move it, run a sequence, download and run a program.

Every operation that can move the arm calls the safety hook ``check(start_steps, end_steps)``
with the absolute counters before and after each move, **before any byte is sent**; a check that
raises (``CollisionError``, ``JointLimitError``) leaves the wire untouched. Targets are absolute
half-steps rounded once (``core.steps``); each @STEP carries ``target - previous target``, so a
long sequence ends exactly on its last target.

Timeouts come from the profile's speed model: the wire time of the command and its reply, plus
the move's estimated duration times a factor (the model is an estimate), plus a margin. A
timeout, a disconnect or a status other than ``1`` raises a typed error and ends the operation
at once: nothing further is sent.
"""

from __future__ import annotations

import threading
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import Protocol

from tm_tui.core.arm import ArmProfile
from tm_tui.core.errors import TmTuiError
from tm_tui.core.steps import joints_from_steps, relative_steps, steps_from_joints
from tm_tui.protocol import commands as cmd
from tm_tui.protocol.commands import QWriteRecord, ReadReply, SpeedClampWarning
from tm_tui.protocol.errors import LinkTimeoutError, ProgramMemoryError, ProtocolError
from tm_tui.protocol.link import Link

MoveCheck = Callable[..., None]
"""``check(start_steps, end_steps, *, from_actual)``: absolute counters (6 ints each) before and
after one move; raises ``CollisionError`` or ``JointLimitError`` to refuse it. ``from_actual`` is
True when the start is where the arm really stands (read from it), False for a planned start
(the next move of a sequence or a stored program), which is held to every rule.
The default is ``core.safety.check_move`` with the profile bound."""

Progress = Callable[[int, int], None]
"""``progress(done, total)``, called after each move (or each step written)."""

# Reply sizes for timeouts (bytes): a status line, and at most a @READ line / @QDUMP line.
STATUS_BYTES = 2
READ_BYTES = 2 + 7 * 7
DUMP_LINE_BYTES = 8 * 6


class WaypointLike(Protocol):
    """Anything with these attributes is a waypoint (the program helper's dataclass fits)."""

    @property
    def q_deg(self) -> Sequence[float]: ...  # trunk, shoulder, elbow, pitch, roll (deg)

    @property
    def grip_mm(self) -> float: ...

    @property
    def speed(self) -> int | None: ...  # None: the sequence's (or the profile's) speed


@dataclass(frozen=True)
class ArmPosition:
    """Where the arm is: counters, the joints and grip they mean, and the input bits."""

    steps: tuple[int, ...]
    q_deg: tuple[float, ...]
    grip_mm: float
    inputs: int
    key: int = 0  # the last pendant key @READ reported


@dataclass(frozen=True)
class Timing:
    """How long to wait for replies.

    ``time_scale`` is 1/speedup for a virtual arm that moves faster than the real one.
    """

    margin_s: float = 1.0  # on top of every estimate: latency, a slow adapter, the arm's CPU
    move_factor: float = 1.5  # the speed model is an estimate; a real arm may be slower
    time_scale: float = 1.0
    dump_idle_s: float = 0.15  # silence that ends a @QDUMP of unknown length
    dump_quiet_s: float = 0.05  # after the expected @QDUMP lines: silence meaning "no more"


# reads of a @QDUMP of unknown length before they must agree (two in a row)
DUMP_READS = 5


@dataclass(frozen=True)
class SequenceResult:
    moves_done: int  # including the move home
    moves_total: int
    cancelled: bool
    position: ArmPosition  # where the arm stands now (the last target reached)


@dataclass(frozen=True)
class GripResult:
    gripped: bool  # the grip switch tripped on an object
    position: ArmPosition  # counters after closing (the opening is the object's width)


@dataclass
class DownloadReport:
    """What a download wrote, what @QDUMP read back, and every difference between them."""

    written: list[QWriteRecord]
    readback: list[QWriteRecord]
    differences: list[str] = field(default_factory=list)
    seconds: float = 0.0
    bytes_sent: int = 0
    bytes_received: int = 0
    baud: int = 9600

    @property
    def ok(self) -> bool:
        return not self.differences

    @property
    def wire_seconds(self) -> float:
        """The least time those bytes can take at this baud (8N1: 10 bits per character)."""
        return (self.bytes_sent + self.bytes_received) * 10 / self.baud


def _refuse_note(exc: BaseException, what: str) -> None:
    exc.add_note(f"refused {what}; nothing was sent to the arm")
    exc.move = what  # type: ignore[attr-defined]


def _move_name(waypoint: WaypointLike, i: int) -> str:
    """How a refusal or a stop names a move: a line's piece says so (its ``label``)."""
    label = getattr(waypoint, "label", None)
    return f"the move to {label}" if label else f"the move to waypoint {i}"


class ArmOperations:
    """Operations on one arm over one ``Link``. Thread-safe: one operation at a time."""

    def __init__(
        self,
        link: Link,
        profile: ArmProfile,
        check: MoveCheck | None = None,
        *,
        timing: Timing | None = None,
        on_warning: Callable[[str], None] | None = None,
    ):
        self.link = link
        self.profile = profile
        if check is None:
            from tm_tui.core.safety import check_move

            check = partial(check_move, profile)
        self.check = check
        self.timing = timing or Timing()
        self.on_warning = on_warning
        self.symbol = profile.serial.command_symbol
        self.char_delay_ms = 0
        self._lock = threading.RLock()

    # --- helpers ---------------------------------------------------------------------------

    def resolve_speed(self, speed: int | None = None) -> int:
        """The speed to use: ``None`` means the profile's default; outside the profile's
        range it is clamped, with a warning (never silently)."""
        sm = self.profile.speed
        sp = sm.default if speed is None else cmd.as_integer(speed, "the speed")
        if not sm.min <= sp <= sm.max:
            clamped = min(max(sp, sm.min), sm.max)
            msg = (
                f"speed {sp} is outside the arm's usable range {sm.min}..{sm.max}; using {clamped}"
            )
            if self.on_warning is not None:
                self.on_warning(msg)
            else:
                warnings.warn(msg, SpeedClampWarning, stacklevel=3)
            sp = clamped
        return sp

    def position_of(self, steps: Sequence[int], inputs: int = 0, key: int = 0) -> ArmPosition:
        q, g = joints_from_steps(self.profile, steps)
        return ArmPosition(tuple(int(s) for s in steps), q, g, inputs, key)

    def move_seconds(self, start: Sequence[int], end: Sequence[int], speed: int) -> float:
        """The speed model's estimate of one move (all motors finish together)."""
        travel = max(abs(int(e) - int(s)) for s, e in zip(start, end, strict=True))
        return self.profile.speed.move_seconds(travel, speed)

    def timeout(self, line: bytes, reply_bytes: int, move_s: float = 0.0) -> float:
        """Wire time of the line and its reply, the move's estimate with its factor, a margin."""
        t = self.timing
        wire = self.link.wire_seconds(len(line) + reply_bytes)
        wire += reply_bytes * self.char_delay_ms / 1000.0  # @DELAY slows every reply character
        return wire + move_s * t.move_factor * t.time_scale + t.margin_s

    def _check(
        self, start: Sequence[int], end: Sequence[int], what: str, *, from_actual: bool = False
    ) -> None:
        try:
            self.check(tuple(start), tuple(end), from_actual=from_actual)
        except TmTuiError as exc:
            _refuse_note(exc, what)
            raise

    def _target(self, q_deg: Sequence[float], grip_mm: float, what: str) -> tuple[int, ...]:
        try:
            return steps_from_joints(self.profile, q_deg, grip_mm)
        except TmTuiError as exc:
            _refuse_note(exc, what)
            raise

    def _home(self) -> tuple[int, ...]:
        return steps_from_joints(self.profile, self.profile.home_deg, self.profile.grip.min_mm)

    def _status(self, line: bytes, timeout: float | None = None) -> None:
        self.link.transact(
            line, expect_lines=1, timeout=timeout or self.timeout(line, STATUS_BYTES)
        )

    # --- reading ---------------------------------------------------------------------------

    def read_position(self) -> ArmPosition:
        """@READ: the counters, as joints (deg) and grip (mm), and the input bits."""
        line = cmd.encode_read(self.symbol)
        with self._lock:
            lines = self.link.transact(line, expect_lines=2, timeout=self.timeout(line, READ_BYTES))
        reply = ReadReply.parse(lines[1])
        return self.position_of(reply.counters, reply.inputs, reply.key)

    def read_program(self, expect: int | None = None) -> list[QWriteRecord]:
        """@QDUMP: the stored program. With ``expect`` (the steps just written) the read ends
        as soon as those lines and a short silence are in; otherwise after a longer silence."""
        line = cmd.encode_qdump(self.symbol)
        t = self.timing
        # Silence means "no more" only when it is longer than the pause between two reply
        # characters, which @DELAY stretches: else the read stops early and steps the arm will
        # play (an earlier program's, after a download) are never seen, let alone checked.
        gap = 2 * (self.link.wire_seconds(1) + self.char_delay_ms / 1000.0)
        with self._lock:
            if expect is None:
                timeout = self.timeout(
                    line, STATUS_BYTES + self.profile.program_steps * DUMP_LINE_BYTES
                )
                lines = self._read_until_two_agree(line, timeout, t.dump_idle_s + gap)
            else:
                reply = STATUS_BYTES + expect * DUMP_LINE_BYTES
                try:
                    lines = self.link.transact(
                        line,
                        expect_lines=1 + expect,
                        timeout=self.timeout(line, reply),
                        then_quiet=t.dump_quiet_s + gap,
                    )
                except LinkTimeoutError as exc:
                    if not exc.received.startswith(b"1\r"):
                        raise
                    # Fewer steps than written: a difference to report, not a dead link.
                    lines = [x.decode("ascii") for x in exc.received.split(b"\r")[:-1]]
        return [cmd.parse_qdump_line(x) for x in lines[1:]]

    def _read_until_two_agree(self, line: bytes, timeout: float, quiet: float) -> list[str]:
        """A @QDUMP of unknown length, read until two reads in a row agree.

        Only silence ends such a read, and a pause inside the reply (a busy USB adapter, a
        loaded machine) longer than ``quiet`` ends it early: the steps after the pause would
        never be checked, yet @RUN or MODE+RUN plays them. A read cut short disagrees with the
        next one (whose start the rest of the first may spoil: that read is simply taken again).
        """
        previous: list[str] | None = None
        for _ in range(DUMP_READS):
            try:
                lines = self.link.transact(line, expect_lines=1, timeout=timeout, then_quiet=quiet)
            except ProtocolError:  # the late rest of the read before, in this one's place
                previous = None
                continue
            if lines == previous:
                return lines
            previous = lines
        raise ProtocolError(
            f"the arm's program memory read back differently {DUMP_READS} times (the line "
            "pauses or loses bytes): nothing was run. Check the cable and try again"
        )

    # --- moving ----------------------------------------------------------------------------

    def move_steps(
        self,
        target: Sequence[int],
        speed: int | None = None,
        *,
        out: int | None = None,
        start: Sequence[int] | None = None,
    ) -> ArmPosition:
        """Move to absolute counters ``target``: reads the counters first (unless ``start`` is
        given), checks the move, then sends one relative @STEP."""
        sp = self.resolve_speed(speed)
        target = tuple(int(t) for t in target)
        with self._lock:
            here = self.read_position() if start is None else self.position_of(start)
            self._check(here.steps, target, "the move", from_actual=True)
            line = cmd.encode_step(
                sp,
                relative_steps(target, here.steps),
                out,
                self.symbol,
                speed_range=(self.profile.speed.min, self.profile.speed.max),
            )
            move_s = self.move_seconds(here.steps, target, sp)
            self._status(line, self.timeout(line, STATUS_BYTES, move_s))
        return self.position_of(target, here.inputs, here.key)

    def move_to(
        self, q_deg: Sequence[float], grip_mm: float, speed: int | None = None
    ) -> ArmPosition:
        """Move to joints (deg) and grip (mm): reads the actual counters, checks the move,
        sends one relative @STEP. Returns the position reached (its input bits are those read
        before the move)."""
        target = self._target(q_deg, grip_mm, "the move")
        return self.move_steps(target, speed)

    def run_sequence(
        self,
        waypoints: Sequence[WaypointLike],
        speed: int | None = None,
        progress: Progress | None = None,
        cancel: threading.Event | None = None,
    ) -> SequenceResult:
        """Home first, then each waypoint in turn (one @STEP each).

        The whole sequence is checked before the first byte is sent. ``cancel`` is looked at
        between moves (a move under way finishes). Any error ends the sequence at once; the
        exception carries ``moves_done``.
        """
        wps = list(waypoints)
        targets = [self._home()]
        targets += [self._target(w.q_deg, w.grip_mm, f"waypoint {i}") for i, w in enumerate(wps, 1)]
        speeds = [self.resolve_speed(speed)]
        speeds += [self.resolve_speed(w.speed if w.speed is not None else speed) for w in wps]
        names = ["the move home"] + [_move_name(w, i) for i, w in enumerate(wps, 1)]
        total = len(targets)
        sr = (self.profile.speed.min, self.profile.speed.max)
        with self._lock:
            here = self.read_position()
            chain = [here.steps, *targets]
            for i in range(total):
                self._check(chain[i], chain[i + 1], names[i], from_actual=i == 0)
            lines = [
                cmd.encode_step(
                    speeds[i],
                    relative_steps(chain[i + 1], chain[i]),
                    None,
                    self.symbol,
                    speed_range=sr,
                )
                for i in range(total)
            ]  # every line encodes before the first is sent
            for i, line in enumerate(lines):
                if cancel is not None and cancel.is_set():
                    return SequenceResult(i, total, True, self.position_of(chain[i], here.inputs))
                move_s = self.move_seconds(chain[i], chain[i + 1], speeds[i])
                try:
                    self._status(line, self.timeout(line, STATUS_BYTES, move_s))
                except TmTuiError as exc:
                    exc.moves_done = i  # type: ignore[attr-defined]
                    exc.add_note(f"the sequence stopped at {names[i]} ({i} of {total} done)")
                    raise
                if progress is not None:
                    progress(i + 1, total)
        return SequenceResult(total, total, False, self.position_of(chain[-1], here.inputs))

    # --- program memory --------------------------------------------------------------------

    def program_records(
        self, waypoints: Sequence[WaypointLike], speed: int | None = None
    ) -> list[QWriteRecord]:
        """The @QWRITE records for a program (step numbers from 1, absolute positions)."""
        wps = list(waypoints)
        cap = self.profile.program_steps
        if not wps:
            raise ProgramMemoryError("nothing to download: the program has no waypoints")
        if len(wps) > cap:
            raise ProgramMemoryError(
                f"the program has {len(wps)} steps but this arm's memory holds {cap} "
                f"(memory.program_steps in the profile); shorten it or split it. "
                f"Nothing was sent."
            )
        return [
            QWriteRecord(
                i,
                self.resolve_speed(w.speed if w.speed is not None else speed),
                self._target(w.q_deg, w.grip_mm, f"waypoint {i}"),  # type: ignore[arg-type]
            )
            for i, w in enumerate(wps, 1)
        ]

    def download(
        self,
        waypoints: Sequence[WaypointLike],
        speed: int | None = None,
        *,
        progress: Progress | None = None,
        verify: bool = True,
    ) -> DownloadReport:
        """@QWRITE each step from 1, then read the memory back with @QDUMP and report every
        difference. The arm does not move. Refuses (before sending anything) a program longer
        than the profile's capacity, or one whose moves fail the check: from home through
        every step, and from the last step back to the first (MODE+RUN loops the program)."""
        records = self.program_records(waypoints, speed)
        home = self._home()
        chain = [home, *(r.positions for r in records)]
        for i in range(len(records)):
            self._check(chain[i], chain[i + 1], f"program step {i + 1}")
        if len(records) > 1:
            self._check(chain[-1], chain[1], "the loop from the last step back to step 1")
        lines = [r.encode(self.symbol) for r in records]
        link = self.link
        with self._lock:
            t0 = time.perf_counter()
            sent0, recv0 = link.bytes_sent, link.bytes_received
            for i, line in enumerate(lines):
                self._status(line)
                if progress is not None:
                    progress(i + 1, len(lines))
            readback = self.read_program(expect=len(records)) if verify else list(records)
            report = DownloadReport(
                records,
                readback,
                compare_programs(records, readback),
                time.perf_counter() - t0,
                link.bytes_sent - sent0,
                link.bytes_received - recv0,
                link.baud,
            )
        return report

    def run_stored(self) -> ArmPosition:
        """@RUN: play the stored program once. Reads the position and the program first and
        checks every move it will make; returns where the arm ends (the last step)."""
        with self._lock:
            here = self.read_position()
            program = [r for r in self.read_program() if r.opcode == cmd.OPCODE_MOVE]
            if not program:
                raise ProgramMemoryError(
                    "the arm's program memory is empty: download a program first"
                )
            check_stored_speeds(self.profile, program)
            chain = [here.steps, *(r.positions for r in program)]
            move_s = 0.0
            for i, r in enumerate(program):
                self._check(chain[i], chain[i + 1], f"stored step {r.step}", from_actual=i == 0)
                move_s += self.move_seconds(chain[i], chain[i + 1], r.speed)
            line = cmd.encode_run(self.symbol)
            self._status(line, self.timeout(line, STATUS_BYTES, move_s))
        return self.position_of(chain[-1], here.inputs)

    # --- the rest --------------------------------------------------------------------------

    def close_gripper(self) -> GripResult:
        """@CLOSE: close until the grip switch trips. Checked as a full close."""
        with self._lock:
            here = self.read_position()
            closed = list(here.steps)
            closed[5] = min(closed[5], closed[2])  # opening 0: the furthest it can go
            self._check(here.steps, closed, "closing the gripper", from_actual=True)
            line = cmd.encode_close(self.symbol)
            move_s = self.move_seconds(here.steps, closed, self.profile.speed.default)
            lines = self.link.transact(
                line,
                expect_lines=1,
                timeout=self.timeout(line, STATUS_BYTES, move_s),
                ok=(0, 1),
            )
            after = self.read_position()
        return GripResult(lines[0] == "1", after)

    def zero_here(self) -> None:
        """@RESET: the counters become 0 here (calibrate at home) and motor current is cut."""
        with self._lock:
            self._status(cmd.encode_reset(self.symbol))

    def set_symbol(self, symbol: str) -> None:
        """@ARM c: the arm answers only lines starting with ``c`` from now on."""
        line = cmd.encode_arm(symbol, self.symbol)
        with self._lock:
            self._status(line)
            self.symbol = symbol

    def hand_to_pendant(self) -> None:
        """@SET: hand control to the teach pendant."""
        with self._lock:
            self._status(cmd.encode_set(self.symbol))

    def set_char_delay(self, n: int) -> None:
        """@DELAY n: the arm waits between the characters it sends (slower replies)."""
        line = cmd.encode_delay(n, self.symbol)
        with self._lock:
            self._status(line)
            self.char_delay_ms = int(n)

    def set_outputs(self, bits: int) -> None:
        """Set the five output bits (a @STEP that moves nothing)."""
        line = cmd.encode_step(self.resolve_speed(None), (0,) * 6, bits, self.symbol)
        with self._lock:
            self._status(line)


def check_stored_speeds(profile: ArmProfile, program: Sequence[QWriteRecord]) -> None:
    """Raise ``ProgramMemoryError`` if a stored step moves faster than the profile's usable
    range: the motors would skip steps, and every check after it would start from counters
    that no longer say where the arm is. A download never stores one (speeds are clamped)."""
    sm = profile.speed
    for r in program:
        if not sm.min <= r.speed <= sm.max:
            raise ProgramMemoryError(
                f"stored step {r.step} moves at speed {r.speed}, outside this arm's usable range "
                f"{sm.min}..{sm.max} (speed.min/max in the profile): the motors could skip steps "
                f"and lose track of where the arm is. Nothing was sent; download the program "
                f"again"
            )


def compare_programs(
    written: Sequence[QWriteRecord], readback: Sequence[QWriteRecord]
) -> list[str]:
    """Every difference between the steps written and those read back, in words."""
    out: list[str] = []
    for i, (w, r) in enumerate(zip(written, readback, strict=False), 1):
        if r.step != w.step:
            out.append(f"step {i}: read back as step number {r.step}")
        if r.speed != w.speed:
            out.append(f"step {i}: speed written {w.speed}, read back {r.speed}")
        if r.opcode != w.opcode:
            out.append(f"step {i}: opcode written {w.opcode}, read back {r.opcode}")
        if r.positions != w.positions:
            out.append(
                f"step {i}: positions written {list(w.positions)}, read back {list(r.positions)}"
            )
    if len(readback) < len(written):
        out.append(
            f"the arm holds only {len(readback)} of the {len(written)} steps written "
            f"(steps {len(readback) + 1}..{len(written)} are missing)"
        )
    elif len(readback) > len(written):
        extra = len(readback) - len(written)
        out.append(
            f"the arm holds {extra} more step{'s' if extra > 1 else ''} after yours, from an "
            f"earlier program (steps {len(written) + 1}..{len(readback)}): MODE+RUN would play "
            f"them too. Press MODE+CLEAR on the pendant and download again."
        )
    return out


__all__ = [
    "ArmOperations",
    "ArmPosition",
    "DownloadReport",
    "GripResult",
    "MoveCheck",
    "SequenceResult",
    "Timing",
    "WaypointLike",
    "check_stored_speeds",
    "compare_programs",
]
