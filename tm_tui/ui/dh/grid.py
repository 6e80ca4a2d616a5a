"""``DHGrid``: the D-H table on screen, a small cell grid built for live updates.

Textual's DataTable re-renders every cell whenever one changes; nudging a parameter changes one
or two cells many times a second, so this grid keeps one rendered strip per row and redraws
only the rows whose cells, highlight or cursor changed. It shows a header, a frame-number label
per row and a window of rows that follows the cursor when the table is taller than the space.

Keys: arrows move the cursor, Home/End go to the first/last column, Page Up/Down jump, Enter
selects. A click selects the cell under the mouse.

Keys are handled in ``on_key``, in the order they arrive, and handed to the pane (a
``GridHandler``) there rather than through bindings: Textual runs bindings after a key has
bubbled up to the app, while the grid goes on with the next key of a fast burst (pasted, sent
by tmux, or batched by a slow SSH link), so "down, 1, 9, 5, enter" could act as "1, down, 9...".
While a value is typed the grid keeps the focus and a ``LineEditor`` takes every key.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache
from typing import Protocol

from rich.segment import Segment
from rich.style import Style
from rich.text import Text
from textual.events import Click, Key
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget


class GridHandler(Protocol):
    """What the grid calls, in the order keys arrive (the pane implements it)."""

    def grid_highlight(self, row: int, column: int) -> None: ...
    def grid_select(self, row: int, column: int) -> None: ...
    async def grid_key(self, key: str, character: str | None) -> bool: ...
    async def grid_submit(self, text: str) -> None: ...
    def grid_cancel(self) -> None: ...
    def grid_edit_changed(self) -> None: ...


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

    # navigation, in on_key (not bindings: see the module docstring)
    MOVES = {
        "up": (-1, 0),
        "down": (1, 0),
        "left": (0, -1),
        "right": (0, 1),
        "pageup": (-10, 0),
        "pagedown": (10, 0),
    }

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
        self.editor: LineEditor | None = None
        self.ascii = False  # "^"/"v" instead of the arrows that say rows are hidden
        self.handler: GridHandler | None = None  # the pane: told of every key, in order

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
        if self.handler is not None:
            self.handler.grid_select(self.cursor_row, self.cursor_column)
        else:
            self.post_message(self.CellSelected(self, self.cursor_row, self.cursor_column))

    def _go(self, row: int, column: int) -> None:
        row = max(0, min(row, len(self._rows) - 1))
        column = max(0, min(column, len(self.headers) - 1))
        if (row, column) != (self.cursor_row, self.cursor_column):
            self.cursor_row, self.cursor_column = row, column
            self._follow()
            self.refresh()
            if self.handler is not None:
                self.handler.grid_highlight(row, column)
            else:
                self.post_message(self.CellHighlighted(self, row, column))

    # --- keys: everything in order, in this widget's own queue -----------------------------

    def start_edit(self, text: str, *, select: bool = True) -> None:
        """Capture keys into a one-line editor until Enter or Tab. The text is a default and
        selected, so the first key typed replaces it (as in every prompt of the app); with
        ``select=False`` typing goes on after it (the text is what was typed already)."""
        self.editor = LineEditor(text, select=select)
        if self.handler is not None:
            self.handler.grid_edit_changed()

    def stop_edit(self) -> None:
        self.editor = None

    async def on_key(self, event: Key) -> None:
        handler = self.handler
        ed = self.editor
        if ed is not None:
            # every key belongs to the editor while it is open: none may reach a binding
            event.stop()
            event.prevent_default()
            outcome = ed.key(event.key, event.character)
            if handler is None:
                return
            if outcome == "submit":
                await handler.grid_submit(ed.text)  # closes the editor when the value is taken
            elif outcome == "cancel":
                self.editor = None
                handler.grid_cancel()
            else:
                handler.grid_edit_changed()
            return
        move = self.MOVES.get(event.key)
        if move is not None or event.key in ("home", "end", "enter"):
            event.stop()
            event.prevent_default()
            if event.key == "enter":
                self.action_select()
            elif move is None:
                self.action_edge(-1 if event.key == "home" else 1)
            else:
                self.action_move(*move)
            return
        if handler is not None and await handler.grid_key(event.key, event.character):
            event.stop()
            event.prevent_default()

    def on_paste(self, event) -> None:
        if self.editor is not None:
            event.stop()
            self.editor.insert(event.text.splitlines()[0] if event.text else "")
            if self.handler is not None:
                self.handler.grid_edit_changed()

    def on_blur(self) -> None:
        if self.editor is not None:
            self.editor = None
            if self.handler is not None:
                self.handler.grid_cancel()

    def on_click(self, event: Click) -> None:
        if self.editor is not None:
            return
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
            more = "^" if self.ascii else "▲"
        elif y == self.size.height - 1 and i < len(self._rows) - 1:
            more = "v" if self.ascii else "▼"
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


class LineEditor:
    """A one-line text editor driven by key names: the grid's edit bar, no widget of its own."""

    def __init__(self, text: str = "", *, select: bool = True) -> None:
        self.text = text
        self.cursor = len(text)
        self.selected = select and bool(text)  # the whole text, replaced by the first key

    def insert(self, chars: str) -> None:
        if self.selected:
            self.text, self.cursor, self.selected = "", 0, False
        self.text = self.text[: self.cursor] + chars + self.text[self.cursor :]
        self.cursor += len(chars)

    def key(self, key: str, character: str | None) -> str | None:
        """Apply one key; returns "submit", "cancel" or None."""
        if key == "enter":
            return "submit"
        if key in ("tab", "shift+tab"):
            return "cancel"
        selected, self.selected = self.selected, False
        if key == "backspace":
            if selected:
                self.text, self.cursor = "", 0
            elif self.cursor:
                self.text = self.text[: self.cursor - 1] + self.text[self.cursor :]
                self.cursor -= 1
        elif key == "delete":
            if selected:
                self.text, self.cursor = "", 0
            else:
                self.text = self.text[: self.cursor] + self.text[self.cursor + 1 :]
        elif key == "left":
            self.cursor = 0 if selected else max(0, self.cursor - 1)
        elif key == "right":
            self.cursor = min(len(self.text), self.cursor + 1)
        elif key in ("home", "ctrl+a"):
            self.cursor = 0
        elif key in ("end", "ctrl+e"):
            self.cursor = len(self.text)
        elif key == "ctrl+u":
            self.text, self.cursor = self.text[self.cursor :], 0
        elif key == "ctrl+k":
            self.text = self.text[: self.cursor]
        elif character and character.isprintable():
            self.selected = selected
            self.insert(character)
        return None

    def render(self, style_cursor: str = "reverse") -> Text:
        """The text with the cursor (or the selection) shown."""
        if self.selected:
            return Text(self.text, style_cursor)
        out = Text(self.text[: self.cursor])
        out.append(self.text[self.cursor : self.cursor + 1] or " ", style_cursor)
        out.append(self.text[self.cursor + 1 :])
        return out
