"""The on-screen pendant (F7) of the in-process virtual arm: its keys act on the arm itself,
which the app reaches over a real pty through the serial code; the app learns what they did at
its next read (the ghost), and `a` takes the pendant's pose into the model. A real arm's
pendant is in the student's hands: F7 then only says so."""

import pytest

from tests.ui.serial_helpers import arm_connected, until
from tests.wire import SPEEDUP
from tm_tui.core.steps import joints_from_steps, steps_from_joints
from tm_tui.emulator import start_virtual_arm
from tm_tui.emulator.pendant import jog_deltas
from tm_tui.emulator.pendant_keys import DEFAULT_SIZE, JOG_SIZES
from tm_tui.protocol.commands import QWriteRecord
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.widgets.help import HelpScreen
from tm_tui.ui.widgets.pendant import PendantScreen

SIZE = JOG_SIZES[DEFAULT_SIZE]


def model_steps(session) -> tuple[int, ...]:
    return steps_from_joints(session.profile, session.q_deg, session.grip_mm)


def shown(app) -> str:
    return "\n".join(strip.text for strip in app.screen._compositor.render_strips())


async def test_a_pendant_jog_moves_the_arm_the_ghost_shows_it_and_a_takes_it():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(100, 30)) as pilot:
        assert await arm_connected(app)
        s, arm = app.session, app.controller.server.arm
        await pilot.press("f7")
        assert isinstance(app.screen, PendantScreen)
        await pilot.press("3", "minus", "minus")  # the elbow, two jogs down
        assert await until(lambda: arm.counters == jog_deltas(3, -2 * SIZE))
        # the app has not moved it: its model stays; its next read (the ghost) shows the arm
        assert model_steps(s) == (0,) * 6
        assert await until(lambda: s.ghost_differs)
        q_arm, _ = joints_from_steps(s.profile, arm.counters)
        assert s.actual[0] == pytest.approx(q_arm)
        assert "counters 0,0,100,0,0,100" in shown(app)  # the dialog follows the arm
        await pilot.press("a")  # take the pendant's pose into the model
        assert await until(lambda: not s.ghost_differs)
        assert model_steps(s) == arm.counters
        await pilot.press("f7")  # F7 again closes it
        assert not isinstance(app.screen, PendantScreen)


async def test_clear_zero_run_and_stop_from_the_dialog():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(100, 30)) as pilot:
        assert await arm_connected(app)
        arm = app.controller.server.arm
        arm.load_memory([QWriteRecord(1, 240, (0,) * 6), QWriteRecord(2, 240, (800,) + (0,) * 5)])
        await pilot.press("f7", "r")  # MODE+RUN: loops until STOP
        assert await until(lambda: arm.pendant.passes >= 2)
        assert "MODE+RUN: playing the program" in shown(app)
        await pilot.press("c")  # refused while it moves: nothing changes
        assert len(arm.memory) == 2 and "press STOP first" in shown(app)
        await pilot.press("space")  # STOP
        assert await until(lambda: not arm.pendant.busy and not arm.moving)
        await pilot.press("z")
        assert arm.counters == (0,) * 6
        await pilot.press("c")
        assert arm.memory == [] and "program memory cleared (2 steps were stored)" in shown(app)


async def test_escape_stops_what_the_pendant_moves_and_f7_leaves_a_run_going():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(100, 30)) as pilot:
        assert await arm_connected(app)
        arm = app.controller.server.arm
        arm.load_memory([QWriteRecord(1, 240, (0,) * 6), QWriteRecord(2, 240, (800,) + (0,) * 5)])
        await pilot.press("f7", "r", "f7")
        assert not isinstance(app.screen, PendantScreen) and arm.pendant.running
        await pilot.press("f7", "escape")  # Esc, the emergency stop
        assert not isinstance(app.screen, PendantScreen)
        assert await until(lambda: not arm.pendant.busy)


async def test_the_app_notices_a_pendant_jog_on_its_next_read(tmp_path):
    # the arm on a port of its own, as `tm-tui emulate --control` serves it: jogged from there
    with start_virtual_arm(speedup=SPEEDUP) as server:
        app = TmTuiApp(port=server.port)
        async with app.run_test(size=(100, 30)) as pilot:
            assert await arm_connected(app)
            s = app.session
            server.arm.pendant.jog(1, 300, wait=True)
            assert not s.ghost_differs  # nobody has read the arm yet
            await pilot.press("a")  # read from arm
            assert await until(lambda: model_steps(s) == jog_deltas(1, 300))


async def test_f7_on_a_real_arm_says_to_use_its_pendant():
    with start_virtual_arm(speedup=SPEEDUP) as server:  # a port: to the app, a real arm
        app = TmTuiApp(port=server.port)
        async with app.run_test(size=(100, 30)) as pilot:
            assert await arm_connected(app)
            await pilot.press("f7")
            assert not isinstance(app.screen, PendantScreen)
            text = app.session.message.text
            assert f"this is a real arm on {server.port}" in text and "teach pendant" in text


async def test_f1_lists_the_pendant_keys():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(100, 40)) as pilot:
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)
        titles = [title for title, _ in app.help_sections()]
        assert "Virtual pendant (F7)" in titles
        everywhere = dict(app.help_sections())["Everywhere"]
        assert any(b.key == "f7" and b.action == "pendant" for b in everywhere)
        keys = {b.key for b in dict(app.help_sections())["Virtual pendant (F7)"]}
        assert {"c", "z", "r", "space", "plus,equals_sign", "minus", "a"} <= keys
