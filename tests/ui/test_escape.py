"""Esc: the emergency stop whenever the arm moves or a move waits; otherwise, in a dialog, it
only closes the dialog (the live link stays as it was). The virtual arm over a real pty."""

from tests.ui.serial_helpers import arm_connected, until
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.widgets.help import HelpScreen


async def _linked(pilot, app) -> None:
    assert await arm_connected(app)
    assert app.session.set_live_link(True)
    await pilot.pause()


async def test_escape_closing_help_keeps_the_live_link_when_nothing_moves():
    app = TmTuiApp(speedup=200.0)
    async with app.run_test(size=(80, 24)) as pilot:
        await _linked(pilot, app)
        assert not app.session.anything_moving()
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)
        await pilot.press("escape")
        assert not isinstance(app.screen, HelpScreen)
        assert app.session.live_link  # the next jog still moves the arm
        assert "STOPPED" not in app.session.message.text
        assert "live link ON" in _header(app)
        # the arm follows the next jog
        ctl = app.controller
        since = len(ctl.server.history)
        await pilot.press("right")
        assert await until(lambda: any(b"@STEP" in c for c in ctl.server.history[since:]))


async def test_escape_in_a_dialog_stops_a_move_under_way_and_turns_the_live_link_off():
    app = TmTuiApp(speedup=1.0)  # a real arm's speed: the move lasts seconds
    async with app.run_test(size=(80, 24)) as pilot:
        await _linked(pilot, app)
        s = app.session
        ctl = app.controller
        assert s.set_joints((90.0, 0.0, 0.0, 0.0, 0.0), 0.0)  # a long trunk move, live
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)
        assert s.anything_moving()
        await pilot.press("escape")
        assert not isinstance(app.screen, HelpScreen)
        assert not s.live_link and "STOPPED" in s.message.text
        assert "live link off" in _header(app)
        assert await until(lambda: not s.anything_moving())
        assert await until(lambda: not ctl.server.arm.moving, timeout=20)


def _header(app) -> str:
    from tm_tui.ui.header import SessionHeader

    return app.query_one(SessionHeader).render().plain
