"""The virtual TeachMover's teach pendant: MODE+CLEAR, MODE+ZERO, MODE+RUN, STOP, the jog keys.

The pendant acts on the arm itself, not through the serial line, as the real one does: CLEAR
empties the program memory, ZERO zeroes the six counters where the arm stands, RUN plays the
stored program in an endless loop until STOP, STOP ends a move in progress (the host's @STEP
then answers ``0``), and a jog key moves one joint. The host is not told: it notices on its
next @READ, like an app that watches a real arm.

Only one thing moves the motors at a time: a pendant key that would move or change the
counters while a move is under way (the host's or the pendant's) is refused with a
``PendantError`` and changes nothing, and a host command that would move while the pendant
moves the arm answers ``2`` (``VirtualTeachMover.command``). STOP is always heard.

``execute(pendant, line)`` is the text form scripts use (``tm-tui emulate --control``): one
reply line per command, ``ok ...`` or ``error: ...``.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING

from tm_tui.core.errors import TmTuiError
from tm_tui.protocol.commands import INT16_MAX, INT16_MIN, OPCODE_MOVE

if TYPE_CHECKING:
    from tm_tui.emulator.arm import VirtualTeachMover

# the pendant's joint keys, in the app's row order (1 trunk ... 6 grip)
JOINTS = ("trunk", "shoulder", "elbow", "pitch", "roll", "grip")
MIN_PASS_S = 0.05  # a MODE+RUN pass that moves nothing still takes this long (no busy loop)
COMMANDS = "clear, zero, run, stop, jog J N (J 1-6 or trunk shoulder elbow pitch roll grip), status"


class PendantError(TmTuiError):
    """A pendant key that could not act now (the arm is moving, the memory is empty ...)."""


def jog_deltas(joint: int, n: int) -> tuple[int, ...]:
    """The six motors' half-steps for ``n`` half-steps of one joint (1 trunk ... 6 grip).

    Positive ``n`` turns the joint the way the model counts positive (up, to the left, the
    grip opening); the arm counts downward rotation positive, so most motors step by ``-n``.
    A joint key drives its own motor (both wrist motors for pitch and roll, a differential);
    the elbow key moves the gripper motor with it, so the opening stays (the cable coupling).
    The rest of the arm keeps its angle to the ground, as the cables make it do.
    """
    if not 1 <= joint <= 6:
        raise PendantError(f"joint {joint}: the joints are 1-6 ({', '.join(JOINTS)})")
    d = [0] * 6
    if joint == 1:
        d[0] = n
    elif joint == 2:
        d[1] = -n
    elif joint == 3:
        d[2] = d[5] = -n
    elif joint == 4:
        d[3] = d[4] = -n
    elif joint == 5:
        d[3], d[4] = -n, n
    else:
        d[5] = n
    return tuple(d)


class Pendant:
    """The teach pendant of one ``VirtualTeachMover`` (``arm.pendant``). Thread-safe.

    ``clear``, ``zero`` and ``stop`` act at once; ``jog`` and ``run`` start the motors on the
    pendant's own thread and return (``jog(wait=True)`` returns when the jog is over). Each
    returns what happened, in words; ``on_change`` (if set) is called from that thread when a
    pendant move ends, so a display can refresh without polling.
    """

    def __init__(self, arm: VirtualTeachMover) -> None:
        self.arm = arm
        self.passes = 0  # MODE+RUN passes through the program since power-on
        self.on_change: Callable[[], None] | None = None
        self._halt = threading.Event()  # STOP: ends the MODE+RUN loop (and a jog)
        self._thread: threading.Thread | None = None
        self._running = False  # the MODE+RUN loop is playing
        self._stopped = False  # the last jog was stopped part-way
        self._jogging = False  # a jog is under way; more jog keys queue behind it
        self._pending: deque[tuple[str, tuple[int, ...]]] = deque()
        self._jog_lock = threading.Lock()

    @property
    def running(self) -> bool:
        """Is MODE+RUN looping the program?"""
        return self._running

    @property
    def busy(self) -> bool:
        """Is the pendant moving the arm (a jog or MODE+RUN)?"""
        t = self._thread
        return t is not None and t.is_alive()

    # --- the keys --------------------------------------------------------------------------

    def clear(self) -> str:
        """MODE+CLEAR: empty the program memory."""
        with self._motors("MODE+CLEAR"):
            n = len(self.arm.memory)
            self.arm.clear_memory()
        return f"program memory cleared ({_steps(n)} were stored)"

    def zero(self) -> str:
        """MODE+ZERO: the counters become 0 where the arm stands (calibrate at home)."""
        with self._motors("MODE+ZERO"):
            was = self.arm.counters
            self.arm.counters = (0,) * 6
        return f"counters zeroed (they were {_csv(was)})"

    def stop(self) -> str:
        """STOP: a move in progress (the host's or the pendant's) stops where it is; MODE+RUN
        ends. Heard at any time; with nothing moving it does nothing."""
        moving = self.arm.moving or self.busy
        self._halt.set()  # before the interrupt: a loop between moves sees it (arm._move)
        self.arm.pendant_stop()
        t = self._thread
        if t is not None and t is not threading.current_thread():
            t.join(timeout=5)
        if not moving:
            return f"nothing was moving; counters {_csv(self.arm.counters)}"
        return f"stopped; counters {_csv(self.arm.counters_now())}"

    def jog(self, joint: int, n: int, *, wait: bool = False) -> str:
        """A jog key: ``n`` half-steps of ``joint`` (1 trunk ... 6 grip) at the arm's default
        speed. Keys pressed while the pendant jogs follow the jog under way, in order (a held
        key); refused (nothing moves) while the host or MODE+RUN moves the arm, or if a
        counter would leave the 16-bit range."""
        deltas = jog_deltas(joint, n)
        if n == 0:
            raise PendantError("jog by 0 half-steps does nothing: give N, e.g. jog 1 100")
        name = f"{JOINTS[joint - 1]} {n:+d} half-steps"
        with self._jog_lock:
            queued = self._jogging
            if queued:
                self._pending.append((name, deltas))
        if not queued:
            self._start_jog(name, deltas)
        if not wait:
            return f"jogging {name}" + (" (after the jog under way)" if queued else "")
        self._join()
        reached = self.arm.counters
        if self._stopped:
            return f"jog {name} stopped part-way; counters {_csv(reached)}"
        return f"jogged {name}; counters {_csv(reached)}"

    def _start_jog(self, name: str, deltas: tuple[int, ...]) -> None:
        key = f"the {name.split()[0]} key"
        if self.busy and not self._running:
            self._join()  # a jog just ending still holds the motors for a moment
        with self._motors(key) as claim:
            _target(self.arm.counters, deltas, name)  # out of range: refused, nothing moves
            with self._jog_lock:
                self._jogging = True
                self._pending = deque([(name, deltas)])
            self._start(self._jog_loop, claim)

    def _jog_loop(self) -> None:
        speed = self.arm.profile.speed.default
        while True:
            with self._jog_lock:
                if not self._pending or self._halt.is_set():
                    self._jogging = False
                    self._pending.clear()
                    return
                name, deltas = self._pending.popleft()
            try:
                target = _target(self.arm.counters, deltas, name)
            except PendantError:
                continue  # a later key of a burst that would overflow: skipped
            if not self.arm.move_counters(target, speed, halt=self._halt):
                self._stopped = True

    def run(self) -> str:
        """MODE+RUN: play the stored program from step 1, again and again, until STOP."""
        claim = self._motors("MODE+RUN")
        with claim:
            program = [r for r in self.arm.memory if r.opcode == OPCODE_MOVE]
            if not program:
                raise PendantError("the program memory is empty: nothing to run")
            self._start(self._loop, claim)
        return f"running the stored program ({_steps(len(program))}) in a loop until stop"

    def status(self) -> str:
        """Counters, memory and what moves, on one line."""
        doing = "running the program" if self.running else "moving" if self.arm.moving else "idle"
        return (
            f"counters {_csv(self.arm.counters_now())}; memory {_steps(len(self.arm.memory))}"
            f"; {doing}"
        )

    # --- inside ------------------------------------------------------------------------------

    def _motors(self, key: str) -> _MotorClaim:
        return _MotorClaim(self.arm, key)

    def _start(self, work: Callable[[], object], claim: _MotorClaim) -> None:
        """Run ``work`` on the pendant's thread, which keeps the motors until it ends."""
        self._halt.clear()
        self._stopped = False
        claim.keep()  # released by the thread, not by the ``with`` that claimed it

        def body() -> None:
            try:
                work()
            finally:
                self._running = False
                self.arm.release_motors()
                if self.on_change is not None:
                    self.on_change()

        self._running = work == self._loop
        self._thread = threading.Thread(target=body, name="virtual-pendant", daemon=True)
        self._thread.start()

    def _join(self) -> None:
        t = self._thread
        if t is not None:
            t.join()

    def _loop(self) -> None:
        while not self._halt.is_set():
            program = [r for r in self.arm.memory if r.opcode == OPCODE_MOVE]
            if not program:
                return
            t0 = time.monotonic()
            for record in program:
                if not self.arm.move_counters(record.positions, record.speed, halt=self._halt):
                    return  # STOP (or the power went off)
            self.passes += 1
            rest = MIN_PASS_S - (time.monotonic() - t0)
            if rest > 0:
                self._halt.wait(rest)


class _MotorClaim:
    """``with`` the arm's motors held (or ``PendantError`` if something moves them)."""

    def __init__(self, arm: VirtualTeachMover, key: str) -> None:
        self.arm = arm
        self.key = key
        self._kept = False

    def keep(self) -> None:
        self._kept = True

    def __enter__(self) -> _MotorClaim:
        if not self.arm.claim_motors():
            raise PendantError(f"{self.key}: the arm is moving; press STOP first")
        return self

    def __exit__(self, *exc: object) -> None:
        if not self._kept or exc[0] is not None:
            self.arm.release_motors()


def execute(pendant: Pendant, line: str) -> str:
    """One text command (``clear``, ``zero``, ``run``, ``stop``, ``jog J N``, ``status``):
    the one-line reply, ``ok ...`` or ``error: ...``. A bad command changes nothing. A jog's
    reply comes when it is over, so a script's next command sees where it ended."""
    words = line.strip().lower().split()
    if not words:
        return f"error: empty command; use {COMMANDS}"
    word, args = words[0], words[1:]
    try:
        if word == "jog":
            return "ok " + pendant.jog(*_jog_args(args), wait=True)
        action = {
            "clear": pendant.clear,
            "zero": pendant.zero,
            "run": pendant.run,
            "stop": pendant.stop,
            "status": pendant.status,
        }.get(word)
        if action is None:
            return f"error: unknown command {words[0]!r}; use {COMMANDS}"
        if args:
            return f"error: {word} takes nothing after it (got {' '.join(args)!r})"
        return "ok " + action()
    except PendantError as exc:
        return f"error: {exc}"


def _jog_args(args: list[str]) -> tuple[int, int]:
    if len(args) != 2:
        raise PendantError("jog takes a joint and a number of half-steps: jog J N, e.g. jog 3 -200")
    j, n = args
    joint = JOINTS.index(j) + 1 if j in JOINTS else _int(j, "the joint")
    return joint, _int(n, "the half-steps")


def _int(text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise PendantError(f"{what} must be a whole number, got {text!r}") from None


def _target(counters: tuple[int, ...], deltas: tuple[int, ...], name: str) -> tuple[int, ...]:
    target = tuple(c + d for c, d in zip(counters, deltas, strict=True))
    if any(not INT16_MIN <= t <= INT16_MAX for t in target):
        raise PendantError(
            f"jog {name}: a counter would pass {INT16_MIN}..{INT16_MAX}; nothing moved"
        )
    return target


def _csv(values) -> str:
    return ",".join(str(v) for v in values)


def _steps(n: int) -> str:
    return f"{n} step{'' if n == 1 else 's'}"
