"""The Serial pane's prompt to use the pendant (calibrate at home before @RESET) names the
virtual arm's on-screen pendant, whose keys do it."""

from tests.ui.serial.test_serial_pane import lines, open_serial, until
from tests.ui.serial_helpers import SPEEDUP
from tm_tui.core.steps import steps_from_joints
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.serial.dialogs import ConfirmOverrideScreen
from tm_tui.ui.serial.log import NOTE


async def test_reset_away_from_home_points_to_the_virtual_pendant():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_serial(pilot, app)
        app.controller.server.arm.counters = steps_from_joints(app.profile, (20, 30, -60, 0, 0), 10)
        pane.command_input.value = "@RESET"
        await pilot.press("enter")
        await until(pilot, lambda: isinstance(app.screen, ConfirmOverrideScreen), what="ask")
        notes = [ln.note_text for ln in lines(pane, NOTE)]
        assert any("pendant is F7" in n and "z (MODE+ZERO)" in n for n in notes), notes
