"""The arm controller: the session's way to the arm (virtual or real). No Textual.

Every serial exchange runs as a job on one lane: jobs run one at a time, in order, on a worker
thread (the app's ``spawn`` starts a Textual thread worker), so at most one command is ever in
flight and the UI thread never waits on the port. A new live-link move replaces a move that is
still waiting, so a burst of jogs ends with the arm at the latest target, not replaying each
one. Results go back to the session through ``post`` (the app's hop onto the UI thread).
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from tm_tui.ui.session import ArmState, Connection, Session

Job = Callable[[], None]


def _thread_spawn(fn: Job) -> None:
    threading.Thread(target=fn, name="tm-tui-arm", daemon=True).start()


class ArmLane:
    """Runs jobs one at a time on a worker; a keyed job replaces a waiting one with its key."""

    def __init__(self, spawn: Callable[[Job], None] = _thread_spawn):
        self._spawn = spawn
        self._lock = threading.Lock()
        self._jobs: deque[tuple[str | None, Job]] = deque()
        self._running = False
        self.idle = threading.Event()
        self.idle.set()

    def submit(self, job: Job, key: str | None = None) -> None:
        with self._lock:
            for i, (k, _) in enumerate(self._jobs):
                if key is not None and k == key:
                    self._jobs[i] = (key, job)  # coalesce: the newest wins, in the old one's place
                    break
            else:
                self._jobs.append((key, job))
            start = not self._running
            self._running = True
            self.idle.clear()
        if start:
            self._spawn(self._drain)

    def _drain(self) -> None:
        while True:
            with self._lock:
                if not self._jobs:
                    self._running = False
                    self.idle.set()
                    return
                _, job = self._jobs.popleft()
            job()

    def cancel(self) -> int:
        """Drop every waiting job (the one running finishes); returns how many were dropped."""
        with self._lock:
            n = len(self._jobs)
            self._jobs.clear()
            return n

    @property
    def busy(self) -> bool:
        return not self.idle.is_set()


@dataclass
class ArmStats:
    """What the controller sent, for the user and the tests."""

    moves: int = 0
    coalesced: int = 0
    reads: int = 0


class ArmController:
    """Connects to the arm and runs the session's requests on it, one command at a time."""

    def __init__(
        self,
        session: Session,
        *,
        port: str | None = None,
        baud: int | None = None,
        spawn: Callable[[Job], None] = _thread_spawn,
        post: Callable[[Job], None] = lambda fn: fn(),
        speedup: float = 1.0,
    ):
        self.session = session
        self.profile = session.profile
        self.port = port
        self.baud = baud or self.profile.serial.baud
        self.speedup = speedup
        self._post = post
        self.lane = ArmLane(spawn)
        self.server = None  # the virtual arm, when no port was given
        self.link = None
        self.ops = None
        self.stats = ArmStats()
        self._stop = threading.Event()
        self._closed = False
        self.kind = "port" if port else "virtual"

    # --- what the session asks (each returns at once; the work runs on the lane) --------------

    def connect(self) -> None:
        self._tell(Connection(self.kind, self.port or "", ArmState.CONNECTING, "connecting"))
        self.lane.submit(self._connect_job)

    def move(self, q_deg: Sequence[float], grip_mm: float) -> None:
        q = tuple(float(v) for v in q_deg)
        self.lane.submit(lambda: self._move_job(q, float(grip_mm), read_first=False), key="move")

    def implement(self, q_deg: Sequence[float], grip_mm: float) -> None:
        q = tuple(float(v) for v in q_deg)
        self.lane.submit(lambda: self._move_job(q, float(grip_mm), read_first=True))

    def read(self, adopt: bool = False) -> None:
        self.lane.submit(lambda: self._read_job(adopt))

    def stop(self) -> None:
        """Drop waiting moves and stop any running sequence between steps."""
        dropped = self.lane.cancel()
        self._stop.set()
        if self.ops is not None and hasattr(self.ops, "stop"):
            self.ops.stop()
        self.stats.coalesced += dropped
        # a fresh read after the current move shows where the arm came to rest
        if self.ops is not None and not self._closed:
            self.lane.submit(self._after_stop_job)

    def close(self) -> None:
        """Close the port and the virtual arm (never waits for the worker)."""
        if self._closed:
            return
        self._closed = True
        self.lane.cancel()
        self._stop.set()
        link, server = self.link, self.server
        self.link = self.ops = self.server = None
        for thing in (link, server):
            if thing is not None:
                try:
                    thing.close()
                except Exception:
                    pass

    # --- jobs (on the worker) ------------------------------------------------------------------

    def _tell(self, connection: Connection) -> None:
        self._post(lambda: self.session.set_connection(connection))

    def _state(self, state: ArmState, message: str | None = None) -> None:
        self._post(lambda: self.session.set_arm_state(state, message))

    def _say(self, text: str, level: str = "info") -> None:
        self._post(lambda: self.session.say(text, level))

    def _connect_job(self) -> None:
        device = self.port
        try:
            from tm_tui.protocol.link import Link
            from tm_tui.protocol.operations import ArmOperations

            if device is None:
                from tm_tui.emulator import start_virtual_arm

                self.server = start_virtual_arm(self.profile, speedup=self.speedup)
                device = self.server.port
            self.link = Link.open(device, self.baud, exclusive=True)
            self.ops = ArmOperations(self.link, self.profile)  # the profile's safety check
            q_deg, grip = self._read_pose()
        except Exception as exc:  # a port that will not open: say why, stay disconnected
            self._tell(Connection(self.kind, self.port or "", ArmState.ERROR, _why(exc)))
            self.close()
            return
        self._tell(Connection(self.kind, device, ArmState.IDLE, "connected"))
        self._post(lambda: self.session.set_actual(q_deg, grip))

    def _read_pose(self) -> tuple[tuple[float, ...], float]:
        self.stats.reads += 1
        pos = self.ops.read_position()
        return tuple(pos.q_deg), float(pos.grip_mm)

    def _read_job(self, adopt: bool) -> None:
        if self.ops is None:
            return
        try:
            q_deg, grip = self._read_pose()
        except Exception as exc:
            self._state(ArmState.ERROR, _why(exc))
            return

        def deliver() -> None:
            self.session.set_actual(q_deg, grip)
            if adopt:
                self.session.adopt_actual()

        self._post(deliver)

    def _move_job(self, q_deg: tuple[float, ...], grip: float, *, read_first: bool) -> None:
        if self.ops is None:
            return
        self._stop.clear()
        self._state(ArmState.MOVING)
        try:
            if read_first:
                # the report's Implement Current Position: where is the arm really?
                start_q, start_grip = self._read_pose()
                self._post(lambda: self.session.set_actual(start_q, start_grip))
            self.ops.move_to(q_deg, grip, self.session.speed)
            self.stats.moves += 1
            q_now, grip_now = self._read_pose()
        except Exception as exc:
            self._state(ArmState.ERROR, _why(exc))
            self._say(f"the move was not made: {_why(exc)}", "error")
            return
        self._post(lambda: self.session.set_actual(q_now, grip_now))
        self._state(ArmState.IDLE, "")

    def _after_stop_job(self) -> None:
        self._stop.clear()
        self._read_job(adopt=False)
        self._state(ArmState.IDLE, "stopped")


def _why(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    return text
