"""Keys typed together are handled in order, each by the pane shown after the keys before it.

Over a laggy SSH link an F-key and the key after it arrive in one read. These tests write both
in ONE write to the real app in a real pseudo-terminal and read the screen it draws: the second
key must act in the pane the F-key showed, never in the pane that was just left.
"""

from __future__ import annotations

import re

import pytest

from tests.ui.pty_app import ESC, F2, F3, F4, F5, ROOT, PtyApp

FKEY = {"command": F2, "dh": F3, "waypoints": F4, "serial": F5}
# every pane to each of the other three, as one walk: 12 pairs, each once
TOUR = [
    ("command", "waypoints"),
    ("waypoints", "command"),
    ("command", "dh"),
    ("dh", "command"),
    ("command", "serial"),
    ("serial", "dh"),
    ("dh", "waypoints"),
    ("waypoints", "dh"),
    ("dh", "serial"),
    ("serial", "waypoints"),
    ("waypoints", "serial"),
    ("serial", "command"),
]


def _waypoints(screen: str) -> int | None:
    m = re.search(r"(\d+) waypoints?,", screen)
    return int(m.group(1)) if m else None


def _step(screen: str) -> str | None:
    m = re.search(r"step (\S+ \S+) \[s\]", screen)
    return m.group(1) if m else None


def _serial_line(screen: str) -> str:
    # the command line: the row above the footer
    return screen.splitlines()[-2].strip()


class Panes:
    """What each pane's key does, and how the screen shows that it was done there."""

    def __init__(self, app: PtyApp) -> None:
        self.app = app
        self.count = 1  # the new program starts with the home waypoint
        self.step: str | None = None
        self.typed = 0

    def screen(self) -> str:
        return self.app.screen.text()

    def switch_and_act(self, source: str, target: str) -> None:
        """F-key and the target pane's key in one write; assert it acted in the target."""
        before = self.screen()
        if target == "waypoints":
            self.app.write(FKEY[target] + b"a")  # a: add a waypoint (Command: read the arm)
            self.count += 1
            want = self.count
            ok = self.app.wait_for(lambda s: _waypoints(s) == want, timeout=8)
        elif target == "dh":
            self.app.write(FKEY[target] + b"o")  # o: open a D-H table (Command: roll the hand)
            ok = self.app.wait_for(lambda s: "Open a D-H table" in s, timeout=8)
            if ok:  # close the dialog on its own (nothing moves: Esc only closes it)
                self.app.write(ESC)
                ok = self.app.wait_for(lambda s: "Open a D-H table" not in s, timeout=8)
        elif target == "command":
            self.step = self.step or _step(before)
            old = self.step
            self.app.write(FKEY[target] + b"s")  # s: the next jog step (D-H: the next frame)
            ok = self.app.wait_for(lambda s: "Joints (FK)" in s and _step(s) not in (None, old))
            self.step = _step(self.screen())
        else:  # serial: the typed letter goes to the command line
            letter = "xyz"[self.typed]
            self.typed += 1
            self.app.write(FKEY[target] + letter.encode())
            # what was typed on earlier visits stays: coming back does not select it
            typed = "xyz"[: self.typed]
            ok = self.app.wait_for(lambda s: _serial_line(s) == typed)
        assert ok, f"{source} -> {target}: the key did not act in {target}:\n{self.screen()}"


@pytest.fixture
def app(tmp_path):
    app = PtyApp(tmp_path)
    yield app
    app.close()


def test_the_key_after_an_f_key_acts_in_the_pane_it_shows_for_every_pair(app):
    panes = Panes(app)
    assert app.started()
    app.read(0.5)
    panes.step = _step(app.screen.text())
    for source, target in TOUR:
        panes.switch_and_act(source, target)


def test_a_key_before_an_f_key_acts_in_the_pane_it_was_typed_in(app):
    assert app.started()
    assert app.wait_for(lambda s: _step(s) is not None)
    step = _step(app.screen.text())
    app.write(F4)
    assert app.wait_for(lambda s: _waypoints(s) == 1)
    # a (Waypoints: add; Command: read the arm), F2, s (Command: step), F4: in one write
    app.write(b"a" + F2 + b"s" + F4)
    assert app.wait_for(lambda s: _waypoints(s) == 2), app.screen.text()
    app.write(F2)
    assert app.wait_for(lambda s: "Joints (FK)" in s and _step(s) not in (None, step))


def test_keys_typed_before_the_first_frame_wait_for_their_pane(app):
    # F4 a written at once, before the app has drawn anything or mounted the Waypoints pane
    app.write(F4 + b"a")
    assert app.started()
    assert app.wait_for(lambda s: _waypoints(s) == 2), app.screen.text()


async def test_an_action_of_a_pane_not_on_screen_is_refused(journal_folder):
    # the guard behind the ordering: go to a waypoint (it moves the arm with the live link on)
    # is refused while its pane is hidden, whatever brought the action there
    from tm_tui.ui.app import TmTuiApp
    from tm_tui.ui.waypoints.pane import WaypointsPane

    app = TmTuiApp(connect=False)
    app.session.open_program(ROOT / "programs/waypoints/pick_and_place.toml")
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f4", "down", "down", "f2")
        pane = app.query_one(WaypointsPane)
        home = app.session.q_deg
        assert not await app.run_action("go_to", pane)
        await pilot.pause()
        assert app.session.q_deg == home  # the model (and so the arm) did not move
        await pilot.press("f4")
        assert await app.run_action("go_to", pane)
        await pilot.pause()
        assert app.session.q_deg != home
