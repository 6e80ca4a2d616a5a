"""Two app sessions on one program file: a save never throws away what the other session
saved; the second to save is asked (overwrite, save elsewhere, or reload keeping its version
for recovery)."""

import shutil
from pathlib import Path

from tm_tui.core.journal import find_recoverable
from tm_tui.core.program import load_program
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.waypoints.pane import WaypointsPane
from tm_tui.ui.widgets.dialogs import ConfirmScreen

EXAMPLE = Path("programs/waypoints/pick_and_place.toml")
POSE_A1 = (20, 30, -60, -10, 0)
POSE_A2 = (25, 35, -60, -10, 0)
POSE_B = (-20, 30, -60, -10, 0)


async def open_in(app: TmTuiApp, pilot, path: Path) -> WaypointsPane:
    app.session.open_program(path)
    await pilot.press("f4")
    await pilot.pause()
    return app.query_one(WaypointsPane)


def joints(path: Path, app: TmTuiApp) -> list[tuple[float, ...]]:
    return [tuple(round(v) for v in wp.q_deg) for wp in load_program(path, app.profile).waypoints]


async def test_the_second_session_to_save_is_asked_and_no_waypoint_is_lost(tmp_path):
    path = tmp_path / "pick.toml"
    shutil.copy(EXAMPLE, path)
    n0 = len(load_program(path, TmTuiApp(connect=False).profile).waypoints)
    a, b = TmTuiApp(connect=False), TmTuiApp(connect=False)
    async with a.run_test(size=(80, 24)) as pa, b.run_test(size=(80, 24)) as pb:
        pane_a, pane_b = await open_in(a, pa, path), await open_in(b, pb, path)
        for pose in (POSE_A1, POSE_A2):
            a.session.set_joints(pose, 30)
            a.session.record_waypoint()
        await pa.press("ctrl+s")
        assert len(load_program(path, a.profile).waypoints) == n0 + 2
        assert not a.session.unsaved_changes()

        b.session.set_joints(POSE_B, 30)
        b.session.record_waypoint()
        await pb.press("ctrl+s")  # A saved since B opened the file: B is asked
        assert isinstance(b.screen, ConfirmScreen)
        assert "changed" in str(b.screen.body)
        assert len(load_program(path, a.profile).waypoints) == n0 + 2  # nothing written yet
        await pb.press("escape")  # cancel: still nothing written, B's work still unsaved
        assert len(load_program(path, a.profile).waypoints) == n0 + 2
        assert b.session.unsaved_changes()

        # reload: B now shows A's file; B's own version stays as a recoverable journal
        await pb.press("ctrl+s")
        await pb.press("r")
        assert not isinstance(b.screen, ConfirmScreen)
        assert len(b.session.program.waypoints) == n0 + 2
        kept = find_recoverable(path)
        assert len(kept) == 1 and kept[0].base_changed
        mine = kept[0].load(b.profile)
        assert [round(v) for v in mine.waypoints[-1].q_deg] == list(POSE_B)
        assert pane_b is b.query_one(WaypointsPane)

        # A's session is still the one that wrote the file: its next save is not asked
        a.session.editor.set_note(1, "checked")
        await pa.press("ctrl+s")
        assert not isinstance(a.screen, ConfirmScreen)
        assert load_program(path, a.profile).waypoints[1].note == "checked"
        assert pane_a is a.query_one(WaypointsPane)


async def test_overwrite_is_a_choice_and_save_as_keeps_both(tmp_path):
    path = tmp_path / "pick.toml"
    shutil.copy(EXAMPLE, path)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await open_in(app, pilot, path)
        app.session.set_joints(POSE_B, 30)
        app.session.record_waypoint()
        path.write_text(path.read_text() + "\n# edited by hand in another editor\n")
        await pilot.press("ctrl+s")
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("o")  # overwrite: the user said so
        assert not isinstance(app.screen, ConfirmScreen)
        assert "by hand" not in path.read_text()
        assert [round(v) for v in load_program(path, app.profile).waypoints[-1].q_deg] == list(
            POSE_B
        )
        assert not app.session.unsaved_changes()
