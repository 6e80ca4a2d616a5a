"""D-H Assist pane, headless: frames, modes, cell edits, matrices, step-through, presets, files."""

import re

import numpy as np
import pytest
from textual.app import App, ComposeResult
from textual.events import Key
from textual.widgets import Footer

from tm_tui.core.dhexport import markdown_table
from tm_tui.core.dhtable import COLUMNS, MOVE, DHTable
from tm_tui.core.presets import load_preset, preset_keys
from tm_tui.ui.dh.grid import DHGrid
from tm_tui.ui.dh.pane import DHAssistPane
from tm_tui.ui.dh.panels import TextBlock
from tm_tui.ui.dh.scene import STEP_STYLE
from tm_tui.ui.widgets.views import Polyline


class Host(App):
    """The pane alone with a footer, as the app's D-H Assist tab shows it."""

    def __init__(self, table: DHTable | None = None):
        super().__init__()
        self.table = table

    def compose(self) -> ComposeResult:
        yield DHAssistPane(self.table, ascii=False)
        yield Footer()

    def on_mount(self) -> None:
        self.query_one(DHGrid).focus()


def shown_matrices(text: str) -> list[np.ndarray]:
    """The 4x4 matrices in the panel text, in order."""
    rows = [
        [float(v) for v in line.split()]
        for line in text.splitlines()
        if re.fullmatch(r"\s*(-?\d+\.\d{3}\s+){3}-?\d+\.\d{3}\s*", line)
    ]
    return [np.array(rows[k : k + 4]) for k in range(0, len(rows), 4)]


def grid_text(pane: DHAssistPane, row: int, column: str) -> str:
    return pane.query_one(DHGrid).cell(row, COLUMNS.index(column))


async def test_frame_count_joint_type_and_table_rows():
    app = Host()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        await pilot.press("n", "ctrl+u", "1", "2", "enter")
        assert pane.table.n == 12 and pane.query_one(DHGrid).row_count == 12
        assert len(pane.views()[0].scene.items) > 12  # the new frames are drawn
        pane.select(5, "d")
        await pilot.press("t")
        assert pane.table.rows[5].joint == "prismatic" and grid_text(pane, 5, "joint") == "P"
        assert grid_text(pane, 5, "q_max") == "200"  # mm, no degree sign
        await pilot.press("n", "ctrl+u", "4", "0", "enter")  # too many: refused, bar stays
        assert pane.table.n == 12 and "1 to 32" in pane.message and pane._editing == ("frames",)


async def test_edit_a_cell_and_refuse_bad_input():
    app = Host()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(1, "a")
        await pilot.press("enter", "ctrl+u", *"7 in", "enter")
        assert pane.table.rows[1].a == 177.8 and "a = 177.8 mm" in pane.message
        before = pane.table.rows
        await pilot.press("enter", "ctrl+u", *"1x", "enter")
        assert pane.table.rows == before and "must be a number in mm" in pane.message
        assert pane._editing is not None  # still open with the text, to fix it
        await pilot.press("backspace", "enter")  # "1"
        assert pane.table.rows[1].a == 1 and grid_text(pane, 1, "a") == "1"
        await pilot.press("2")  # a digit on the table starts typing the cell
        await pilot.press("0", "enter")
        assert pane.table.rows[1].a == 20


async def test_shown_matrices_are_the_chains_and_follow_every_step():
    app = Host()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(2, "theta")
        await pilot.press("m", "left_parenthesis", "left_parenthesis")  # Move: elbow -30
        t = pane.table
        assert t.mode == MOVE and t.q[2] == -30
        A, T = shown_matrices(pane.panel_text)
        chain = t.chain
        np.testing.assert_allclose(A, chain.A(2, np.radians(-30)), atol=5e-4)
        np.testing.assert_allclose(T, chain.fkine_all(t.q_chain)[3], atol=5e-4)
        tip = chain.fkine(t.q_chain)[:3, 3]
        assert f"tip (frame 5): {tip[0]:.1f}, 0, {tip[2]:.1f} mm" in pane.panel_text
        await pilot.press("enter")  # Move mode: the structure is locked
        await pilot.press("right")
        assert "Move mode" in pane.message or pane._editing == ("cell", 2, "q")


async def test_move_mode_locks_the_structure_and_stops_at_limits():
    app = Host()
    async with app.run_test(size=(80, 24)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(2, "a")
        await pilot.press("m")
        assert pane.column == "q"
        await pilot.press("greater_than_sign")  # the elbow is at its upper limit, 0
        assert "upper limit" in pane.message and pane.table.q[2] == 0
        pane.edit_cell(2, "a")
        assert "Move mode locks the structure" in pane.message and pane._editing is None
        await pilot.press("n")
        assert pane._editing is None and pane.table.n == 5


async def test_step_through_draws_the_intermediate_frame():
    app = Host()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(3, "theta")  # the pitch frame: theta = 0 + 90 offset
        await pilot.press("s")
        assert pane.panel_text.startswith("step 1/4 of frame 4: Rz(θ = 90°)")
        elementary, so_far = shown_matrices(pane.panel_text)
        np.testing.assert_allclose(elementary[:2, :2], [[0, -1], [1, 0]], atol=1e-3)
        # the intermediate frame: one magenta polyline of its three axes (o, tip, gap) x 3
        (axes,) = [
            i
            for i in pane.views()[0].scene.items
            if isinstance(i, Polyline) and i.style == STEP_STYLE and len(i.points) == 9
        ]
        world = pane.table.T(2) @ so_far  # frame 3 (the parent) times the product so far
        np.testing.assert_allclose(axes.points[0], world[:3, 3], atol=1e-3)
        x_axis = axes.points[1] - axes.points[0]
        np.testing.assert_allclose(x_axis / np.linalg.norm(x_axis), world[:3, 0], atol=1e-3)
        await pilot.press("s", "s", "s")
        _, product = shown_matrices(pane.panel_text)
        np.testing.assert_allclose(product, pane.table.A(3), atol=5e-4)  # four steps make A4
        await pilot.press("s")
        assert pane.step == 0 and pane.panel_text.startswith("frame 4 (pitch)")


async def test_every_preset_loads_and_the_open_dialog_picks_one():
    app = Host(DHTable.empty(2))
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        for key in preset_keys():
            chain = load_preset(key)
            pane.load_chain(chain)
            assert pane.table.n == chain.n and pane.query_one(DHGrid).row_count == chain.n
            np.testing.assert_allclose(pane.table.tip, chain.fkine(pane.table.q_chain)[:3, 3])
        await pilot.press("o")  # the presets loaded above are unsaved changes: asked first
        assert "Unsaved changes to the D-H table" in app.screen.title_text
        await pilot.press("d")
        await pilot.press("down", "down", "enter")  # the third entry: Planar 3R
        assert pane.table.name == "Planar 3R" and pane.table.n == 3
        await pilot.press("o", "end", "enter")  # the last entry: an empty table of 3 frames
        assert pane.table.n == 3 and pane.table.tip == (0, 0, 0)
        await pilot.press("u")  # the arm that was there comes back
        assert pane.table.name == "Planar 3R"


async def test_save_reload_and_export(tmp_path):
    app = Host()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        pane.select(0, "d")
        pane.edit_cell(0, "d")
        pane.submit("200")
        path = tmp_path / "arm.toml"
        await pilot.press("ctrl+s")
        pane.query_one(DHGrid).editor.text = str(path)  # typing a long path costs seconds
        await pilot.press("enter")
        assert path.exists() and "saved" in pane.message
        rows = pane.table.rows
        pane.load_chain(load_preset("planar2r"))
        assert pane.open_file(str(path)) and pane.table.rows == rows
        assert not pane.open_file(str(tmp_path / "missing.toml")) and "no such file" in pane.message
        assert pane.table.rows == rows  # a bad file changes nothing
        md = tmp_path / "arm.md"
        pane.action_export()
        assert pane.submit(str(md)) and md.read_text() == markdown_table(pane.table.chain)
        pane.action_export()
        assert not pane.submit(str(tmp_path / "arm.docx")) and ".tex LaTeX" in pane.message


async def test_new_user_rebuilds_the_teachmover_from_an_empty_table():
    app = Host(DHTable.empty(5))
    async with app.run_test(size=(80, 24)) as pilot:
        pane = app.query_one(DHAssistPane)
        table_4_1 = [
            {"d": "195", "alpha": "90"},
            {"a": "177.8"},
            {"a": "177.8"},
            {"theta": "90", "alpha": "90"},
            {"d": "96.5"},
        ]
        for i, cells in enumerate(table_4_1):
            for column, text in cells.items():
                pane.edit_cell(i, column)
                assert pane.submit(text), pane.message
        await pilot.pause()
        np.testing.assert_allclose(pane.table.tip, (452.1, 0, 195), atol=1e-9)
        assert "tip (frame 5): 452.1, 0, 195 mm" in pane.panel_text


async def test_views_redraw_after_an_edit_and_copy_puts_text_on_the_clipboard():
    app = Host()
    async with app.run_test(size=(120, 40)) as pilot:
        pane = app.query_one(DHAssistPane)
        views = [v for v in pane.views() if v.display and not v.has_class("dh-hidden")]
        assert len(views) == 4
        before = [v.render_count for v in views]
        await pilot.press("greater_than_sign")  # frame 1, a: 0 -> 1 mm
        await pilot.pause()
        assert all(v.render_count > b for v, b in zip(views, before, strict=True))
        await pilot.press("p", "y")
        assert "d (mm)  theta (deg)  a (mm)  alpha (deg)" in app.clipboard
        iso = pane.query_one("#dh-view-iso")
        azimuth = iso.projection.azimuth
        await pilot.press("right_square_bracket")  # turn the 3D view, as in the Command pane
        assert iso.projection.azimuth == azimuth + 15 and f"az {azimuth + 15:.0f}" in iso.title


@pytest.mark.parametrize("size", [(80, 24), (120, 40)])
def test_snapshot(snap_compare, size):
    async def setup(pilot):
        pane = pilot.app.query_one(DHAssistPane)
        pane.select(1, "a")
        await pilot.pause()

    assert snap_compare(Host(), terminal_size=size, run_before=setup)


async def test_a_long_table_scrolls_to_the_active_frame_at_80x24():
    app = Host(DHTable.empty(12))
    async with app.run_test(size=(80, 24)) as pilot:
        pane = app.query_one(DHAssistPane)
        grid = pane.query_one(DHGrid)
        await pilot.pause()
        assert grid.size.height < 13  # not every row fits
        await pilot.press("end", "pageup", "pagedown")  # to frame 12 (pagedown: +10 rows)
        await pilot.press("down")
        lines = [grid.render_line(y).text for y in range(grid.size.height)]
        assert pane.table.active == 11 and lines[-1].split()[0] == "12"
        assert lines[1].startswith("▲")  # rows above are hidden, and it says so


async def test_a_burst_of_keys_is_applied_in_the_order_typed():
    # tmux, a paste or a slow SSH link deliver keys faster than the app handles them
    app = Host(DHTable.empty(2))
    async with app.run_test(size=(80, 24)) as pilot:
        pane = app.query_one(DHAssistPane)
        burst = [*"ll195", "enter", *"rrr90", "enter", "down", *"lll7", "space", "i", "n", "enter"]
        names = {"l": "left", "r": "right"}
        for k in burst:
            key = names.get(k, k)
            char = {"space": " ", "enter": "\r"}.get(key, k if len(k) == 1 else None)
            app.post_message(Key(key, char))  # no pause between keys
        await pilot.pause()
        rows = pane.table.rows
        assert (rows[0].d, rows[0].alpha, rows[1].d) == (195, 90, 177.8)


async def test_in_the_app_f3_opens_the_pane_and_ascii_mode_draws_only_ascii():
    from tm_tui.ui.app import TmTuiApp

    app = TmTuiApp(ascii=True, connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("f3")
        pane = app.query_one(DHAssistPane)
        grid = pane.query_one(DHGrid)
        assert app.focused is grid  # keys go straight to the table
        await pilot.press("s")  # the step-through text has θ and ° in Unicode
        await pilot.pause()
        shown = [grid.render_line(y).text for y in range(grid.size.height)]
        shown += [b.content.plain for b in pane.query(TextBlock)]
        shown += [line for v in pane.views() if v.display for line in v.paint(30, 8).row_strings()]
        assert all(line.isascii() for line in shown), [s for s in shown if not s.isascii()]
        assert "Rz(th = 0 deg)" in pane.query_one("#dh-matrices", TextBlock).content.plain


async def test_in_the_app_escape_stops_and_cancels_a_half_typed_cell():
    """Esc is the app's emergency stop; in the D-H table it also drops what was being typed."""
    from tm_tui.ui.app import TmTuiApp

    app = TmTuiApp(connect=False)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.press("f3")
        pane = app.query_one(DHAssistPane)
        before = [r.d for r in pane.table.rows]
        await pilot.press("enter", "ctrl+u", "9", "9")
        assert pane.edit_text is not None
        await pilot.press("escape")
        assert pane.edit_text is None
        assert [r.d for r in pane.table.rows] == before
