"""Shared by the serial console's tests: a virtual arm on a real pty, ArmOperations with the real
safety check, a recorder of the wire, and waiting without sleeping longer than needed."""

from __future__ import annotations

import time
from functools import partial

from tests.wire import SPEEDUP, Wire
from tm_tui.core.arm import default_profile
from tm_tui.core.safety import check_move
from tm_tui.core.steps import relative_steps, steps_from_joints
from tm_tui.protocol.operations import ArmOperations, Timing

__all__ = ["SPEEDUP", "Wire", "checked_ops", "into_the_table", "wait_for"]


def checked_ops(link, profile=None, speedup: float = SPEEDUP) -> ArmOperations:
    """ArmOperations as the app makes them: every move checked by core.safety."""
    profile = profile or default_profile()
    timing = Timing(margin_s=0.5, time_scale=1 / speedup, dump_idle_s=0.05)
    return ArmOperations(link, profile, partial(check_move, profile), timing=timing)


def into_the_table(profile, here=(0,) * 6) -> tuple[int, ...]:
    """@STEP counts from ``here`` to the arm pointing 35 deg down: the hand goes into the table."""
    target = steps_from_joints(profile, (0, -35, 0, 0, 0), 0)
    return relative_steps(target, here)


def wait_for(predicate, timeout: float = 5.0, what: str = "the condition") -> None:
    """Wait (in short naps) until ``predicate()`` is true; fail the test after ``timeout``."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.005)
