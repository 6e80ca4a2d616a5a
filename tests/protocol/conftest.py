"""Fixtures: a virtual TeachMover on a real pty, the real Link opened on its slave device."""

from __future__ import annotations

import threading
from dataclasses import dataclass

import pytest

from tm_tui.core.arm import default_profile
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.link import Link
from tm_tui.protocol.operations import ArmOperations, Timing

SPEEDUP = 400.0  # a 2000-half-step move takes 10 ms instead of 4 s


@dataclass(frozen=True)
class WP:
    """A waypoint as the program helper defines one (q_deg, grip_mm, speed)."""

    q_deg: tuple[float, ...]
    grip_mm: float = 0.0
    speed: int | None = None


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
        return [d for k, d, _ in self.events if k == "tx"]

    def received(self) -> bytes:
        return b"".join(d for k, d, _ in self.events if k == "rx")

    def clear(self) -> None:
        with self._lock:
            self.events.clear()


class RecordingCheck:
    """A safety hook that records every move it is asked about and can refuse one."""

    def __init__(self) -> None:
        self.moves: list[tuple[tuple[int, ...], tuple[int, ...]]] = []
        self.from_actual: list[bool] = []
        self.refuse: Exception | None = None
        self.refuse_at: int | None = None

    def __call__(self, start, end, *, from_actual: bool) -> None:
        self.moves.append((tuple(start), tuple(end)))
        self.from_actual.append(from_actual)
        if self.refuse is not None and (
            self.refuse_at is None or len(self.moves) - 1 == self.refuse_at
        ):
            raise self.refuse


@pytest.fixture
def profile():
    return default_profile()


@pytest.fixture
def server(profile):
    with start_virtual_arm(profile, speedup=SPEEDUP) as srv:
        yield srv


@pytest.fixture
def wire():
    return Wire()


@pytest.fixture
def link(server, wire):
    lk = Link.open(server.port, listener=wire)
    yield lk
    lk.close()


@pytest.fixture
def check():
    return RecordingCheck()


@pytest.fixture
def ops(link, profile, check):
    timing = Timing(margin_s=0.3, time_scale=1 / SPEEDUP, dump_idle_s=0.05)
    return ArmOperations(link, profile, check, timing=timing)
