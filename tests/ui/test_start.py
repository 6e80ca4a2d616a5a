"""Start light: the first frame is drawn before the hidden panes and the safety model load.

Run in a fresh interpreter: in the test process earlier tests have loaded every module.
"""

import subprocess
import sys

LATER = ("tm_tui.ui.dh", "tm_tui.ui.waypoints", "tm_tui.ui.serial", "tm_tui.core.safety")

APP_THAT_WATCHES = """
import asyncio, sys
from tm_tui.ui.app import TmTuiApp

class FirstFrameWatch(TmTuiApp):
    def _first_frame(self):
        self.loaded_at_first_frame = set(sys.modules)
        super()._first_frame()

async def main():
    app = FirstFrameWatch(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("f4")  # the Waypoints pane comes when it is asked for
        print("shown:", app.active_tab, app.tab_widget("waypoints").is_attached)
    for name in sorted(app.loaded_at_first_frame):
        print(name)

asyncio.run(main())
"""


def test_the_first_frame_comes_before_the_hidden_panes_are_imported():
    out = subprocess.run(
        [sys.executable, "-c", APP_THAT_WATCHES], capture_output=True, text=True, check=True
    ).stdout.splitlines()
    assert out[0] == "shown: waypoints True"
    loaded = set(out[1:])
    assert "tm_tui.ui.command.pane" in loaded  # the pane of the first frame is there
    assert {m for m in loaded if m.startswith(LATER)} == set()


VISIT_EVERY_TAB = """
import asyncio, sys
from tm_tui.ui.app import TmTuiApp

async def main():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        for key in ("f3", "f4", "f5", "f2"):
            await pilot.press(key)
            await pilot.pause()
        print("after the tabs:", "plotext" in sys.modules)
        app.session.open_program("programs/waypoints/pick_and_place.toml")
        await pilot.press("f4")
        await pilot.pause()
        print("with a program:", "plotext" in sys.modules)

asyncio.run(main())
"""


def test_the_chart_library_loads_only_for_a_program_to_chart():
    # a new program is only home: there is nothing to chart, and plotext costs ~7 MB of each
    # student's session on a shared lab machine
    out = subprocess.run(
        [sys.executable, "-c", VISIT_EVERY_TAB], capture_output=True, text=True, check=True
    ).stdout.splitlines()
    assert out == ["after the tabs: False", "with a program: True"]
