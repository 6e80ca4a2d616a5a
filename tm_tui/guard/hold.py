"""One driver at a time: the first client to move the arm holds it until it disconnects or has
sent nothing for ``idle_release_s``; meanwhile the others may read but not move.

Nothing ticks: an idle holder is let go when the next client asks for the arm, so an idle guard
uses no CPU.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Holder:
    """Who drives the arm, and since when (``since``: wall-clock time, for people)."""

    client: str
    since: float

    @property
    def since_text(self) -> str:
        return time.strftime("%H:%M:%S", time.localtime(self.since))


class DriverHold:
    """The hold on the arm. Thread-safe."""

    def __init__(
        self,
        idle_release_s: float,
        *,
        clock: Callable[[], float] = time.monotonic,
        wall: Callable[[], float] = time.time,
    ):
        self.idle_release_s = float(idle_release_s)
        self._clock = clock
        self._wall = wall
        self._lock = threading.Lock()
        self._holder: Holder | None = None
        self._last_active = 0.0

    def holder(self) -> Holder | None:
        """Who holds the arm now (an idle holder has let go)."""
        with self._lock:
            return self._current()

    def _current(self) -> Holder | None:
        h = self._holder
        if h is not None and self._clock() - self._last_active > self.idle_release_s:
            self._holder = h = None
        return h

    def blocker(self, client: str) -> Holder | None:
        """The other client holding the arm, or None when ``client`` may drive it."""
        with self._lock:
            h = self._current()
            return h if h is not None and h.client != client else None

    def take(self, client: str) -> Holder:
        """``client`` drives the arm (it may: ``blocker`` said so); returns the hold."""
        with self._lock:
            h = self._current()
            if h is None or h.client != client:
                h = self._holder = Holder(client, self._wall())
            self._last_active = self._clock()
            return h

    def touch(self, client: str) -> None:
        """``client`` sent a line: a holder that is busy is not idle."""
        with self._lock:
            if self._holder is not None and self._holder.client == client:
                self._last_active = self._clock()

    def release(self, client: str) -> bool:
        """``client`` left; True if it held the arm."""
        with self._lock:
            if self._holder is not None and self._holder.client == client:
                self._holder = None
                return True
            return False
