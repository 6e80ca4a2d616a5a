"""Send only what changed: a jog rewrites the rows it changes and nothing else (issue 14).

Headless, through the real compositor: ``Written`` renders each screen update the app makes,
as a terminal would receive it, and the screen before and after says which cells changed.
"""

from textual.app import App, ComposeResult

from tests.ui.render_helpers import (
    HiddenDrawRequests,
    Written,
    rows_of,
    unchanged_chops,
    visible_cells,
)
from tests.ui.test_messages import shown
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.command.pane import CommandPane
from tm_tui.ui.command.panels import bar
from tm_tui.ui.header import SessionHeader
from tm_tui.ui.widgets.key_footer import KeyFooter
from tm_tui.ui.widgets.views import Marker, ProjectedView, Projection, Scene


async def all_mounted(app: TmTuiApp, pilot) -> None:
    """Wait until the hidden panes (mounted one by one after the first frame) and the footer
    are in: what they draw as they arrive is not what the key under test sends."""
    for _ in range(200):
        await pilot.pause()
        if len(app.panes) == 4 and all(p.is_mounted for p in app.panes.values()):
            break
    assert app.query_one(KeyFooter).is_mounted
    await pilot.pause()


async def test_a_trunk_jog_sends_only_the_rows_it_changes():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await all_mounted(app, pilot)
        pane = app.query_one(CommandPane)
        before = visible_cells(app)
        written = Written(app)
        await pilot.press("right")  # the trunk (row 1 is selected) one step
        await pilot.pause()
        after = visible_cells(app)
        assert app.session.q_deg[0] != 0.0
        # nothing that looks the same afterwards is written again
        assert unchanged_chops(written, before, after) == []
        sent = written.rows()
        joints = rows_of(pane.joint_panel)
        assert [y for y in joints if y in sent] == [joints.start + 1]  # the trunk's row only
        # the lateral view turns with the trunk: the arm in its plane looks the same
        lateral = pane.views["lateral"].region
        assert not [c for c in written.chops() if lateral.contains(c[1], c[0])]
        for widget in (app.query_one(SessionHeader), app.query_one(KeyFooter)):
            assert not sent & set(rows_of(widget)), type(widget).__name__
        # the pitch and roll rows of the Cartesian panel keep their values
        cartesian = rows_of(pane.cartesian_panel)
        assert cartesian[4] not in sent and cartesian[5] not in sent


async def test_selecting_a_row_rewrites_the_two_rows_whose_mark_moved():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await all_mounted(app, pilot)
        pane = app.query_one(CommandPane)
        written = Written(app)
        await pilot.press("3")  # the elbow's row
        await pilot.pause()
        joints = rows_of(pane.joint_panel)
        assert written.rows() == {joints.start + 1, joints.start + 3}


async def test_a_message_the_header_does_not_show_leaves_it_alone():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        written = Written(app)
        app.session.say("step fine", "info")
        await pilot.pause()
        assert 0 not in written.rows()  # the header's row


async def test_a_hidden_pane_asks_for_no_drawing_while_another_pane_animates():
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.press("f4")  # the Waypoints pane; the Command pane is hidden
        await pilot.pause()
        asked = HiddenDrawRequests(app)
        for trunk in (10.0, 20.0, 30.0, 40.0):  # four frames of an animation
            app.session.preview_pose((trunk, 5.0, -20.0, 0.0, 0.0), 10.0)
            await pilot.pause()
        # at most once each (to forget what they showed), not once a frame
        assert all(n <= 1 for n in asked.asked.values()), asked.asked
        await pilot.press("f2")  # back: the Command pane shows the last pose
        await pilot.pause()
        pane = app.query_one(CommandPane)
        assert "40.0°" in shown(app, pane.joint_panel)
        assert f"{app.session.target.x:.1f} mm" in shown(app, pane.cartesian_panel)


class OneView(App):
    def __init__(self, view: ProjectedView) -> None:
        super().__init__()
        self.view = view

    def compose(self) -> ComposeResult:
        yield self.view


async def test_a_view_sends_only_the_rows_a_moving_marker_leaves_and_enters():
    view = ProjectedView(Projection("top"), bounds=(-400, 400, -200, 200), ticks=False)
    app = OneView(view)
    async with app.run_test(size=(40, 12)) as pilot:
        view.set_scene(Scene.of([Marker((0, 150, 0), "x", 2, "red")]))
        await pilot.pause()
        before = visible_cells(app)
        written = Written(app)
        view.set_scene(Scene.of([Marker((0, -150, 0), "x", 2, "red")]))  # from top to bottom
        await pilot.pause()
        after = visible_cells(app)
        changed = {y for y in range(12) if before[y] != after[y]}
        assert written.rows() == changed and 0 < len(changed) <= 4
        # a new scene that looks the same: rasterised, nothing sent
        written.chunks.clear()
        n = view.render_count
        view.set_scene(Scene.of([Marker((0, -150, 0), "x", 2, "red")]))
        await pilot.pause()
        assert view.render_count == n + 1 and written.rows() == set()


async def test_a_view_row_is_few_colour_runs():
    view = ProjectedView(Projection("front"), bounds=(-400, 400, -200, 200), ticks=False)
    app = OneView(view)
    async with app.run_test(size=(40, 12)) as pilot:
        # two dots of one colour far apart on one row, and nothing else
        view.set_scene(
            Scene.of(
                [
                    Marker((-300, 0, 0), "dot", 0.4, "red"),
                    Marker((300, 0, 0), "dot", 0.4, "red"),
                ]
            )
        )
        await pilot.pause()
        row = next(s for s in view.draw() if any("⠀" < seg.text.strip()[:1] for seg in s))
        # the blanks between and around them take the dots' colour: one run for the whole row
        assert len(list(row)) == 1


def test_a_limit_bar_is_one_colour_run_per_part():
    # track, fill from zero to the value, the knob, the track again
    text = bar(30.0, -90.0, 90.0, 21, ascii=False)
    assert text.plain == "──────────━━━●───────"
    runs = [(text.plain[s.start : s.end], str(s.style)) for s in text.spans]
    assert runs == [
        ("──────────", "bright_black"),
        ("━━━", "cyan"),
        ("●", "bold"),
        ("───────", "bright_black"),
    ]
