"""Shared by the protocol and UI tests: how fast the virtual arm moves, and a wire recorder."""

from __future__ import annotations

import threading

SPEEDUP = 400.0  # a 2000-half-step move takes 10 ms instead of 4 s


class Wire:
    """Every byte the Link sent and received, as the serial console would see it."""

    def __init__(self) -> None:
        self.events: list[tuple[str, bytes, float]] = []
        self._lock = threading.Lock()

    def __call__(self, direction: str, data: bytes, ts: float) -> None:
        with self._lock:
            self.events.append((direction, data, ts))

    def sent(self) -> list[bytes]:
        """Command lines sent, one per line (each write is one whole line)."""
        with self._lock:
            return [d for k, d, _ in self.events if k == "tx"]

    def received(self) -> bytes:
        with self._lock:
            return b"".join(d for k, d, _ in self.events if k == "rx")

    def clear(self) -> None:
        with self._lock:
            self.events.clear()
