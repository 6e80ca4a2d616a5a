"""The Waypoints pane and the views with line moves, headless: the move type in the grid,
approach and depart, the tip path in every view, the chart of the tip over time."""

from pathlib import Path

import numpy as np
import pytest

from tm_tui.core.line_move import piece_counts
from tm_tui.core.program import pose_of
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.waypoints.chart import JointChart
from tm_tui.ui.waypoints.pane import WaypointsPane
from tm_tui.ui.widgets.tip_path import JOINT_PATH_STYLE, LINE_PATH_STYLE, PIECE_END_STYLE
from tm_tui.ui.widgets.views import Marker, Polyline

PICK = Path("programs/waypoints/pick_and_place.toml")
SQUARE = Path("programs/waypoints/square_on_the_table.toml")


async def open_pane(pilot, app, program: Path) -> WaypointsPane:
    app.session.open_program(program)
    await pilot.press("f4")
    await pilot.pause()
    return app.query_one(WaypointsPane)


def cell(pane: WaypointsPane, row: int, key: str) -> str:
    j = [c.key for c in pane.grid.columns_shown].index(key)
    return pane.grid.get_cell_at((row, j)).plain


async def test_l_makes_the_selected_move_a_line_the_grid_shows_it_and_u_undoes_it():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(160, 40)) as pilot:
        pane = await open_pane(pilot, app, PICK)
        pane.grid.move_cursor(row=2, column=1)  # lower onto block A, straight down from above
        await pilot.press("l")
        s = app.session
        assert s.program.waypoints[2].is_line and s.program.waypoints[2].speed is None
        assert cell(pane, 2, "move") == "line" and cell(pane, 2, "speed") == "line"
        assert "waypoint 3: a line move" in s.message.text
        assert "line" not in cell(pane, 1, "speed")  # the joint moves keep their speed
        await pilot.press("u")
        assert not s.program.waypoints[2].is_line and cell(pane, 2, "move") == "joint"


async def test_the_title_counts_a_lines_pieces_in_the_memory_it_needs():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app, SQUARE)
        await pilot.pause()
        title = pane.query_one("#wp-title").render().plain
        assert "14 waypoints" in title and "memory 24/53" in title


async def test_typing_on_a_lines_speed_cell_sets_its_tip_speed_in_mm_per_s():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(160, 40)) as pilot:
        pane = await open_pane(pilot, app, SQUARE)
        j = [c.key for c in pane.grid.columns_shown].index("speed")
        pane.grid.move_cursor(row=3, column=j)
        await pilot.press("1", "2", ".", "5", "enter")
        assert app.session.program.waypoints[3].tip_speed == 12.5
        assert cell(pane, 3, "speed") == "12/s" or cell(pane, 3, "speed") == "13/s"


async def test_approach_inserts_a_point_above_along_the_tool_and_a_line_down_to_it():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app, PICK)
        s = app.session
        target = s.program.waypoints[2]  # the hand points straight down at block A
        pane.grid.move_cursor(row=2, column=1)
        await pilot.press("A")
        await pilot.press("ctrl+a", "ctrl+k", "4", "0", "enter")  # 40 mm
        above, onto = s.program.waypoints[2], s.program.waypoints[3]
        assert onto.q_deg == target.q_deg and onto.is_line and not above.is_line
        x0, y0, z0, p0, _ = pose_of(target, s.arm)
        x1, y1, z1, p1, _ = pose_of(above, s.arm)
        assert np.allclose((x1, y1, z1, p1), (x0, y0, z0 + 40, p0), atol=0.01)
        assert "approach" in above.note


async def test_depart_inserts_a_point_straight_up_reached_by_a_line():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app, SQUARE)
        s = app.session
        n = len(s.program.waypoints)
        pane.grid.move_cursor(row=5, column=1)
        await pilot.press("U")
        await pilot.press("ctrl+a", "ctrl+k", *"25 up", "enter")
        assert len(s.program.waypoints) == n + 1
        at, off = s.program.waypoints[5], s.program.waypoints[6]
        assert off.is_line
        assert pose_of(off, s.arm)[2] == pytest.approx(pose_of(at, s.arm)[2] + 25, abs=0.01)


def path_items(scene):
    lines = [
        it
        for it in scene.items
        if isinstance(it, Polyline) and it.style in (LINE_PATH_STYLE, JOINT_PATH_STYLE)
    ]
    ends = [it for it in scene.items if isinstance(it, Marker) and it.style == PIECE_END_STYLE]
    return lines, ends


async def test_every_view_shows_the_selected_moves_tip_path_with_its_pieces_ends():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app, SQUARE)
        pane.grid.move_cursor(row=3, column=1)  # the line A -> B
        await pilot.pause()
        cmd = app.query_one("CommandPane")
        assert path_items(cmd.views["top"].scene) == ([], [])  # off until asked
        await pilot.press("T")  # the selected move
        await pilot.pause()
        pieces = piece_counts(app.session.profile, app.session.program)[3]
        for view in [*cmd.views.values(), pane.query_one("#wp-view")]:
            lines, ends = path_items(view.scene)
            assert [ln.style for ln in lines] == [LINE_PATH_STYLE]
            assert len(ends) == pieces + 1
            # the drawn path is the executed one: it keeps within the tolerance of the line
            a, b = ends[0].point, ends[-1].point
            p = lines[0].points
            u = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0, 1)
            assert np.linalg.norm(p - (a + u[:, None] * (b - a)), axis=1).max() <= 1.0
        pane.grid.move_cursor(row=10, column=1)  # the joint move B -> C of the joint square
        await pilot.pause()
        lines, _ = path_items(cmd.views["top"].scene)
        assert [ln.style for ln in lines] == [JOINT_PATH_STYLE]
        await pilot.press("T")  # the whole program
        await pilot.pause()
        lines, _ = path_items(cmd.views["top"].scene)
        assert len(lines) == len(app.session.program.waypoints) - 1


async def test_the_tip_path_is_drawn_over_the_base_and_the_reach_not_instead_of_them():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app, SQUARE)
        pane.grid.move_cursor(row=3, column=1)
        await pilot.pause()
        cmd = app.query_one("CommandPane")

        def still(view):  # what the still layer draws (a new scene makes new primitives)
            return [repr(type(p)) + str(getattr(p, "style", "")) for p in view.scene.still]

        still_before = {kind: still(view) for kind, view in cmd.views.items()}
        assert all(still_before.values())  # each view has a base (and a reach) to keep
        await pilot.press("T")
        await pilot.pause()
        for kind, view in cmd.views.items():
            assert path_items(view.scene)[0], kind
            assert still(view) == still_before[kind], kind


async def test_compare_shows_the_joint_curve_and_the_straight_line_together():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app, SQUARE)
        pane.grid.move_cursor(row=10, column=1)
        await pilot.press("C")
        await pilot.pause()
        lines, _ = path_items(app.query_one("CommandPane").views["front"].scene)
        curve, line = lines
        assert curve.style == JOINT_PATH_STYLE and line.style == LINE_PATH_STYLE
        assert len(line.points) == 2
        # the joint curve bows away from the line (toward the table) between the same ends
        assert np.allclose(curve.points[[0, -1]], line.points, atol=0.5)
        assert curve.points[:, 2].min() < line.points[:, 2].min() - 2


async def test_the_chart_plots_the_tip_over_time_on_p():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app, SQUARE)
        chart = pane.query_one(JointChart)
        await pilot.pause()
        assert "shoulder" in chart.render().plain
        await pilot.press("P")
        await pilot.pause()
        text = chart.render().plain
        assert "tip x" in text and "tip z" in text and "over the run" in text
        ts, xyz, arrivals = chart.tip
        assert len(arrivals) == len(app.session.program.waypoints)
        assert ts[-1] == arrivals[-1]


async def test_a_run_on_the_virtual_arm_streams_every_piece_and_the_row_follows_the_waypoint():
    from tests.ui.serial_helpers import arm_connected, until
    from tm_tui.core.plan import plan_moves
    from tm_tui.ui.widgets.dialogs import ConfirmScreen

    app = TmTuiApp(speedup=400.0)
    async with app.run_test(size=(120, 40)) as pilot:
        assert await arm_connected(app)
        pane = await open_pane(pilot, app, SQUARE)
        rows = []
        real = pane._run_progress

        def spy(done, total):
            real(done, total)
            rows.append(pane.job_row)

        pane._run_progress = spy
        await pilot.press("I")
        assert isinstance(app.screen, ConfirmScreen)
        server = app.controller.server
        since = len(server.history)
        await pilot.press("enter")
        assert await until(lambda: pane.job is None and rows, timeout=30)
        program = app.session.program
        counts = piece_counts(app.session.profile, program)
        sent = [h for h in server.history[since:] if h.startswith(b"@STEP")]
        assert len(sent) == sum(counts) == 24
        assert server.arm.counters == plan_moves(app.session.profile, program)[-1].target
        # the highlighted row is the waypoint being moved to, through all of a line's pieces
        heading = [i for i, c in enumerate(counts) for _ in range(c)][1:] + [len(counts) - 1]
        assert rows == heading
        assert "done: 24 moves; the arm is at waypoint 14" in app.session.message.text
