"""The real arm behind the guard: its port held exclusively, the counters followed, and every
command a client asks for carried out through tm-tui's own checked operations.

Each client command maps onto the ``ArmOperations`` call tm-tui itself makes (so the checks
are tm-tui's, in ``core.safety``): @STEP is ``move_steps`` from the counters the guard follows,
@RUN is ``run_stored`` (which reads the stored program and checks every move it would make),
@CLOSE is ``close_gripper``. A refused command raises ``Refused`` before a byte goes out. What
the client gets back is the arm's reply to its command, byte for byte (a tap on the link).

The counters: a @READ at start, then each accepted move's end. After a move that did not end
with ``1`` (stopped from the pendant, no reply), after @CLOSE and after @SET (the pendant may
move the arm) they are read again before the next move is checked.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

from tm_tui.core.arm import ArmProfile
from tm_tui.core.errors import TmTuiError
from tm_tui.core.steps import steps_from_joints
from tm_tui.protocol import commands as cmd
from tm_tui.protocol.commands import CommandLine, QWriteRecord
from tm_tui.protocol.errors import (
    ArmStatusError,
    LinkDisconnectedError,
    LinkTimeoutError,
    ProgramMemoryError,
    ProtocolError,
)
from tm_tui.protocol.link import Link
from tm_tui.protocol.operations import DUMP_LINE_BYTES, STATUS_BYTES, ArmOperations, Timing


class Refused(TmTuiError):
    """A client's command the guard will not send (the reason is the message)."""


class ArmLost(TmTuiError):
    """The guard's port to the arm went away."""


@dataclass(frozen=True)
class Outcome:
    """What became of a command that went to the arm."""

    sent: str  # every line the guard sent for it, as the log shows them
    reply: bytes  # the arm's reply to the command itself, as it came
    verdict: str


class _Tap:
    """Every line the link sends and receives during one command."""

    def __init__(self) -> None:
        self.events: list[tuple[str, bytes]] = []
        self.on = False

    def __call__(self, direction: str, data: bytes, ts: float) -> None:
        if self.on:
            self.events.append((direction, data))

    def start(self) -> None:
        self.events = []
        self.on = True

    def stop(self) -> None:
        self.on = False

    def sent(self) -> list[str]:
        return [d.rstrip(b"\r").decode("latin-1") for k, d in self.events if k == "tx"]

    def sent_line(self, line: bytes) -> bool:
        return any(k == "tx" and d == line for k, d in self.events)

    def reply_to(self, line: bytes) -> bytes:
        """The bytes received after the last time ``line`` was sent, up to the next send."""
        start = max(
            (i for i, (k, d) in enumerate(self.events) if k == "tx" and d == line), default=-1
        )
        if start < 0:
            return b""
        out = bytearray()
        for k, d in self.events[start + 1 :]:
            if k == "tx":
                break
            out += d
        return bytes(out)


class GuardedArm:
    """The arm on ``link``, one command at a time (callers hold no lock of their own)."""

    def __init__(self, link: Link, profile: ArmProfile, *, timing: Timing | None = None):
        self.link = link
        self.profile = profile
        self.ops = ArmOperations(link, profile, timing=timing)
        self.symbol = profile.serial.command_symbol
        self.counters: tuple[int, ...] | None = None
        self.pendant = False  # after @SET the pendant may move the arm at any time
        self.home = steps_from_joints(profile, profile.home_deg, profile.grip.min_mm)
        self._tap = _Tap()
        link.add_listener(self._tap)
        self._lock = threading.Lock()

    def start(self) -> tuple[int, ...]:
        """Read the counters (the guard's first line to the arm)."""
        with self._lock:
            self.counters = self.ops.read_position().steps
            return self.counters

    def _here(self) -> tuple[int, ...]:
        if self.counters is None or self.pendant:
            self.counters = self.ops.read_position().steps
        return self.counters

    def execute(self, c: CommandLine) -> Outcome:
        """Check and carry out one client command. Raises ``Refused`` (nothing was sent for
        it) or ``ArmLost``."""
        line = c.encode()
        with self._lock:
            self._tap.start()
            try:
                verdict = self._carry_out(c)
            except Refused:
                raise
            except ArmStatusError as exc:
                verdict = f"sent; the arm answered status {exc.status}"
                self.counters = None if c.word != cmd.READ else self.counters
            except LinkTimeoutError:
                verdict = "sent; no complete reply from the arm in time"
                self.counters = None
            except ProtocolError as exc:
                verdict = f"sent; the arm's reply was garbled: {exc}"
                self.counters = None
            except LinkDisconnectedError as exc:
                raise ArmLost(str(exc)) from None
            except TmTuiError as exc:
                # a move the safety check refused, or a stored program it will not run:
                # nothing of the client's command was sent
                if getattr(exc, "move", None) is None and not isinstance(exc, ProgramMemoryError):
                    raise
                raise Refused(_reason(exc)) from None
            finally:
                self._tap.stop()
            sent = " ; ".join(self._tap.sent()) or "-"
            if not self._tap.sent_line(line):
                # the guard's own read before it failed: the client's line never went out,
                # so it gets the arm's "not carried out" rather than silence
                return Outcome(sent, b"2\r", f"not sent: {verdict.removeprefix('sent; ')}")
            return Outcome(sent, self._tap.reply_to(line), verdict)

    def _carry_out(self, c: CommandLine) -> str:
        ops, w = self.ops, c.word
        if w == cmd.READ:
            self.counters = ops.read_position().steps
            return "sent"
        if w == cmd.QDUMP:
            self._qdump(c.encode())
            return "sent"
        if w == cmd.STEP:
            sm = self.profile.speed
            if not sm.min <= c.speed <= sm.max:
                raise Refused(
                    f"speed {c.speed} is outside the arm's usable range {sm.min}..{sm.max}: the "
                    f"motors could skip steps and lose track of where the arm is"
                )
            here = self._here()
            target = tuple(h + r for h, r in zip(here, c.rel_steps, strict=True))
            try:
                ops.move_steps(target, c.speed, out=c.out, start=here)
            except ArmStatusError:
                self.counters = None  # stopped part-way: read before the next check
                raise
            self.counters = target
            return "sent"
        if w == cmd.RUN:
            self.counters = None
            self.counters = ops.run_stored().steps
            return "sent: every stored step checked"
        if w == cmd.CLOSE:
            self._here()
            self.counters = None
            self.counters = ops.close_gripper().position.steps
            return "sent"
        if w == cmd.RESET:
            here = self._here()
            if tuple(here) != tuple(self.home):
                raise Refused(
                    f"@RESET away from home: the counters read {','.join(map(str, here))}, and "
                    f"zeroing them here would make every later check start from the wrong "
                    f"place. Move the arm home first (or pose it there with the pendant and "
                    f"press MODE+ZERO)"
                )
            ops.zero_here()
            self.counters = (0,) * 6
            return "sent"
        if w == cmd.QWRITE:
            self._check_record(QWriteRecord.from_words(c.args))
            line = c.encode()
            self.link.transact(line, expect_lines=1, timeout=ops.timeout(line, STATUS_BYTES))
            return "sent: the stored step checked"
        if w == cmd.SET:
            ops.hand_to_pendant()
            self.pendant = True
            return "sent: the guard reads the counters before every move from now on"
        if w == cmd.DELAY:
            ops.set_char_delay(c.args[0])
            return "sent"
        if w == cmd.ARM:
            raise Refused(
                f"@ARM would change the command symbol, and the guard and its other clients "
                f"could no longer reach the arm; it stays {self.symbol!r} (the guard's "
                f"--profile sets it)"
            )
        raise Refused(f"the guard does not pass on @{w}")  # pragma: no cover - all ten above

    def _qdump(self, line: bytes) -> None:
        ops = self.ops
        gap = 2 * (self.link.wire_seconds(1) + ops.char_delay_ms / 1000.0)
        reply = STATUS_BYTES + self.profile.program_steps * DUMP_LINE_BYTES
        self.link.transact(
            line,
            expect_lines=1,
            timeout=ops.timeout(line, reply),
            then_quiet=ops.timing.dump_idle_s + gap,
            ok=None,
        )

    def _check_record(self, record: QWriteRecord) -> None:
        """A step stored for @RUN or MODE+RUN: a MOVE, at a usable speed, to a safe pose."""
        from tm_tui.core.safety import check_steps

        if record.opcode != cmd.OPCODE_MOVE:
            raise Refused(
                f"stored step {record.step} has opcode {record.opcode}: only MOVE (1) is "
                f"documented, so the guard cannot tell what the arm would do with it"
            )
        sm = self.profile.speed
        if not sm.min <= record.speed <= sm.max:
            raise Refused(
                f"stored step {record.step} moves at speed {record.speed}, outside the arm's "
                f"usable range {sm.min}..{sm.max}"
            )
        pose = check_steps(self.profile, record.positions, record.positions, from_actual=False)
        if not pose:
            raise Refused(f"stored step {record.step}: {pose.message}")


def _reason(exc: BaseException) -> str:
    return " ".join([str(exc), *getattr(exc, "__notes__", [])])
