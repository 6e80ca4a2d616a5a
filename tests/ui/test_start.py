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
