"""Shared by the tests that talk to the virtual arm: a virtual arm on a real pty, ArmOperations
with the real safety check, a recorder of the wire, and waiting without sleeping longer than
needed (in a thread, or in a running app's event loop)."""

from __future__ import annotations

import asyncio
import time
from contextlib import contextmanager
from functools import partial

from tests.wire import SPEEDUP, Wire
from tm_tui.core.arm import default_profile
from tm_tui.core.safety import check_move
from tm_tui.core.steps import relative_steps, steps_from_joints
from tm_tui.protocol.operations import ArmOperations, Timing

__all__ = [
    "SPEEDUP",
    "Wire",
    "arm_connected",
    "checked_ops",
    "connected_session",
    "into_the_table",
    "until",
    "wait_for",
]


def checked_ops(link, profile=None, speedup: float = SPEEDUP) -> ArmOperations:
    """ArmOperations as the app makes them: every move checked by core.safety."""
    profile = profile or default_profile()
    timing = Timing(margin_s=0.5, time_scale=1 / speedup, dump_idle_s=0.05)
    return ArmOperations(link, profile, partial(check_move, profile), timing=timing)


def into_the_table(profile, here=(0,) * 6) -> tuple[int, ...]:
    """@STEP counts from ``here`` to the arm pointing 35 deg down: the hand goes into the table."""
    target = steps_from_joints(profile, (0, -35, 0, 0, 0), 0)
    return relative_steps(target, here)


def wait_for(predicate, timeout: float = 10.0, what: str = "the condition") -> bool:
    """Wait (in short naps) until ``predicate()`` is true; fail the test after ``timeout``."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.005)
    return True


async def until(cond, timeout: float = 10.0) -> bool:
    """Let a running app's event loop work until ``cond()`` holds; False after ``timeout``
    seconds (the test asserts it)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        await asyncio.sleep(0.01)
    return False


async def arm_connected(app) -> bool:
    """The app's virtual arm has connected and waits for a command."""
    from tm_tui.workbench.session import ArmState

    return await until(lambda: app.session.connection.state is ArmState.IDLE)


@contextmanager
def connected_session(speedup: float):
    """A session attached to an ArmController on the in-process virtual arm, connected."""
    from tm_tui.workbench.controller import ArmController
    from tm_tui.workbench.session import ArmState, Session

    session = Session()
    ctl = ArmController(session, speedup=speedup, line_rate=False)
    session.attach(ctl)
    ctl.connect()
    try:
        wait_for(lambda: session.connection.state is ArmState.IDLE, 10, "the arm to connect")
        yield session, ctl
    finally:
        ctl.close()
