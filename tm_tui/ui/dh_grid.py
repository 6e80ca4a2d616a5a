"""``DHGrid``: the D-H table on screen, a small cell grid built for live updates.

Textual's DataTable re-renders every cell whenever one changes; nudging a parameter changes one
or two cells many times a second, so this grid keeps one rendered strip per row and redraws
only the rows whose cells, highlight or cursor changed. It shows a header, a frame-number label
per row and a window of rows that follows the cursor when the table is taller than the space.

Keys: arrows move the cursor, Home/End go to the first/last column, Page Up/Down jump, Enter
posts ``CellSelected``. A click selects the cell under the mouse.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

from rich.segment import Segment
from rich.style import Style
from rich.text import Text
from textual.binding import Binding
from textual.events import Click
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget


@lru_cache(maxsize=64)
def _style(spec: str) -> Style:
    return Style.parse(spec) if spec else Style()


class DHGrid(Widget, can_focus=True):
    """Rows of text cells under a header; one cell has the cursor."""

    COMPONENT_CLASSES = {"dh-grid--header", "dh-grid--cursor", "dh-grid--label"}
    DEFAULT_CSS = """
    DHGrid {
        height: auto;
        max-height: 45%;
    }
    DHGrid > .dh-grid--header {
        text-style: bold;
        background: $panel;
    }
    DHGrid > .dh-grid--label {
        color: $text-muted;
    }
    DHGrid > .dh-grid--cursor {
        background: $accent 40%;
    }
    DHGrid:focus > .dh-grid--cursor {
        background: $accent;
        color: $text;
    }
    """

    BINDINGS = [
        Binding("up", "move(-1, 0)", "up", show=False),
        Binding("down", "move(1, 0)", "down", show=False),
        Binding("left", "move(0, -1)", "left", show=False),
        Binding("right", "move(0, 1)", "right", show=False),
        Binding("home", "edge(-1)", "first column", show=False),
        Binding("end", "edge(1)", "last column", show=False),
        Binding("pageup", "move(-10, 0)", "page up", show=False),
        Binding("pagedown", "move(10, 0)", "page down", show=False),
        Binding("enter", "select", "edit", show=False),
    ]

    class CellHighlighted(Message):
        """The cursor moved to (row, column)."""

        def __init__(self, grid: DHGrid, row: int, column: int) -> None:
            super().__init__()
            self.grid = grid
            self.row = row
            self.column = column

        @property
        def control(self) -> DHGrid:
            return self.grid

    class CellSelected(CellHighlighted):
        """Enter (or a click on the cursor cell) on (row, column)."""

    def __init__(
        self,
        headers: Sequence[str],
        *,
        right: Sequence[bool] | None = None,
        name: str | None = None,
        id: str | None = None,
        classes: str | None = None,
    ) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.headers = list(headers)
        self.right = list(right) if right is not None else [False] * len(self.headers)
        self._rows: list[list[Text]] = []
        self._labels: list[Text] = []
        self.cursor_row = 0
        self.cursor_column = 0
        self._top = 0  # first row shown when not all fit
        self._widths: list[int] = []
        self._label_width = 2
        self._cache: dict[int, tuple[tuple, Strip]] = {}
        self.render_count = 0  # rows rendered (tests and the benchmark read it)
        self._laid_out_rows = -1

    # --- content ------------------------------------------------------------------------------

    @property
    def row_count(self) -> int:
        return len(self._rows)

    def cell(self, row: int, column: int) -> str:
        return self._rows[row][column].plain

    def set_rows(self, rows: Sequence[Sequence[Text]], labels: Sequence[Text]) -> None:
        """Replace the content; only rows that differ (or all, if widths change) redraw."""
        self._rows = [list(r) for r in rows]
        self._labels = list(labels)
        widths = [len(h) for h in self.headers]
        for r in self._rows:
            for k, c in enumerate(r):
                widths[k] = max(widths[k], c.cell_len)
        label_width = max([2, *(lab.cell_len for lab in self._labels)])
        if widths != self._widths or label_width != self._label_width:
            self._widths, self._label_width = widths, label_width
            self._cache.clear()
        n = len(self._rows)
        self.cursor_row = min(self.cursor_row, max(0, n - 1))
        # a new row count changes the height; otherwise only lines change (no layout pass)
        self.refresh(layout=n != self._laid_out_rows)
        self._laid_out_rows = n

    def move_cursor(self, row: int | None = None, column: int | None = None) -> None:
        """Put the cursor on (row, column) without posting a message."""
        if row is not None:
            self.cursor_row = max(0, min(row, len(self._rows) - 1))
        if column is not None:
            self.cursor_column = max(0, min(column, len(self.headers) - 1))
        self._follow()
        self.refresh()

    # --- keys and mouse -------------------------------------------------------------------------

    def action_move(self, rows: int, columns: int) -> None:
        self._go(self.cursor_row + rows, self.cursor_column + columns)

    def action_edge(self, side: int) -> None:
        self._go(self.cursor_row, 0 if side < 0 else len(self.headers) - 1)

    def action_select(self) -> None:
        self.post_message(self.CellSelected(self, self.cursor_row, self.cursor_column))

    def _go(self, row: int, column: int) -> None:
        row = max(0, min(row, len(self._rows) - 1))
        column = max(0, min(column, len(self.headers) - 1))
        if (row, column) != (self.cursor_row, self.cursor_column):
            self.cursor_row, self.cursor_column = row, column
            self._follow()
            self.refresh()
            self.post_message(self.CellHighlighted(self, row, column))

    def on_click(self, event: Click) -> None:
        y = event.y - 1  # below the header
        if y < 0:
            return
        row = self._top + y
        x = event.x - (self._label_width + 2)
        column = None
        for k, w in enumerate(self._widths):
            if 0 <= x < w + 2:
                column = k
                break
            x -= w + 2
        if column is None or row >= len(self._rows):
            return
        again = (row, column) == (self.cursor_row, self.cursor_column)
        self._go(row, column)
        if again:
            self.action_select()

    # --- drawing ------------------------------------------------------------------------------

    def get_content_height(self, container, viewport, width: int) -> int:
        return len(self._rows) + 1

    def _visible_rows(self) -> int:
        return max(1, self.size.height - 1)

    def _follow(self) -> None:
        """Scroll the window of rows so the cursor row is shown."""
        if self.size.height < 2:
            return  # not laid out yet: on_resize follows once the size is known
        shown = self._visible_rows()
        if self.cursor_row < self._top:
            self._top = self.cursor_row
        elif self.cursor_row >= self._top + shown:
            self._top = self.cursor_row - shown + 1
        self._top = max(0, min(self._top, max(0, len(self._rows) - shown)))

    def on_resize(self) -> None:
        self._follow()
        self.refresh()

    def render_line(self, y: int) -> Strip:
        width = self.size.width
        if y == 0:
            return self._header(width)
        i = self._top + y - 1
        if i >= len(self._rows):
            return Strip.blank(width, self.rich_style)
        cursor = self.cursor_column if i == self.cursor_row else -1
        more = ""
        if y == 1 and self._top > 0:
            more = "▲"
        elif y == self.size.height - 1 and i < len(self._rows) - 1:
            more = "▼"
        key = (tuple(self._rows[i]), self._labels[i], cursor, more, width, self.has_focus)
        hit = self._cache.get(i)
        if hit is not None and hit[0] == key:
            return hit[1]
        strip = self._render_row(i, cursor, more, width)
        self._cache[i] = (key, strip)
        self.render_count += 1
        return strip

    def _header(self, width: int) -> Strip:
        style = self.rich_style + self.get_component_rich_style("dh-grid--header")
        parts = [" " * (self._label_width + 2)]
        for k, (h, w) in enumerate(zip(self.headers, self._widths, strict=True)):
            parts.append(" " + (h.rjust(w) if self.right[k] else h.ljust(w)) + " ")
        return Strip([Segment("".join(parts), style)]).adjust_cell_length(width, style)

    def _render_row(self, i: int, cursor: int, more: str, width: int) -> Strip:
        base = self.rich_style
        label = self._labels[i]
        label_style = base + self.get_component_rich_style("dh-grid--label")
        lab_text = label.plain.rjust(self._label_width)
        segs = [
            Segment(more or " ", label_style),
            Segment(lab_text, label_style + _style(str(label.style))),
            Segment(" ", base),
        ]
        cursor_style = self.get_component_rich_style("dh-grid--cursor")
        for k, (cell, w) in enumerate(zip(self._rows[i], self._widths, strict=True)):
            text = cell.plain
            padded = " " + (text.rjust(w) if self.right[k] else text.ljust(w)) + " "
            style = base + _style(str(cell.style))
            if k == cursor:
                style = style + cursor_style
            segs.append(Segment(padded, style))
        return Strip(segs).adjust_cell_length(width, base)
