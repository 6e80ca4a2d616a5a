"""The arm controller: the session's way to the arm (virtual or real). No Textual.

Every serial exchange runs as a job on one lane (``lane.py``): jobs run one at a time, in
order, on a worker thread (the app's ``spawn`` starts a Textual thread worker), so at most one
command is ever in flight and the UI thread never waits on the port. A new live-link move
replaces a move that is still waiting, so a burst of jogs ends with the arm at the latest
target, not replaying each one. Results go back as typed events (``events.py``: ``ArmMoved``,
``ConnectionChanged``, ``JobFinished``, ...) handed to the one ``sink`` it was given (the app's
hop onto the UI thread; without one, each is applied to the session at once).

The serial console uses the same lane: ``run(job)`` runs ``job(ops)`` after whatever is queued
(so a hand-typed command never interleaves with a Command-pane move), ``add_listener`` hears
every byte of every link the controller opens, ``reconnect`` / ``disconnect`` change the port,
and ``set_symbol`` picks the arm on a daisy chain.
"""

from __future__ import annotations

import contextlib
import logging
import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from tm_tui.core.errors import TmTuiError
from tm_tui.workbench.events import (
    ArmEvent,
    ArmMoved,
    ArmStateChanged,
    ConnectionChanged,
    JobFinished,
    Progress,
    Said,
    Sink,
)
from tm_tui.workbench.lane import ArmLane, Dropped, Job, JobDroppedError, thread_spawn
from tm_tui.workbench.session import ArmState, Connection, Session

if TYPE_CHECKING:
    from tm_tui.protocol.link import LineSettings, Listener
    from tm_tui.protocol.operations import ArmOperations

log = logging.getLogger(__name__)
CLOSE_WAIT_S = 5.0  # how long a disconnect waits for the old port to close (it never blocks the UI)


@dataclass
class ArmStats:
    """What the controller sent, for the user and the tests."""

    moves: int = 0
    coalesced: int = 0
    reads: int = 0


class ArmController:
    """Connects to the arm and runs the session's requests on it, one command at a time.

    Other panes use the same lane: ``submit(fn)`` runs ``fn(ops)`` (an ``ArmOperations``) on
    the worker, after whatever is already queued; ``link`` is the open ``Link`` (add a listener
    to see the bytes); ``cancel`` is the event Esc sets, which ``run_sequence`` looks at
    between moves.
    """

    def __init__(
        self,
        session: Session,
        *,
        port: str | None = None,
        baud: int | None = None,
        spawn: Callable[[Job], None] = thread_spawn,
        sink: Sink | None = None,
        speedup: float = 1.0,
        line_rate: bool = True,
    ):
        self.session = session
        self.profile = session.profile
        self.port = port
        self.baud = baud or self.profile.serial.baud
        self.line: LineSettings | None = None  # data bits, parity, stop bits (None: 8N1)
        self.symbol = self.profile.serial.command_symbol  # which arm on a daisy chain
        self.speedup = speedup
        self.line_rate = line_rate  # the virtual arm answers at the baud rate, like a real one
        self._sink: Sink = sink or (lambda event: event.apply(session))
        self.lane = ArmLane(spawn)
        self.server = None  # the virtual arm, when no port was given
        self.link = None
        self.ops = None
        self.stats = ArmStats()
        self.cancel = threading.Event()
        self._closed = False
        self.kind = "port" if port else "virtual"
        self._listeners: list[Listener] = []
        self._closing_links: list[threading.Thread] = []
        self.guard = None  # a tm-tui guard's last GuardStatus, when one stands before the arm

    # --- what the session asks (each returns at once; the work runs on the lane) --------------

    def connect(self) -> None:
        self._tell(Connection(self.kind, self.port or "", ArmState.CONNECTING, "connecting"))
        self.lane.submit(self._connect_job)

    def move(self, q_deg: Sequence[float], grip_mm: float) -> None:
        """A live-link move: replaces a move still waiting, so the arm ends at the newest."""
        q = tuple(float(v) for v in q_deg)
        g = float(grip_mm)
        if self.lane.waiting("move"):
            self.stats.coalesced += 1
        self.lane.submit(lambda: self._move_job(q, g, read_first=False), key="move", motion=True)

    def implement(self, q_deg: Sequence[float], grip_mm: float) -> None:
        """The report's Implement Current Position: read the arm, check the path, move."""
        q = tuple(float(v) for v in q_deg)
        self.lane.submit(lambda: self._move_job(q, float(grip_mm), read_first=True), motion=True)

    def moving(self) -> bool:
        """Is the arm moving, or a move queued for it?"""
        return self.lane.moving()

    def read(self, adopt: bool = False) -> None:
        self.lane.submit(lambda: self._read_job(adopt))

    def submit(self, fn: Callable[[object], None], *, motion: bool = True) -> None:
        """Run ``fn(ops)`` on the arm lane (nothing else talks to the port meanwhile).
        ``motion`` jobs are the ones Esc drops while they wait."""

        def job() -> None:
            if self.ops is not None:
                fn(self.ops)

        self.lane.submit(job, motion=motion)

    def run_sequence(
        self,
        waypoints: Sequence,
        speed: int | None = None,
        progress: Callable[[int, int], None] | None = None,
        done: Callable[[object], None] | None = None,
    ) -> None:
        """Home, then each waypoint (checked as a whole first); Esc ends it between moves.
        ``progress(done, total)`` and ``done(result or exception)`` run on the UI thread."""
        wps = list(waypoints)
        self.cancel.clear()
        self.lane.submit(
            lambda: self._sequence_job(wps, speed, progress, done),
            motion=True,
            on_drop=self._dropped(done),
        )

    # --- programs (the Waypoints pane) ---------------------------------------------------------

    def download(
        self,
        waypoints: Sequence,
        speed: int | None = None,
        progress: Callable[[int, int], None] | None = None,
        done: Callable[[object], None] | None = None,
        *,
        home_first: bool = False,
    ) -> None:
        """Save to TeachMover: one @QWRITE per waypoint (the whole program checked first), then
        @QDUMP to read it back. ``progress(written, total)`` and ``done(DownloadReport or
        exception)`` run on the UI thread. Writing does not move the arm; ``home_first``
        brings it home first, as the report's program does, and reads the counters to
        confirm it stands there before a step is written (``NotHomeError`` if not)."""
        wps = list(waypoints)
        self.lane.submit(
            lambda: self._download_job(wps, speed, progress, done, home_first),
            motion=True,
            on_drop=self._dropped(done),
        )

    def run_stored(self, done: Callable[[object], None] | None = None) -> None:
        """@RUN: play the program stored in the arm once, every move it makes checked first.
        ``done(ArmPosition or exception)`` runs on the UI thread. Esc cannot stop it (the
        pendant's STOP key does): a stored program runs inside the arm."""
        self.lane.submit(lambda: self._stored_job(done), motion=True, on_drop=self._dropped(done))

    def read_position(self, done: Callable[[object], None]) -> None:
        """Read the counters; ``done(ArmPosition or exception)`` runs on the UI thread."""

        def job() -> None:
            if self.ops is None:
                return
            try:
                self.stats.reads += 1
                pos = self.ops.read_position()
            except Exception as exc:
                self._post(JobFinished(done, exc))
                return
            self._actual(pos)
            self._post(JobFinished(done, pos))

        self.lane.submit(job)

    def stop(self) -> None:
        """Esc: drop waiting moves, end a sequence before its next move. A @STEP under way
        cannot be recalled from the host (the pendant's STOP key can); it finishes."""
        self.stats.coalesced += self.lane.cancel()
        self.cancel.set()
        if self.ops is not None and not self._closed:
            self.lane.submit(lambda: self._read_job(False))  # show where it came to rest

    def close(self) -> None:
        """Close the port and the virtual arm (never waits for the worker)."""
        if self._closed:
            return
        self._closed = True
        with self.lane._lock:
            self.lane._jobs.clear()
        self.cancel.set()
        link, server = self.link, self.server
        self.link = self.ops = self.server = None
        _close_quietly(link)
        _close_quietly(server)

    # --- for the serial console ------------------------------------------------------------

    def add_listener(self, fn: Listener) -> None:
        """Hear every byte sent and received on every link this controller opens, now and
        after a reconnect (``fn(direction, data, timestamp)`` on the link's thread)."""
        if fn not in self._listeners:
            self._listeners.append(fn)
            if self.link is not None:
                self.link.add_listener(fn)

    def remove_listener(self, fn: Listener) -> None:
        if fn in self._listeners:
            self._listeners.remove(fn)
        if self.link is not None:
            self.link.remove_listener(fn)

    def run(
        self,
        job: Callable[[ArmOperations], Any],
        *,
        done: Callable[[Any], None] | None = None,
        failed: Callable[[BaseException], None] | None = None,
        moving: bool = False,
    ) -> None:
        """Run ``job(ops)`` on the lane after whatever is queued; its result goes to ``done``
        (or its exception to ``failed``) on the UI thread. ``moving``: the header shows the
        arm moving meanwhile. A link error also puts the connection in the error state."""

        def lane_job() -> None:
            ops = self.ops
            if ops is None:
                from tm_tui.protocol.errors import LinkError

                err = LinkError("no arm connected: choose a port and connect first")
                if failed is not None:
                    self._post(JobFinished(failed, err))
                return
            if moving:
                self._state(ArmState.MOVING)
            try:
                result = job(ops)
            except Exception as exc:
                self.symbol = ops.symbol  # a job may have changed it (@ARM)
                from tm_tui.protocol.errors import LinkError

                if failed is not None:  # first: the console says why before the header does
                    self._post(JobFinished(failed, exc))
                if isinstance(exc, LinkError):
                    self._state(ArmState.ERROR, _why(exc))
                elif moving:
                    self._state(ArmState.IDLE, "")
                return
            self.symbol = ops.symbol
            if moving:
                self._state(ArmState.IDLE, "")
            if done is not None:
                self._post(JobFinished(done, result))

        # Esc drops a waiting move
        self.lane.submit(lane_job, motion=moving, on_drop=self._dropped(failed))

    def disconnect(self, message: str | None = "disconnected") -> None:
        """Close the port now: waiting jobs are dropped and a command in flight ends at once
        (with ``LinkDisconnectedError``). The virtual arm keeps running, so a reconnect finds
        its counters and program where they were. Never blocks the UI thread. ``message``
        (None: say nothing) is what the header shows once the port is closed."""
        self.lane.clear()
        link = self.link
        if link is not None:
            # Link.close waits for the transaction in flight to notice; not on the UI thread.
            t = threading.Thread(target=link.close, name="tm-tui-close", daemon=True)
            t.start()
            self._closing_links.append(t)

        def after() -> None:
            for t in self._closing_links:
                t.join(CLOSE_WAIT_S)
            self._closing_links = [t for t in self._closing_links if t.is_alive()]
            if self.link is link:
                self.link = self.ops = None
            if message is not None:
                self._tell(Connection(self.kind, self.port or "", ArmState.OFFLINE, message))

        self.lane.submit(after)

    def reconnect(self, port: str | None = None, line: LineSettings | None = None) -> None:
        """Close the current port (if any) and connect to ``port`` (None: the virtual arm)
        with ``line``'s baud and framing (None: the profile's baud, 8N1)."""
        if self._closed:
            return
        self.disconnect(None)
        self.port = port
        self.kind = "port" if port else "virtual"
        self.line = line
        self.baud = line.baud if line is not None else self.profile.serial.baud
        self.connect()

    @property
    def connected(self) -> bool:
        return self.ops is not None and self.link is not None and self.link.is_open

    def set_symbol(self, symbol: str) -> None:
        """Talk to the arm on a daisy chain that answers ``symbol`` from now on. Nothing is
        sent (the arm's own symbol is changed with @ARM); the next job uses it."""
        from tm_tui.protocol.commands import check_symbol

        check_symbol(symbol)
        self.symbol = symbol

        def use() -> None:
            if self.ops is not None:
                self.ops.symbol = symbol

        self.lane.submit(use)

    def _drop_link(self) -> None:
        link, self.link, self.ops = self.link, None, None
        _close_quietly(link)

    # --- jobs (on the worker) ------------------------------------------------------------------

    def _dropped(self, tell: Callable[[Any], None] | None) -> Dropped | None:
        """``on_drop`` for a job whose outcome ``tell`` awaits (on the UI thread)."""
        if tell is None:
            return None

        def on_drop(why: str) -> None:
            err = JobDroppedError(f"{why}; nothing was sent")
            self._post(JobFinished(tell, err))

        return on_drop

    def _post(self, event: ArmEvent) -> None:
        if not self._closed:  # after close nobody is listening
            self._sink(event)

    def _tell(self, connection: Connection) -> None:
        self._post(ConnectionChanged(connection))

    def _state(self, state: ArmState, message: str | None = None, guard: str | None = None) -> None:
        self._post(ArmStateChanged(state, message, guard))

    def _say(self, text: str, level: str = "info") -> None:
        self._post(Said(text, level))

    def _actual(self, pos, *, adopt: bool = False) -> None:
        self._post(ArmMoved(tuple(pos.q_deg), float(pos.grip_mm), adopt))

    def _guard_refused(self, exc: BaseException) -> str | None:
        """Why a guard refused a move (status 2 from a guarded arm), asked from the guard, with
        who holds the arm in the header; None when no guard refused it."""
        if self.guard is None or self.link is None:
            return None
        from tm_tui.protocol.guard_status import explain_refusal

        status = explain_refusal(self.link, exc, self.symbol)
        if status is None:
            return None
        self.guard = status
        self._state(ArmState.IDLE, "", guard=status.summary())
        return exc.__notes__[-1]

    def _guard_moved(self) -> None:
        """A move went through a guard: this session holds the arm now (the guard gives the
        hold to whoever moves first), so the header says so without asking."""
        g = self.guard
        if g is not None and not g.you_hold:
            from dataclasses import replace

            self.guard = replace(g, holder=g.you, refused=None)
            self._state(ArmState.MOVING, None, guard=self.guard.summary())

    def _connect_job(self) -> None:
        device = self.port
        try:
            from tm_tui.protocol.link import LineSettings, Link
            from tm_tui.protocol.operations import ArmOperations, Timing

            if device is None:
                if self.server is None or not self.server.alive:
                    from tm_tui.emulator import start_virtual_arm

                    self.server = start_virtual_arm(
                        self.profile,
                        speedup=self.speedup,
                        line_rate=self.line_rate,
                        baud=self.baud,
                    )
                self.server.baud = self.baud  # it paces its replies at the rate connected with
                device = self.server.port
            line = self.line or LineSettings(self.baud)
            self.link = Link.open(
                device,
                self.baud,
                exclusive=True,
                bytesize=line.bytesize,
                parity=line.parity,
                stopbits=line.stopbits,
            )
            for fn in self._listeners:
                self.link.add_listener(fn)
            # every move is checked from the counters read first (core.safety, the default)
            self.ops = ArmOperations(
                self.link,
                self.profile,
                timing=Timing(time_scale=1.0 / self.speedup),
                on_warning=lambda text: self._say(text, "warning"),
            )
            self.ops.symbol = self.symbol
            self.stats.reads += 1
            pos = self.ops.read_position()
            self.guard = None
            if self.port is not None:  # a port may be a tm-tui guard's: it answers @GUARD
                from tm_tui.protocol.guard_status import ask_guard

                self.guard = ask_guard(self.link, self.symbol)
        except Exception as exc:  # a port that will not open: say why, stay disconnected
            why = _why(exc)
            self._tell(Connection(self.kind, self.port or "", ArmState.ERROR, why))
            self._say(f"no arm: {why}", "error")
            self._drop_link()  # a later reconnect may still succeed
            return
        guard = "" if self.guard is None else self.guard.summary()
        self._tell(Connection(self.kind, device, ArmState.IDLE, "connected", guard))
        self._actual(pos)

    def _read_job(self, adopt: bool) -> None:
        if self.ops is None:
            return
        try:
            self.stats.reads += 1
            pos = self.ops.read_position()
        except Exception as exc:
            self._state(ArmState.ERROR, _why(exc))
            self._say(f"could not read the arm: {_why(exc)}", "error")
            return
        self._actual(pos, adopt=adopt)

    def _move_job(self, q_deg: tuple[float, ...], grip: float, *, read_first: bool) -> None:
        if self.ops is None:
            if read_first:
                self._say("implement failed: the arm was disconnected; nothing was sent", "error")
            return
        self._state(ArmState.MOVING)
        try:
            if read_first:
                # Implement: show where the arm really is before it moves
                self.stats.reads += 1
                self._actual(self.ops.read_position())
            # move_to reads the counters, checks the path from there (core.safety) and only
            # then sends one @STEP; a refused move sends nothing
            pos = self.ops.move_to(q_deg, grip, self.session.speed)
            self.stats.moves += 1
            self._guard_moved()
        except Exception as exc:
            why = _why(exc)
            refused = getattr(exc, "move", None) is not None
            guard_why = self._guard_refused(exc)
            if guard_why is not None:
                why, refused = guard_why, True
            self._state(ArmState.IDLE if refused else ArmState.ERROR, "" if refused else why)
            if read_first:  # Implement: the status said "implementing": say how it ended
                what = "not implemented, the move was refused" if refused else "implement failed"
            else:
                what = "refused" if refused else "the move failed"
            self._say(f"{what}: {why}", "error")
            return
        self._actual(pos)
        self._state(ArmState.IDLE, "")
        if read_first:
            self._say("implemented: the arm stands at the current pose")

    def _sequence_job(self, wps, speed, progress, done) -> None:
        if self.ops is None:
            return
        self._state(ArmState.MOVING)

        def step(i: int, n: int) -> None:
            if progress is not None:
                self._post(Progress(progress, i, n))

        try:
            result = self.ops.run_sequence(wps, speed, progress=step, cancel=self.cancel)
        except Exception as exc:
            guard_why = self._guard_refused(exc)
            if guard_why is None:
                self._state(ArmState.ERROR, _why(exc))
            self._say(f"the sequence stopped: {guard_why or _why(exc)}", "error")
            if done is not None:
                self._post(JobFinished(done, exc))
            return
        self._actual(result.position)
        self._guard_moved()
        self._state(ArmState.IDLE, "stopped" if result.cancelled else "")
        if done is not None:
            self._post(JobFinished(done, result))

    def _download_job(self, wps, speed, progress, done, home_first: bool = False) -> None:
        if self.ops is None:
            return

        def step(i: int, n: int) -> None:
            if progress is not None:
                self._post(Progress(progress, i, n))

        try:
            self.ops.program_records(wps, speed)  # too long, unreachable: before anything moves
            self._confirm_home(speed, move=home_first)
            report = self.ops.download(wps, speed, progress=step, verify=True)
        except Exception as exc:
            # a refusal (too long, unsafe; or a guard's, its reason added to exc) leaves the
            # link as it was
            if self._guard_refused(exc) is None and _link_fault(exc):
                self._state(ArmState.ERROR, _why(exc))
            if done is not None:
                self._post(JobFinished(done, exc))
            return
        if done is not None:
            self._post(JobFinished(done, report))

    def _confirm_home(self, speed: int | None, *, move: bool) -> None:
        """Save to TeachMover's first step: bring the arm home (``move``; the path checked
        from where it stands) and read the counters to confirm it is there before a step is
        written. Without ``move`` it only reads, and says so if the arm is elsewhere: MODE+RUN
        then plays step 1 from there."""
        from tm_tui.core.steps import steps_from_joints

        ops = self.ops
        home = steps_from_joints(self.profile, self.profile.home_deg, self.profile.grip.min_mm)
        self.stats.reads += 1
        pos = ops.read_position()
        if move and pos.steps != home:
            self._state(ArmState.MOVING)
            try:
                # checked from where it stands, one @STEP (a refusal sends none)
                ops.move_steps(home, speed, start=pos.steps)
                self.stats.moves += 1
            finally:
                self._state(ArmState.IDLE, "")
            self.stats.reads += 1
            pos = ops.read_position()  # the counters say where it is, not the plan
        self._actual(pos)
        if pos.steps == home:
            return
        from tm_tui.protocol.decode import describe_joints

        where = describe_joints(self.profile, pos.steps)
        if move:
            raise NotHomeError(
                f"the arm did not reach home: its counters read {_csv(pos.steps)} ({where}); "
                "was it stopped from the pendant? Nothing was written"
            )
        self._say(
            f"the arm stands away from home ({where}): MODE+RUN plays step 1 from there",
            "warning",
        )

    def _stored_job(self, done) -> None:
        if self.ops is None:
            return
        self._state(ArmState.MOVING)
        try:
            pos = self.ops.run_stored()
        except Exception as exc:
            fault = self._guard_refused(exc) is None and _link_fault(exc)
            self._state(ArmState.ERROR if fault else ArmState.IDLE, _why(exc) if fault else "")
            if done is not None:
                self._post(JobFinished(done, exc))
            return
        self._actual(pos)
        self._state(ArmState.IDLE, "")
        if done is not None:
            self._post(JobFinished(done, pos))


class NotHomeError(TmTuiError):
    """Save to TeachMover brought the arm home, but its counters say it is not there."""


def _csv(values: Sequence[int]) -> str:
    return ",".join(str(v) for v in values)


def _link_fault(exc: BaseException) -> bool:
    """True for a failure of the link or the arm (not a refusal before anything was sent)."""
    from tm_tui.protocol.errors import ArmStatusError, LinkError, ProtocolError

    return isinstance(exc, LinkError | ArmStatusError | ProtocolError)


def _why(exc: BaseException) -> str:
    return str(exc) or type(exc).__name__


def _close_quietly(thing: object) -> None:
    """Close a link or the virtual arm on the way out: a port that is already gone (unplugged)
    has nothing left to say, and the caller is tearing down anyway."""
    if thing is not None:
        with contextlib.suppress(Exception):
            thing.close()  # type: ignore[attr-defined]
