"""tm-tui as a client of a guard: the header says the arm is guarded and who holds it, and a move
the guard refused says why (asked from the guard with @GUARD, which the arm itself lacks)."""

from __future__ import annotations

import pytest

from tests.guard.conftest import PROFILE, RawClient, start
from tests.ui.serial_helpers import until
from tm_tui.core.steps import steps_from_joints
from tm_tui.ui.app import TmTuiApp
from tm_tui.workbench.session import ArmState


@pytest.fixture
def guarded(tmp_path):
    arm, guard, log = start(tmp_path)
    try:
        yield arm, guard
    finally:
        guard.close()
        arm.close()


def header(app) -> str:
    return str(app.query_one("#session-header").render())


@pytest.mark.parametrize("scheme", ["rfc2217", "socket"])
async def test_the_header_says_who_holds_the_arm_and_why_a_move_was_refused(guarded, scheme):
    arm, guard = guarded
    url = next(u for u in guard.urls if u.startswith(scheme))
    student = RawClient(next(u for u in guard.urls if u.startswith("socket")))
    try:
        here = steps_from_joints(PROFILE, (5, 10, -20, 10, 0), 0)
        assert student.ask(f"@STEP 240,{','.join(map(str, here))}\r".encode()) == b"1\r"
        app = TmTuiApp(port=url)
        async with app.run_test(size=(100, 30)) as pilot:
            s = app.session
            assert await until(lambda: s.connection.state is ArmState.IDLE), s.message
            await pilot.pause()
            assert f"(held by {student.name} since " in header(app)
            await pilot.press("X", "i")  # jog, implement: the guard refuses it
            assert await until(lambda: "the guard refused it" in s.message.text), s.message
            assert f"held by {student.name} since" in s.message.text
            assert s.connection.state is ArmState.IDLE  # refused, not a broken link
            assert arm.arm.counters == here  # nothing moved
            student.close()  # the student leaves: tm-tui may drive now
            assert await until(lambda: guard.guard.hold.holder() is None)
            await pilot.press("i")
            assert await until(lambda: "implemented" in s.message.text), s.message
            assert arm.arm.counters != here
            await pilot.pause()
            assert "guarded, held by you" in header(app)
    finally:
        student.close()


async def test_a_plain_arm_shows_no_guard(tmp_path):
    from tm_tui.emulator import start_virtual_arm

    with start_virtual_arm(PROFILE, speedup=400) as arm:
        app = TmTuiApp(port=arm.port)
        async with app.run_test(size=(120, 30)):
            s = app.session
            assert await until(lambda: s.connection.state is ArmState.IDLE)
            assert s.connection.guard == "" and "guarded" not in header(app)
            assert arm.history[-1] == b"@GUARD\r"  # it asked; the arm said 2, as to any typo
