"""SVG snapshots of the Command pane (pytest-textual-snapshot). Regenerate after a deliberate
change with ``pytest tests/ui/test_snapshots.py --snapshot-update`` and look at the SVGs."""

import pytest

from tm_tui.ui.app import TmTuiApp


def posed_app(ascii: bool = False) -> TmTuiApp:
    app = TmTuiApp(connect=False, ascii=ascii)
    s = app.session
    s.set_joints((25, 40, -75, -20, 30), 30)
    s.set_actual((10, 30, -60, -10, 0), 20)  # the ghost: the arm is somewhere else
    s.record_waypoint()
    return app


@pytest.mark.parametrize("size", [(80, 24), (120, 40)])
def test_command_pane(snap_compare, size):
    assert snap_compare(posed_app(), terminal_size=size)


def test_command_pane_ascii_with_an_unreachable_target(snap_compare):
    app = posed_app(ascii=True)

    async def aim_too_far(pilot):
        app.session.set_target(520, 100, 200)
        await pilot.pause()

    assert snap_compare(app, terminal_size=(80, 24), run_before=aim_too_far)
