"""Session changes reach widgets through the app's one signal, and a widget's subscription ends
when it is removed: a closed pane is never redrawn for a session it no longer shows."""

import gc
import weakref

import pytest
from textual.widget import Widget

from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.widgets.session_signal import on_session_change


class Probe(Widget):
    """A widget that writes down every session change it hears."""

    def __init__(self, heard: list):
        super().__init__()
        self.heard = heard

    def on_mount(self) -> None:
        on_session_change(self, self.heard.append)


async def test_a_mounted_widget_hears_each_change_at_once_and_a_removed_one_never_again():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(100, 30)) as pilot:
        heard: list = []
        probe = Probe(heard)
        await app.screen.mount(probe)
        app.session.say("hello")
        assert heard == [frozenset({"message"})]  # in the same turn, not a message later
        await probe.remove()
        await pilot.pause()
        app.session.say("anyone there?")
        app.session.jog_joint(0, 2.0)
        assert heard == [frozenset({"message"})]
        ref = weakref.ref(probe)
        del probe
        gc.collect()
        assert ref() is None  # the session keeps nothing of a removed widget alive


async def test_a_widget_that_fails_on_a_change_stops_the_app_loudly():
    # the signal alone would only log it; a broken pane must not go unnoticed (nor a test pass)
    def broken(_topics) -> None:
        raise RuntimeError("the pane cannot draw this")

    app = TmTuiApp(connect=False)
    with pytest.raises(RuntimeError, match="cannot draw"):
        async with app.run_test(size=(100, 30)) as pilot:
            probe = Probe([])
            await app.screen.mount(probe)
            on_session_change(probe, broken)
            app.session.say("hello")
            await pilot.pause()
