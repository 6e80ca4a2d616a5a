"""The Waypoints grid scrolled sideways never shows part of a column (trunk 26.41 cut to "1"
read as 1 degree): every cell on screen is a whole column's value or absent, and the row number
and the status column stay in view at every position."""

import shutil
from pathlib import Path

import pytest

from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.waypoints.pane import WaypointsPane

EXAMPLE = Path("programs/waypoints/pick_and_place.toml").resolve()
LONG_NOTE = "pick the red block up from the left tray, slowly"


def runs(tokens: list[str], full: list[str]) -> bool:
    """True when ``tokens`` are a contiguous run of whole tokens of ``full`` (or none)."""
    n = len(tokens)
    return n == 0 or any(full[k : k + n] == tokens for k in range(len(full) - n + 1))


def check_screen(pane: WaypointsPane, where: str) -> None:
    grid = pane.grid
    label = grid._row_label_column_width
    keys = [c.key for c in grid.columns_shown]
    status = keys.index("status")
    fixed = grid.fixed_columns  # columns that never scroll (left of the scrolling part)
    left = label + sum(c.get_render_width(grid) for c in grid.ordered_columns[:fixed])
    header = [str(c.label.plain) for c in grid.ordered_columns]
    lines = [grid.render_line(y).text for y in range(grid.size.height)]
    assert lines[0][label:left].split() == header[:fixed], f"{where}: the status header"
    shown = lines[0][left:].split()
    assert runs(shown, header[fixed:]), f"{where}: header {shown}"
    assert "status" in lines[0].split(), f"{where}: the status column is out of view"
    first = int(grid.scroll_y)
    for y, line in enumerate(lines[1:]):
        i = first + y
        if i >= grid.row_count:
            break
        cells = [cell.plain for cell in grid.get_row_at(i)]
        assert line[:label].split()[-1].lstrip("▶>") == str(i + 1), f"{where}: row number"
        assert line[label:left].split() == cells[:fixed], f"{where}: row {i + 1} status"
        full = [word for text in cells[fixed:] for word in text.split()]
        shown = line[left:].split()
        assert runs(shown, full), f"{where}: row {i + 1} shows {shown} of {full}"
        assert cells[status] in line.split(), f"{where}: row {i + 1} without its status"


@pytest.mark.parametrize("size", [(120, 40), (80, 24), (70, 24)])
async def test_sideways_every_cell_is_whole_or_absent(size, tmp_path):
    program = tmp_path / "pick.toml"
    shutil.copy(EXAMPLE, program)
    app = TmTuiApp(connect=False)
    async with app.run_test(size=size) as pilot:
        s = app.session
        s.open_program(program)
        await pilot.press("f4")
        await pilot.pause()
        pane = app.query_one(WaypointsPane)
        s.editor.set_cell(2, "trunk", 26.41, arm=s.arm)
        for row in (1, 2, 4):
            s.editor.set_note(row, LONG_NOTE)
        pane._sync()
        await pilot.pause()
        grid = pane.grid
        for _ in range(100):  # the tab takes the focus on its next idle
            if grid.has_focus:
                break
            await pilot.pause()
        assert grid.has_focus
        columns = len(grid.columns_shown)
        # the cursor, column by column, to the note and back
        for step in range(columns):
            check_screen(pane, f"{size} right x{step} (scroll {grid.scroll_x})")
            await pilot.press("right")
        for step in range(columns):
            await pilot.press("left")
            check_screen(pane, f"{size} left x{step} (scroll {grid.scroll_x})")
        # the scrollbar or the mouse wheel, one cell at a time, both ways
        end = int(grid.max_scroll_x)
        for x in [*range(end + 1), *range(end, -1, -1)]:
            grid.scroll_to(x=x, animate=False)
            await pilot.pause()
            check_screen(pane, f"{size} scrolled to {x} (at {grid.scroll_x})")
        if size == (120, 40):
            assert end > 0 and "note" in [c.key for c in grid.columns_shown]  # it did scroll
