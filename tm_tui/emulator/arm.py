"""The virtual TeachMover's state machine: counters, I/O bits, program memory and the speed model.

``VirtualTeachMover.command(line)`` takes one received line and returns the exact reply bytes (or
``None`` when the arm stays silent: an empty line, or another arm's symbol on a daisy chain). A move
blocks for the time the profile's speed model gives (divided by ``speedup``), all motors finishing
together, so the reply comes only when the move is over, as on the real arm. With
``realtime=False`` moves complete at once (unit tests of the logic alone).

It is tolerant of what existing client programs send (comma-space, a trailing comma, an LF before
the CR, extra spaces, ``, 0`` after a command without arguments) and strict in what it answers:
CR-only lines, numbers separated by a comma without a space. A line it cannot parse gets
status ``2`` and nothing moves (TEACHMOVER.md, decisions).

Its teach pendant (``arm.pendant``, ``pendant.py``) shares the motors with the serial side: one
move at a time, whoever started it. A host command that would move the arm, change its counters
or its memory while the pendant moves it answers ``2`` and changes nothing; STOP is always heard.
"""

from __future__ import annotations

import re
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from tm_tui.core.arm import ArmProfile, default_profile
from tm_tui.emulator.pendant import Pendant
from tm_tui.protocol.commands import (
    INT16_MAX,
    INT16_MIN,
    OPCODE_MOVE,
    OUTPUT_BITS_MAX,
    WORD_MAX,
    QWriteRecord,
)

OK, STOPPED, ERROR = b"1\r", b"0\r", b"2\r"
CLOSE_NOTHING, CLOSE_STOPPED = b"0\r", b"2\r"
_WORD = re.compile(r"([A-Z]+)(.*)", re.S)
_INT = re.compile(r"-?[0-9]+")
# commands that move the motors or change the counters or memory: one owner at a time
_CLAIMS_MOTORS = frozenset({"STEP", "CLOSE", "RUN", "RESET", "QWRITE"})


@dataclass(frozen=True)
class Motion:
    """A move in progress: where it started, where it goes, when, and how long it takes (s)."""

    start: tuple[int, ...]
    target: tuple[int, ...]
    t0: float
    seconds: float

    def at(self, fraction: float) -> tuple[int, ...]:
        """Counters a ``fraction`` of the way (all motors finish together)."""
        if fraction >= 1.0:
            return self.target
        f = max(0.0, fraction)
        return tuple(s + round((t - s) * f) for s, t in zip(self.start, self.target, strict=True))


@dataclass
class _StopPlan:
    fraction: float
    after_moves: int
    then: Callable[[], None] | None


def _ints(rest: str, *, allow_leading_comma: bool = False) -> list[int] | None:
    """Comma-separated integers, tolerating spaces, one trailing comma (and one leading comma
    for commands that take no arguments, as in ``@RESET, 0``). ``None`` when malformed."""
    rest = rest.strip(" \t\n")
    if not rest:
        return []
    tokens = [t.strip(" \t\n") for t in rest.split(",")]
    if tokens and tokens[-1] == "":
        tokens.pop()
    if allow_leading_comma and tokens and tokens[0] == "":
        tokens.pop(0)
    if not all(_INT.fullmatch(t) for t in tokens):
        return None
    return [int(t) for t in tokens]


class VirtualTeachMover:
    """A TeachMover in software. Thread-safe to inspect (``counters``, ``memory``) while it runs."""

    def __init__(
        self,
        profile: ArmProfile | None = None,
        *,
        speedup: float = 1.0,
        realtime: bool = True,
        object_width_mm: float | None = None,
    ):
        if speedup <= 0:
            raise ValueError(f"speedup must be positive, got {speedup}")
        self.profile = profile or default_profile()
        self.speedup = float(speedup)
        self.realtime = realtime
        self.object_width_mm = object_width_mm
        self.symbol = self.profile.serial.command_symbol
        self.outputs = 0
        self.inputs = 0
        self.last_key = 0
        self.char_delay = 0  # @DELAY n: n ms between transmitted characters (decision)
        self.motors_on = True
        self.pendant_mode = False
        self._counters: tuple[int, ...] = (0,) * 6
        self._memory: list[QWriteRecord] = []
        self._motion: Motion | None = None
        self._lock = threading.Lock()
        self._interrupt = threading.Event()
        self._stop_plan: _StopPlan | None = None
        self._aborted = False
        self._motors = threading.Lock()  # held by whoever moves the arm: host or pendant
        self.moves = 0  # moves started since power-on (for tests and the console)
        self.pendant = Pendant(self)

    # --- what a test or the app may look at or change --------------------------------------

    @property
    def counters(self) -> tuple[int, ...]:
        """The six step counters (where a move in progress will end, or was stopped)."""
        with self._lock:
            return self._counters

    @counters.setter
    def counters(self, values: Sequence[int]) -> None:
        values = tuple(int(v) for v in values)
        if len(values) != 6:
            raise ValueError("six counters")
        with self._lock:
            self._counters = values

    def counters_now(self) -> tuple[int, ...]:
        """The counters at this instant, part-way through a move if one is running."""
        with self._lock:
            motion = self._motion
            if motion is None:
                return self._counters
        if motion.seconds <= 0:
            return motion.target
        return motion.at((time.monotonic() - motion.t0) / motion.seconds)

    @property
    def moving(self) -> bool:
        return self._motion is not None

    @property
    def memory(self) -> list[QWriteRecord]:
        """The stored program, step 1 first."""
        with self._lock:
            return list(self._memory)

    def load_memory(self, records: Sequence[QWriteRecord]) -> None:
        """Put a program in memory as if the pendant had taught it."""
        records = list(records)
        if len(records) > self.profile.program_steps:
            raise ValueError(f"memory holds {self.profile.program_steps} steps")
        with self._lock:
            self._memory = records

    def clear_memory(self) -> None:
        """The pendant's MODE+CLEAR."""
        with self._lock:
            self._memory = []

    def press_key(self, code: int) -> None:
        """A pendant key press (its code is reported by @READ as 256 x key)."""
        self.last_key = int(code) & 0xFF

    def set_inputs(self, byte: int) -> None:
        self.inputs = int(byte) & 0xFF

    def pendant_stop(self) -> None:
        """The pendant's STOP key: a move in progress stops where it is and answers ``0``."""
        self._interrupt.set()

    def claim_motors(self) -> bool:
        """Take the motors for a move (or a change of counters or memory); False if the host
        or the pendant has them. ``release_motors`` gives them back (from any thread)."""
        return not self._aborted and self._motors.acquire(blocking=False)

    def release_motors(self) -> None:
        self._motors.release()

    def move_counters(
        self, target: Sequence[int], speed: int, *, halt: threading.Event | None = None
    ) -> bool:
        """Move to absolute counters ``target`` (the caller holds the motors); False if
        stopped part-way, or at once if ``halt`` is set (the pendant's STOP, between moves)."""
        return self._move(target, speed, halt=halt)

    def stop_next_move_at(
        self,
        fraction: float,
        *,
        after_moves: int = 0,
        then: Callable[[], None] | None = None,
    ) -> None:
        """Deterministic STOP for tests: the move after ``after_moves`` more moves stops
        ``fraction`` of the way (``then`` is called at that moment, e.g. to unplug)."""
        if not 0.0 <= fraction <= 1.0:
            raise ValueError("fraction must be 0..1")
        self._stop_plan = _StopPlan(fraction, after_moves, then)

    def abort(self) -> None:
        """Power cut: stop any move now and every later one (the server is shutting down)."""
        self._aborted = True
        self._interrupt.set()

    # --- the protocol ----------------------------------------------------------------------

    def command(self, line: bytes) -> bytes | None:
        """Execute one received line (with or without its CR); the reply bytes, or None."""
        text = bytes(line).decode("latin-1").strip(" \t\r\n")
        if not text:
            return None
        if text[0] != self.symbol:
            return None  # another arm's command: it passes down the daisy chain
        m = _WORD.fullmatch(text[1:])
        if not m:
            return ERROR
        word, rest = m.groups()
        handler = getattr(self, f"_do_{word.lower()}", None) if word.isupper() else None
        if handler is None:
            return ERROR
        if word not in _CLAIMS_MOTORS:
            return handler(rest)
        if not self.claim_motors():
            return ERROR  # the pendant is moving the arm: nothing moves, nothing changes
        try:
            return handler(rest)
        finally:
            self.release_motors()

    def _no_args(self, rest: str) -> bool:
        return _ints(rest, allow_leading_comma=True) is not None

    def _do_step(self, rest: str) -> bytes:
        args = _ints(rest)
        if args is None or len(args) not in (7, 8):
            return ERROR
        speed, rel = args[0], args[1:7]
        if not 0 <= speed <= 255 or any(not INT16_MIN <= r <= INT16_MAX for r in rel):
            return ERROR
        if len(args) == 8:
            if not 0 <= args[7] <= OUTPUT_BITS_MAX:
                return ERROR
            self.outputs = args[7]
        target = tuple(c + r for c, r in zip(self.counters, rel, strict=True))
        if any(not INT16_MIN <= t <= INT16_MAX for t in target):
            return ERROR  # a 16-bit counter would wrap: refuse rather than wrap (decision)
        return OK if self._move(target, speed) else STOPPED

    def _do_read(self, rest: str) -> bytes:
        if not self._no_args(rest):
            return ERROR
        # at this instant: the counters change while the pendant moves the arm
        values = (*self.counters_now(), 256 * self.last_key + self.inputs)
        return OK + ",".join(str(v) for v in values).encode("ascii") + b"\r"

    def _do_close(self, rest: str) -> bytes:
        if not self._no_args(rest):
            return ERROR
        c = list(self.counters)
        opening = c[5] - c[2]  # gripper motor relative to the elbow motor (cable coupling)
        width = self.object_width_mm
        width_steps = None if width is None else round(width * self.profile.grip.steps_per_mm)
        if width_steps is not None and 0 <= width_steps <= opening:
            c[5] = c[2] + width_steps
            gripped = True
        else:
            c[5] = c[2] + min(opening, 0)
            gripped = False
        if not self._move(tuple(c), self.profile.speed.default):
            return CLOSE_STOPPED
        return OK if gripped else CLOSE_NOTHING

    def _do_set(self, rest: str) -> bytes:
        if not self._no_args(rest):
            return ERROR
        self.pendant_mode = True  # the pendant may move the arm; the host is still heard
        return OK

    def _do_reset(self, rest: str) -> bytes:
        if not self._no_args(rest):
            return ERROR
        self.counters = (0,) * 6
        self.motors_on = False  # motor current cut until the next move
        return OK

    def _do_qwrite(self, rest: str) -> bytes:
        words = _ints(rest)
        if words is None or len(words) != 8 or any(not 0 <= w <= WORD_MAX for w in words):
            return ERROR
        record = QWriteRecord.from_words(words)
        with self._lock:
            n = len(self._memory)
            if not 1 <= record.step <= min(n + 1, self.profile.program_steps):
                return ERROR  # beyond the memory, or a gap in the step numbers
            if record.step == n + 1:
                self._memory.append(record)
            else:
                self._memory[record.step - 1] = record
        return OK

    def _do_qdump(self, rest: str) -> bytes:
        if not self._no_args(rest):
            return ERROR
        lines = [",".join(str(w) for w in r.words()) + "\r" for r in self.memory]
        return OK + "".join(lines).encode("ascii")

    def _do_run(self, rest: str) -> bytes:
        if not self._no_args(rest):
            return ERROR
        for record in self.memory:
            if record.opcode != OPCODE_MOVE:
                continue  # only MOVE steps are documented; others are kept but not played
            if not self._move(record.positions, record.speed):
                return STOPPED
        return OK

    def _do_arm(self, rest: str) -> bytes:
        symbol = rest.strip(" \t\n")
        if len(symbol) != 1 or not 33 <= ord(symbol) <= 126 or symbol.isdigit() or symbol in ",-":
            return ERROR
        self.symbol = symbol
        return OK

    def _do_delay(self, rest: str) -> bytes:
        args = _ints(rest)
        if args is None or len(args) != 1 or not 0 <= args[0] <= 255:
            return ERROR
        self.char_delay = args[0]
        return OK

    # --- motion ----------------------------------------------------------------------------

    def _move(
        self, target: Sequence[int], speed: int, *, halt: threading.Event | None = None
    ) -> bool:
        """Move all motors to ``target`` together; False if stopped part-way."""
        target = tuple(int(t) for t in target)
        start = self.counters
        travel = max(abs(t - s) for t, s in zip(target, start, strict=True))
        seconds = self.profile.speed.move_seconds(travel, speed) / self.speedup
        if not self._aborted:
            self._interrupt.clear()  # a STOP pressed while idle does not stop the next move
        if halt is not None and halt.is_set():
            return False  # STOP came between two of the pendant's moves (set before the clear)
        motion = Motion(start, target, time.monotonic(), seconds)
        with self._lock:
            self._motion = motion
            self.motors_on = True
            self.moves += 1
        plan = self._stop_plan
        if plan is not None and plan.after_moves > 0:
            plan.after_moves -= 1
            plan = None
        elif plan is not None:
            self._stop_plan = None
        fraction, stopped = 1.0, False
        if plan is not None:
            wait = seconds * plan.fraction
            if self.realtime and wait > 0 and self._interrupt.wait(wait):
                fraction = (time.monotonic() - motion.t0) / seconds
            else:
                fraction = plan.fraction
            stopped = True
        elif self.realtime and seconds > 0 and self._interrupt.wait(seconds):
            fraction, stopped = (time.monotonic() - motion.t0) / seconds, True
        with self._lock:
            self._counters = motion.at(fraction) if stopped else target
            self._motion = None
        if plan is not None and plan.then is not None:
            plan.then()  # after the counters settle: whoever notices sees where it stopped
        return not stopped
