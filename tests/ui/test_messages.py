"""At 80x24 the part of a message that says what to do is on screen, in every pane; the message
history (F6) has each message in full."""

import pytest
from textual.widget import Widget

from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.command.panels import TargetLine
from tm_tui.ui.dh.pane import DHAssistPane
from tm_tui.ui.serial.pane import SerialPane
from tm_tui.ui.widgets.message_history import MessageHistoryScreen
from tm_tui.workbench.message_log import fit_message

# what the arm's memory check says (protocol/operations.py), after the Waypoints pane's lead-in
MEMORY = (
    "the arm's memory does not hold what was written: the arm holds 3 more steps after yours, "
    "from an earlier program (steps 8..10): MODE+RUN would play them too. "
    "Press MODE+CLEAR on the pendant and download again."
)
ACTION = "Press MODE+CLEAR on the pendant and download again."


def shown(app, widget: Widget) -> str:
    """The text of ``widget`` as the screen shows it (clipped to the screen), words joined."""
    strips = app.screen._compositor.render_strips()
    r = widget.region.intersection(app.screen.region)
    rows = [strips[y].text[r.x : r.right] for y in range(r.y, r.bottom)]
    return " ".join(" ".join(rows).split())


@pytest.mark.parametrize(("tab", "widget"), [("command", TargetLine), ("waypoints", "#wp-message")])
async def test_a_long_session_message_keeps_what_to_do_on_screen(tab, widget):
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press({"command": "f2", "waypoints": "f4"}[tab])
        app.session.say(MEMORY, "error")
        await pilot.pause()
        await pilot.pause()
        assert ACTION in shown(app, app.query_one(widget))


async def test_a_long_d_h_message_wraps_whole():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f3")
        pane = app.query_one(DHAssistPane)
        pane.say(MEMORY, error=True)
        await pilot.pause()
        await pilot.pause()
        assert " ".join(MEMORY.split()) in shown(app, app.query_one("#dh-message"))


@pytest.mark.parametrize("cols", [80, 100])
async def test_a_serial_refusal_shows_in_full_with_what_to_do(cols):
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(cols, 24)) as pilot:
        await pilot.press("f5")
        await pilot.press(*"@read", "enter")  # no arm connected: refused
        await pilot.pause()
        info = shown(app, app.query_one("#serial-info"))
        assert "not sent: no arm connected" in info
        assert info.endswith("Ctrl+O picks a port, Ctrl+R connects again"), info
        assert app.query_one(SerialPane).command_input.value == "@read"  # kept to send again


async def test_the_waypoints_title_keeps_the_memory_figure_at_80_columns():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f4", "a")  # unsaved: the name, the file and "*unsaved" are long
        await pilot.pause()
        title = shown(app, app.query_one("#wp-title"))
        assert title.endswith("2 waypoints, 0.0 s, memory 2/53"), title


async def test_the_message_history_shows_the_last_messages_in_full():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        app.session.say(MEMORY, "error")
        app.session.say("views fitted to the arm")
        await pilot.press("f6")
        assert isinstance(app.screen, MessageHistoryScreen)
        await pilot.pause()
        text = shown(app, app.screen.query_one("#message-history"))
        assert " ".join(MEMORY.split()) in text and "views fitted to the arm" in text
        await pilot.press("escape")  # nothing moves: Esc only closes it
        assert not isinstance(app.screen, MessageHistoryScreen)
        assert app.session.message.text == "views fitted to the arm"


def test_a_message_that_does_not_fit_keeps_its_end():
    assert fit_message("short", 40, 1) == "short"
    cut = fit_message(MEMORY, 33, 4)
    assert cut.startswith("… ") and cut.endswith(ACTION)
