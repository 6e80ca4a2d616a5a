"""SVG snapshots of the Waypoints pane (pytest-textual-snapshot). Regenerate after a deliberate
change with ``pytest tests/ui/waypoints/test_waypoints_snapshots.py --snapshot-update`` and
look at them."""

import pytest

from tm_tui.ui.app import TmTuiApp

EXAMPLE = "programs/waypoints/pick_and_place.toml"


def example_app() -> TmTuiApp:
    app = TmTuiApp(connect=False)
    app.session.open_program(EXAMPLE)
    app.session.editor.set_joint(6, "shoulder", -20)  # a waypoint through the table: red
    return app


async def show_pane(pilot) -> None:
    await pilot.press("f4")
    await pilot.pause()
    pane = pilot.app.query_one("WaypointsPane")
    pane.grid.move_cursor(row=6, column=1)
    await pilot.pause()


@pytest.mark.parametrize("size", [(80, 24), (120, 40)])
def test_waypoints_pane(snap_compare, size):
    assert snap_compare(example_app(), terminal_size=size, run_before=show_pane)


def test_waypoints_pane_paused_mid_animation(snap_compare):
    async def paused(pilot) -> None:
        await show_pane(pilot)
        pane = pilot.app.query_one("WaypointsPane")
        pane.session.editor.undo()  # the safe program
        pane.grid.move_cursor(row=1, column=0)
        await pilot.press("m", "space")  # animate, pause
        pb = pane.playback
        pb.t = (pb.timeline.waypoint_times[3] + pb.timeline.waypoint_times[4]) / 2
        pane.show_frame()
        await pilot.pause()

    assert snap_compare(example_app(), terminal_size=(80, 24), run_before=paused)
