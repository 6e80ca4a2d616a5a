"""The arm lane: jobs run one at a time, in order, on a worker thread. No Textual.

At most one serial exchange is ever in flight, and the UI thread never waits on the port. A
keyed job (a live-link move) replaces a waiting job with the same key, so a burst of jogs ends
with the arm at the latest target instead of replaying each one. ``cancel`` (Esc) drops the
waiting jobs that would move the arm; every dropped job's ``on_drop(why)`` is told why, so
whoever waits for its outcome hears it.
"""

from __future__ import annotations

import logging
import threading
from collections import deque
from collections.abc import Callable

from tm_tui.core.errors import TmTuiError

Job = Callable[[], None]
Dropped = Callable[[str], None]  # told why a waiting job will never run
log = logging.getLogger(__name__)


class JobDroppedError(TmTuiError):
    """A job that waited on the lane was dropped (Esc, a disconnect) before it ran."""


def thread_spawn(fn: Job) -> None:
    threading.Thread(target=fn, name="tm-tui-arm", daemon=True).start()


class ArmLane:
    """Runs jobs one at a time on a worker. A keyed job replaces a waiting one with its key;
    ``cancel`` drops the waiting jobs that would move the arm (reads and connecting stay);
    a dropped job's ``on_drop(why)`` is called, so whoever waits for its outcome hears it."""

    def __init__(self, spawn: Callable[[Job], None] = thread_spawn):
        self._spawn = spawn
        self._lock = threading.Lock()
        self._jobs: deque[tuple[str | None, Job, bool, Dropped | None]] = deque()
        self._running = False
        self._running_motion = False  # the job on the worker now moves the arm
        self.idle = threading.Event()
        self.idle.set()

    def submit(
        self,
        job: Job,
        key: str | None = None,
        *,
        motion: bool = False,
        on_drop: Dropped | None = None,
    ) -> None:
        with self._lock:
            for i, (k, _, m, _) in enumerate(self._jobs):
                if key is not None and k == key:
                    # coalesce: the newest, in the old one's place
                    self._jobs[i] = (key, job, m, on_drop)
                    break
            else:
                self._jobs.append((key, job, motion, on_drop))
            start = not self._running
            self._running = True
            self.idle.clear()
        if start:
            self._spawn(self._drain)

    def waiting(self, key: str) -> bool:
        with self._lock:
            return any(k == key for k, _, _, _ in self._jobs)

    def _drain(self) -> None:
        while True:
            with self._lock:
                if not self._jobs:
                    self._running = False
                    self.idle.set()
                    return
                _, job, motion, _ = self._jobs.popleft()
                self._running_motion = motion
            try:
                job()
            except Exception:  # a job reports its own errors; this only keeps the lane alive
                log.exception("an arm job failed")
            finally:
                self._running_motion = False

    def clear(self, why: str = "the port was closed before it ran") -> int:
        """Drop every waiting job (the one running finishes); returns how many were dropped."""
        with self._lock:
            dropped = list(self._jobs)
            self._jobs.clear()
        return _tell_dropped(dropped, why)

    def cancel(self, why: str = "stopped (Esc) before it started") -> int:
        """Drop every waiting job that moves the arm (the one running finishes); returns how
        many were dropped."""
        with self._lock:
            keep = deque(j for j in self._jobs if not j[2])
            dropped = [j for j in self._jobs if j[2]]
            self._jobs = keep
        return _tell_dropped(dropped, why)

    @property
    def busy(self) -> bool:
        return not self.idle.is_set()

    def moving(self) -> bool:
        """Is a job that moves the arm running or waiting (what Esc would stop)?"""
        with self._lock:
            return self._running_motion or any(j[2] for j in self._jobs)


def _tell_dropped(jobs, why: str) -> int:
    for *_, on_drop in jobs:  # outside the lane's lock: a callback may submit again
        if on_drop is not None:
            try:
                on_drop(why)
            except Exception:  # one listener's failure must not keep the others uninformed
                log.exception("a dropped job's callback failed")
    return len(jobs)
