"""Fixtures: a virtual TeachMover on a real pty, the real Link opened on its slave device."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from tests.wire import SPEEDUP, Wire
from tm_tui.core.arm import default_profile
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.link import Link
from tm_tui.protocol.operations import ArmOperations, Timing

__all__ = ["SPEEDUP", "WP", "Wire"]


@dataclass(frozen=True)
class WP:
    """A waypoint as the program helper defines one (q_deg, grip_mm, speed)."""

    q_deg: tuple[float, ...]
    grip_mm: float = 0.0
    speed: int | None = None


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
