"""The Waypoints pane headless: grid edits both ways, row actions, undo/redo, status, the
animation, files and dialogs. Few key presses per test; the session and editor do the rest.

Runs on the virtual arm are in tests/ui/waypoints/test_waypoints_arm.py; the crash recovery in
tests/ui/waypoints/test_waypoints_recovery.py.
"""

import shutil
from pathlib import Path

import pytest

from tm_tui.core.program import Waypoint, load_program, pose_of
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.waypoints.grid import CellEditScreen
from tm_tui.ui.waypoints.pane import WaypointsPane
from tm_tui.ui.widgets.dialogs import ConfirmScreen, PathScreen

EXAMPLE = Path("programs/waypoints/pick_and_place.toml")


def app_offline(**kw) -> TmTuiApp:
    return TmTuiApp(connect=False, **kw)


async def open_pane(pilot, app, program: Path | None = EXAMPLE) -> WaypointsPane:
    if program is not None:
        app.session.open_program(program)
    await pilot.press("f4")
    await pilot.pause()  # the tab's focus moves on the next idle
    pane = app.query_one(WaypointsPane)
    assert pane.grid.has_focus
    return pane


def cell(pane: WaypointsPane, row: int, key: str) -> str:
    j = [c.key for c in pane.grid.columns_shown].index(key)
    return pane.grid.get_cell_at((row, j)).plain


def put_cursor(pane: WaypointsPane, row: int, key: str) -> None:
    j = [c.key for c in pane.grid.columns_shown].index(key)
    pane.grid.move_cursor(row=row, column=j)


async def test_a_joint_edit_updates_the_tip_columns_and_undo_redo_restore_it():
    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app)
        s = app.session
        before = s.program.waypoints[2]
        put_cursor(pane, 2, "shoulder")
        await pilot.press("2", "5", "enter")  # typing a number starts the edit
        wp = s.program.waypoints[2]
        assert wp.q_deg[1] == 25 and wp.q_deg[0] == before.q_deg[0]
        x, y, z, pitch, roll = pose_of(wp, s.arm)
        assert cell(pane, 2, "shoulder") == "25.00"
        assert cell(pane, 2, "z") == f"{z:.1f}" and cell(pane, 2, "x") == f"{x:.1f}"
        assert "set waypoint 3 shoulder to 25 deg" in s.message.text
        await pilot.press("u")
        assert s.program.waypoints[2] == before and cell(pane, 2, "shoulder") == "22.03"
        await pilot.press("ctrl+y")
        assert s.program.waypoints[2].q_deg[1] == 25
        assert s.editor.dirty and "*unsaved" in str(pane.query_one("#wp-title").render())


async def test_a_cartesian_edit_moves_the_joints_by_ik_keeping_the_branch():
    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app)
        s = app.session
        before = s.program.waypoints[1]
        bx, by, bz, bp, br = pose_of(before, s.arm)
        put_cursor(pane, 1, "z")
        await pilot.press("enter")
        edit = app.screen
        assert isinstance(edit, CellEditScreen)
        assert float(edit.value) == pytest.approx(bz, abs=0.005)
        assert edit.commit("95") is None
        await pilot.pause()
        wp = s.program.waypoints[1]
        x, y, z, pitch, roll = pose_of(wp, s.arm)
        # joints are kept to 0.0001 deg: the tip lands within a hundredth of a mm
        assert z == pytest.approx(95, abs=0.01)
        assert (x, y, pitch, roll) == pytest.approx((bx, by, bp, br), abs=0.01)
        assert wp.q_deg[2] < 0  # still elbow up, the branch it was on
        assert cell(pane, 1, "z") == "95.0"
        assert cell(pane, 1, "elbow") == f"{wp.q_deg[2]:.2f}"


async def test_invalid_input_is_refused_with_a_message_and_nothing_changes():
    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app)
        s = app.session
        program = s.program
        put_cursor(pane, 3, "elbow")
        await pilot.press("enter")
        edit = app.screen
        assert isinstance(edit, CellEditScreen)
        assert "number" in edit.commit("abc")
        assert "outside its range -149..0" in edit.commit("10")
        assert "too far" in pane.commit_cell(3, "x", "900") or "reach" in pane.commit_cell(
            3, "x", "900"
        )
        assert "whole number" in pane.commit_cell(3, "speed", "fast")
        assert "outside the arm's range" in pane.commit_cell(3, "speed", "300")
        assert s.program is program  # nothing changed
        await pilot.pause()
        assert "refused" in str(edit.query_one("#cell-help").render())
        await pilot.press("escape")  # the app's stop closes the editor: cancelled
        assert not isinstance(app.screen, CellEditScreen) and s.program is program
        # home stays home
        put_cursor(pane, 0, "trunk")
        await pilot.press("enter")
        assert not isinstance(app.screen, CellEditScreen) and "home" in s.message.text
        assert pane.commit_cell(0, "speed", "") is None  # its speed may change (to default)


async def test_at_80x24_the_refusal_to_edit_home_shows_what_may_change():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_pane(pilot, app)
        put_cursor(pane, 0, "trunk")
        await pilot.press("enter")
        await pilot.pause()
        shown = [strip.text for strip in app.screen._compositor.render_strips()]
        assert any("home" in line and "speed and note" in line for line in shown)


async def test_row_actions_add_insert_delete_duplicate_move_set_and_go_to():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_pane(pilot, app, program=None)
        s = app.session
        s.set_joints((20, 30, -60, -10, 0), 30)
        await pilot.press("a")  # the current pose becomes waypoint 2
        assert len(s.program.waypoints) == 2 and pane.row == 1
        assert s.program.waypoints[1] == Waypoint((20, 30, -60, -10, 0), 30)
        s.set_joints((-20, 40, -80, -20, 10), 10)
        pane.action_insert()  # after the selected row
        pane.action_duplicate()
        assert [w.q_deg[0] for w in s.program.waypoints] == [0, 20, -20, -20]
        assert pane.row == 3
        s.editor.set_note(3, "copy")
        pane.action_move(-1)
        assert [w.note for w in s.program.waypoints] == ["home", "", "copy", ""]
        assert pane.row == 2  # the copy moved up, the cursor with it
        pane.action_move(-1)
        pane.action_move(-1)  # not above home
        assert "above home" in s.message.text
        assert [w.note for w in s.program.waypoints] == ["home", "copy", "", ""]
        await pilot.press("d")  # the copy goes
        assert [w.q_deg[0] for w in s.program.waypoints] == [0, 20, -20]
        s.home()
        pane.grid.move_cursor(row=2)
        await pilot.press("s")  # Set Waypoint: the row takes the current pose
        assert s.program.waypoints[2].is_home
        pane.grid.move_cursor(row=1)
        await pilot.press("g")  # go to: the model takes the waypoint's pose
        assert s.q_deg == pytest.approx((20, 30, -60, -10, 0)) and s.grip_mm == 30
        # r in the Command pane appends to the same program, with undo
        await pilot.press("f2", "r", "f4")
        assert len(s.program.waypoints) == 4 and pane.grid.row_count == 4
        assert pane.row == 3
        await pilot.press("u")
        assert pane.grid.row_count == 3


async def test_a_colliding_waypoint_is_red_with_the_reason_below_the_grid():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_pane(pilot, app)
        s = app.session
        s.editor.set_joint(2, "shoulder", -20)  # down through the table
        await pilot.pause()
        assert cell(pane, 2, "status") == "collision"
        j = [c.key for c in pane.grid.columns_shown].index("status")
        assert "red" in str(pane.grid.get_cell_at((2, j)).style)
        put_cursor(pane, 2, "trunk")
        await pilot.pause()
        detail = str(pane.query_one("#wp-detail").render())
        assert "collision" in detail and "table" in detail
        title = str(pane.query_one("#wp-title").render())
        assert "problem" in title
        pane.action_run_online()  # refused before anything else is asked
        assert "refusing to run" in s.message.text


async def test_narrow_grid_switches_between_joints_and_tip_columns():
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_pane(pilot, app)
        keys = [c.key for c in pane.grid.columns_shown]
        assert "trunk" in keys and "x" not in keys and "status" in keys
        await pilot.press("t")
        keys = [c.key for c in pane.grid.columns_shown]
        assert "x" in keys and "trunk" not in keys and "status" in keys
        assert pane.grid.region.right <= 80
    async with app_offline().run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, pilot.app)
        keys = [c.key for c in pane.grid.columns_shown]
        assert "trunk" in keys and "x" in keys and "note" in keys


async def test_animation_follows_the_timeline_with_progress_pause_step_and_esc():
    from tm_tui.core.plan import Timeline

    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app)
        s = app.session
        await pilot.press("m")
        pb = pane.playback
        assert pb is not None and pane._timer is not None
        timeline = Timeline(s.profile, s.program, min_move_s=0.3)
        # half-way through the move to waypoint 3 (index 2), without waiting for the clock
        t = (timeline.waypoint_times[1] + timeline.waypoint_times[2]) / 2
        pb.t = t
        pane.show_frame()
        frame = timeline.at(t)
        assert s.q_deg == pytest.approx(frame.q_deg, abs=1e-6)
        assert pane.grid._highlight == 2 and "▶3" in pane.grid.rows["2"].label.plain
        assert pane.query_one("#wp-progress").display
        assert pane.query_one("#wp-bar").fraction == pytest.approx(pb.fraction)
        assert f"{100 * pb.fraction:.0f}%" in pane.query_one("#wp-bar").render().plain
        assert "to waypoint 3/9" in pane.query_one("#wp-bar").render().plain
        await pilot.press("space")
        assert not pb.playing and pane._timer is None  # paused: no timer runs
        await pilot.press("n")
        assert pb.t == pytest.approx(timeline.waypoint_times[2])
        # the motors' half-step positions: within a fraction of a degree of the waypoint
        assert s.q_deg == pytest.approx(timeline.at(pb.t).q_deg, abs=1e-9)
        assert s.q_deg == pytest.approx(s.program.waypoints[2].q_deg, abs=0.15)
        await pilot.press("escape")  # the app's stop ends the animation where it is
        assert pane.playback is None and pane._timer is None
        assert not pane.query_one("#wp-progress").display and pane.grid._highlight is None
        # from the selected row: it starts standing at that waypoint
        pane.grid.move_cursor(row=5)
        await pilot.press("M")
        assert pane.playback.t0 == pytest.approx(timeline.waypoint_times[5])
        assert pane.playback.t >= pane.playback.t0
        pane.playback.t = timeline.duration
        pane._tick()
        assert pane.playback is None and "animation done" in s.message.text
        assert s.q_deg == pytest.approx(s.program.waypoints[-1].q_deg, abs=0.15)


async def test_chart_marks_the_selected_waypoint():
    app = app_offline()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = await open_pane(pilot, app)
        chart = pane.query_one("#wp-chart")
        pane.grid.move_cursor(row=4)
        await pilot.pause()
        text = chart.render().plain
        assert "trunk" in text and "grip" in text and "┃5" in text
        lines = text.splitlines()
        assert len(lines) == chart.size.height and max(len(x) for x in lines) <= chart.size.width
        builds = chart.builds
        chart.render()
        assert chart.builds == builds  # nothing changed: not drawn again


async def test_save_as_new_file_then_save_and_nothing_overwritten_by_a_bad_save(tmp_path):
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_pane(pilot, app, program=None)
        s = app.session
        s.set_joints((20, 30, -60, -10, 0), 30)
        await pilot.press("a", "ctrl+s")  # no file yet: save asks where
        dialog = app.screen
        assert isinstance(dialog, PathScreen)
        assert "no folder" in dialog.check(tmp_path / "nope" / "x.toml")
        assert ".toml" in dialog.check(tmp_path / "x.txt")
        folder = tmp_path / "stick"
        folder.mkdir()
        target = folder / "pick.toml"
        dialog.query_one("Input").value = str(target)
        await pilot.press("enter")
        assert not isinstance(app.screen, PathScreen)
        assert load_program(target, s.profile) == s.program
        assert s.program.name == "pick" and not s.unsaved_changes()
        # an existing other file is only replaced after a second Enter
        other = tmp_path / "other.toml"
        other.write_text("keep me")
        pane.action_save_as()
        await pilot.pause()
        dialog = app.screen
        assert "exists" in dialog.check(other) and other.read_text() == "keep me"
        await pilot.press("escape")
        # a save that cannot be written (the USB stick is gone) says so; the work stays
        s.editor.set_note(1, "changed")
        shutil.rmtree(folder)
        await pilot.press("ctrl+s")
        assert "not saved" in s.message.text and not folder.exists()
        assert s.unsaved_changes()


async def test_open_says_why_a_bad_file_will_not_open(tmp_path):
    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        await open_pane(pilot, app, program=None)
        bad = tmp_path / "bad.toml"
        bad.write_text('format = "tm-tui-program"\nversion = 1\n[[waypoint]]\ntrunk_deg = "x"\n')
        await pilot.press("ctrl+o")
        dialog = app.screen
        assert isinstance(dialog, PathScreen)
        why = dialog.check(bad)
        assert "bad.toml" in why and "line" in why
        assert "no file" in dialog.check(tmp_path / "missing.toml")
        assert dialog.check(EXAMPLE.resolve()) is None
        assert len(app.session.program.waypoints) == 9


async def test_quit_with_unsaved_changes_asks_and_keeping_them_leaves_the_journal(
    journal_folder,
):
    from tm_tui.core.journal import find_all_recoverable

    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        await open_pane(pilot, app, program=None)
        await pilot.press("a", "a", "q")
        assert isinstance(app.screen, ConfirmScreen)
        await pilot.press("k")  # keep them for next time
    found = find_all_recoverable(state_folder=journal_folder)
    assert len(found) == 1 and found[0].edits == 2 and found[0].program_path is None


async def test_name_and_default_speed_are_edits_and_help_lists_the_pane_keys():
    from tm_tui.ui.widgets.dialogs import AskScreen
    from tm_tui.ui.widgets.help import HelpScreen

    app = app_offline()
    async with app.run_test(size=(80, 24)) as pilot:
        pane = await open_pane(pilot, app)
        s = app.session
        await pilot.press("D")
        ask = app.screen
        assert isinstance(ask, AskScreen)
        assert "outside the arm's range" in ask.check("300") and "whole number" in ask.check("x")
        assert ask.check("140") is None and s.program.default_speed == 140
        await pilot.press("escape")
        assert cell(pane, 1, "speed") == "140"  # waypoint 2 has no speed of its own
        pane.action_rename()
        await pilot.pause()
        assert app.screen.check("Carry | from A to B") is None
        assert (s.program.name, s.program.description) == ("Carry", "from A to B")
        await pilot.press("escape")
        await pilot.press("u")
        assert s.program.name == "Pick and place"
        await pilot.press("f1")
        assert isinstance(app.screen, HelpScreen)
        rows = dict(app.screen.rows())["Waypoints pane"]
        text = " ".join(f"{k} {what}" for k, what in rows)
        for words in ("animate the whole program", "Save to TeachMover", "implement the entire"):
            assert words in text


def test_the_ascii_chart_is_plain_characters():
    from tm_tui.core.arm import default_profile
    from tm_tui.ui.waypoints.chart import chart_text

    program = load_program(EXAMPLE, default_profile())
    text = chart_text(program, 3, 70, 10, ascii=True).plain
    assert text.isascii() and "*" in text and "trunk" in text
    assert not chart_text(program, 3, 70, 10).plain.isascii()  # braille by default


async def test_jogs_on_another_tab_are_in_the_waypoints_view_and_message_when_it_shows():
    """While another tab shows, the Waypoints pane does not redraw its view and message for
    every jog (that made Textual lay out the whole screen each key); they catch up on F4."""
    from textual.widgets import Static

    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f4")
        await pilot.pause()
        view = app.query_one("#wp-view")
        home_scene = view.scene
        await pilot.press("f2")
        await pilot.pause()
        for _ in range(4):
            await pilot.press("right")  # the trunk
        app.session.say("four steps of the trunk")
        await pilot.pause()
        assert view.scene is home_scene  # hidden: not redrawn
        await pilot.press("f4")
        await pilot.pause()
        assert view.scene is not home_scene
        arm_now = [p for p in view.scene.items if getattr(p, "points", None) is not None]
        arm_home = [p for p in home_scene.items if getattr(p, "points", None) is not None]
        assert any(
            a.points.shape != b.points.shape or (a.points != b.points).any()
            for a, b in zip(arm_now, arm_home, strict=False)
        )
        message = app.query_one("#wp-message", Static)
        assert "four steps of the trunk" in str(message.render())
