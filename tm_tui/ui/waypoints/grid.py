"""The waypoint grid: a program as a table, one row per waypoint, and its inline cell editor.

``WaypointGrid`` is a ``DataTable`` with a cell cursor. Its columns are the safety status, the
joints (deg), the grip (mm), the speed, the tip's Cartesian pose (derived by FK, never stored)
and the note. When the pane is too narrow for all of them, it shows either the joints or the
tip's pose (``t`` switches) beside status, grip and speed. Rows keep their keys across edits and
only the cells that changed are rewritten, so editing never scrolls the table or moves the
cursor. Sideways it scrolls by whole columns and never shows part of one; the row number and
the status (a fixed column) never scroll away.

``CellEditScreen`` is the inline editor: an input over the cell, Enter commits (a refused value
keeps the editor open with the reason), Esc cancels (the app's Esc also stops the arm).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from rich.text import Text
from textual import events
from textual.app import ComposeResult
from textual.binding import Binding
from textual.coordinate import Coordinate
from textual.geometry import Region
from textual.message import Message
from textual.screen import ModalScreen
from textual.strip import Strip
from textual.widgets import DataTable, Input, Static
from textual.widgets.data_table import RowKey

from tm_tui.core.program import Program
from tm_tui.ui.widgets.cell_keys import starts_number
from tm_tui.ui.widgets.prompt import PromptInput, TypeAhead

# status words and their colours (the grid's and the views': yellow for limits, red collisions)
STATUS_STYLES = {"ok": "green", "unreachable": "yellow", "limit": "yellow", "collision": "bold red"}


@dataclass(frozen=True)
class GridColumn:
    """One column: ``key`` is the editor's ``set_cell`` name (or "status")."""

    key: str
    header: str
    group: str  # "joints", "tip", "always" (every layout) or "wide" (only when all fit)
    unit: str
    width: int  # characters of the values (headers are at most this wide)
    what: str  # in words, for the editor's prompt

    @property
    def editable(self) -> bool:
        return self.key != "status"


# the status comes first and never scrolls away (with the row number): which rows are red
COLUMNS = (
    GridColumn("status", "status", "always", "", 9, "safety status"),
    GridColumn("trunk", "trunk", "joints", "deg", 7, "trunk angle"),
    GridColumn("shoulder", "shouldr", "joints", "deg", 7, "shoulder angle"),
    GridColumn("elbow", "elbow", "joints", "deg", 7, "elbow angle (relative to the upper arm)"),
    GridColumn("pitch", "pitch", "joints", "deg", 7, "pitch angle (relative to the forearm)"),
    GridColumn("roll", "roll", "joints", "deg", 7, "roll angle"),
    GridColumn("grip", "grip", "always", "mm", 5, "grip opening"),
    GridColumn("speed", "speed", "always", "", 5, "speed of the move here (empty: default)"),
    GridColumn("x", "x", "tip", "mm", 6, "tip x"),
    GridColumn("y", "y", "tip", "mm", 6, "tip y"),
    GridColumn("z", "z", "tip", "mm", 6, "tip z (height above the table)"),
    GridColumn("ground_pitch", "P.gnd", "tip", "deg", 6, "pitch to ground (0 level, up +)"),
    GridColumn("tip_roll", "R.tip", "tip", "deg", 6, "tip roll"),
    GridColumn("move", "move", "wide", "", 5, "move here: joint or line"),
    GridColumn("note", "note", "wide", "", 24, "note"),
)
# a line move's speed cell edits its tip speed: the same cell, another value
TIP_SPEED_COLUMN = GridColumn(
    "tip_speed", "speed", "hidden", "mm/s", 5, "tip speed of the line move here (empty: default)"
)
BY_KEY = {c.key: c for c in (*COLUMNS, TIP_SPEED_COLUMN)}
NOTE_SHOWN = 24  # characters of a note in its cell (the detail line shows all of it)


def layout_columns(mode: str) -> tuple[GridColumn, ...]:
    """The columns of a layout: "wide" (all), "joints" or "tip" (for narrow panes)."""
    if mode == "wide":
        return COLUMNS
    return tuple(c for c in COLUMNS if c.group in (mode, "always"))


def wide_width() -> int:
    """The pane width from which every column but the note fits (row label and scrollbar)."""
    return 6 + sum(c.width + 2 for c in COLUMNS if c.group != "wide") + 2


@dataclass(frozen=True)
class RowStatus:
    """The safety verdict on one waypoint and the move into it."""

    kind: str  # ok, limit, unreachable, collision
    reason: str  # "ok" or what is wrong, in words


def row_statuses(report) -> list[RowStatus]:
    """One ``RowStatus`` per waypoint from a safety ``ProgramReport``: the worse of the
    waypoint's own verdict and that of the move into it, and in words the waypoint's own
    problem first (a bad pose makes the move into it fail too)."""
    out = []
    for way, move in zip(report.waypoints, report.segments, strict=True):
        kinds = {way.kind, move.kind}
        kind = "collision" if "collision" in kinds else ("limit" if "limit" in kinds else "ok")
        if not way.ok:
            reason = way.message
        elif not move.ok:
            reason = f"the move here: {move.message}"
        else:
            reason = "ok"
        out.append(RowStatus(kind, reason))
    return out


def _fmt(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    return "0." + "0" * decimals if text.startswith("-") and float(text) == 0 else text


def row_cells(
    program: Program, index: int, pose: Sequence[float], status: RowStatus | None
) -> dict[str, Text]:
    """Every column's cell of row ``index`` (the pose is the waypoint's FK tip pose)."""
    wp = program.waypoints[index]
    cells: dict[str, Text] = {}
    for name, value in zip(("trunk", "shoulder", "elbow", "pitch", "roll"), wp.q_deg, strict=True):
        cells[name] = Text(_fmt(value, 2), justify="right")
    cells["grip"] = Text(_fmt(wp.grip_mm, 1), justify="right")
    if wp.is_line:  # a line's speed is its tip speed (in every layout: it shows the move type)
        cells["speed"] = Text(tip_speed_text(wp.tip_speed), style="cyan", justify="right")
    elif wp.speed is None:  # the program's default: dim, so an own speed stands out
        cells["speed"] = Text(str(program.default_speed), style="dim", justify="right")
    else:
        cells["speed"] = Text(str(wp.speed), justify="right")
    cells["move"] = Text(wp.move, style="bold cyan" if wp.is_line else "dim")
    for name, value in zip(("x", "y", "z", "ground_pitch", "tip_roll"), pose, strict=True):
        cells[name] = Text(_fmt(value, 1), justify="right")
    kind = status.kind if status is not None else "..."
    cells["status"] = Text(kind, style=STATUS_STYLES.get(kind, "dim"))
    note = wp.note if len(wp.note) <= NOTE_SHOWN else wp.note[: NOTE_SHOWN - 1] + "…"
    cells["note"] = Text(note, style="italic")
    return cells


def tip_speed_text(mm_s: float | None) -> str:
    """A line move's speed cell: its tip speed per second ("25/s"), "line" for the default."""
    if mm_s is None:
        return "line"
    return f"{mm_s:.0f}/s" if mm_s >= 10 else f"{mm_s:.1f}/s"


def _same(a: Text | None, b: Text) -> bool:
    # rich's Text equality ignores the base style (a default speed is dim, an own one not)
    return a is not None and a.plain == b.plain and a.style == b.style and a.spans == b.spans


class WaypointGrid(DataTable):
    """The program's rows; the pane fills it with ``show`` and reads the cursor."""

    BINDINGS = [
        Binding("enter", "select_cursor", "edit", tooltip="edit the cell (or type a number on it)"),
    ]

    class EditRequested(Message):
        """The user wants to edit the cursor cell (``initial``: a first character typed)."""

        def __init__(self, grid: WaypointGrid, row: int, column: str, initial: str | None):
            super().__init__()
            self.grid = grid
            self.row = row
            self.column = column
            self.initial = initial

        @property
        def control(self) -> WaypointGrid:
            return self.grid

    def __init__(self, *, ascii: bool = False, id: str | None = None) -> None:
        super().__init__(
            id=id,
            cursor_type="cell",
            zebra_stripes=True,
            cursor_foreground_priority="renderable",
            fixed_columns=1,  # the status
        )
        self.ascii = ascii
        self.mode = "wide"
        self.columns_shown: tuple[GridColumn, ...] = ()
        self._cells: list[dict[str, Text]] = []  # what each row shows now, by column key
        self._highlight: int | None = None
        self._rows_shown = 0
        self._pending: list[str] | None = None  # keys typed while an edit is opening

    # --- filling ------------------------------------------------------------------------------

    def set_mode(self, mode: str) -> bool:
        """Switch the layout ("wide", "joints", "tip"); True when the columns changed."""
        if mode == self.mode and self.columns_shown:
            return False
        column_key = self.column_key
        self.mode = mode
        self.columns_shown = layout_columns(mode)
        row = self.cursor_row
        self.clear(columns=True)
        for c in self.columns_shown:
            width = None if c.key == "note" else max(c.width, len(c.header))
            left = c.key in ("status", "note")
            header = Text(c.header, justify="left" if left else "right")
            self.add_column(header, key=c.key, width=width)
        cells, self._cells, self._rows_shown = self._cells, [], 0
        self._fill(cells)
        keys = [c.key for c in self.columns_shown]
        column = keys.index(column_key) if column_key in keys else 0
        self.move_cursor(row=min(row, max(0, len(cells) - 1)), column=column, scroll=True)
        return True

    def show(self, rows: list[dict[str, Text]], highlight: int | None = None) -> None:
        """Show these rows (cells by column key); rewrites only what changed."""
        if highlight != self._highlight:
            old, self._highlight = self._highlight, highlight
            for i in (old, highlight):
                if i is not None and i < len(self._cells):
                    self._cells[i] = {}  # force a rewrite of that row's style and label
        self._fill(rows)

    def _label(self, i: int) -> Text:
        mark = (">" if self.ascii else "▶") if i == self._highlight else " "
        return Text(f"{mark}{i + 1}", style="bold reverse" if i == self._highlight else "dim")

    def _styled(self, i: int, cell: Text) -> Text:
        if i != self._highlight:
            return cell
        out = cell.copy()
        out.stylize("bold reverse")
        return out

    def _fill(self, rows: list[dict[str, Text]]) -> None:
        n_old = self._rows_shown
        keys = [c.key for c in self.columns_shown]
        for i, cells in enumerate(rows):
            shown = [self._styled(i, cells[k]) for k in keys]
            if i >= n_old:
                self.add_row(*shown, key=str(i), label=self._label(i))
                self._cells.append(dict(cells))
                continue
            before = self._cells[i]
            if all(_same(before.get(k), cells[k]) for k in keys):
                continue
            for j, k in enumerate(keys):
                if not _same(before.get(k), cells[k]):
                    self.update_cell_at(Coordinate(i, j), shown[j], update_width=k == "note")
            row = self.rows.get(self._row_key(i))
            if row is not None:
                row.label = self._label(i)
            self._cells[i] = dict(cells)
            self.refresh_row(i)
        for i in range(len(rows), n_old):
            self.remove_row(str(i))
        del self._cells[len(rows) :]
        self._rows_shown = len(rows)

    def _row_key(self, i: int) -> RowKey:
        return RowKey(str(i))

    # --- sideways: whole columns only ---------------------------------------------------------
    # A column cut at an edge misleads: trunk 26.41 cut to "1" reads as 1 degree. The row number
    # and the status (a fixed column) never scroll; the other columns scroll by whole columns,
    # and a column that does not fit whole at either edge is blanked.

    def _column_spans(self) -> list[tuple[int, int]]:
        """(start, end) of each column, in cells from the left of the first column."""
        spans, x = [], 0
        for column in self.ordered_columns:
            width = column.get_render_width(self)
            spans.append((x, x + width))
            x += width
        return spans

    def _fixed_width(self) -> int:
        spans = self._column_spans()[: self.fixed_columns]
        return spans[-1][1] if spans else 0

    def validate_scroll_x(self, value: float) -> float:
        value = super().validate_scroll_x(value)
        # the offsets that put a column at the left of the scrolling part, and the end
        end = self.max_scroll_x
        fixed = self._fixed_width()
        spans = self._column_spans()[self.fixed_columns :]
        stops = sorted({float(a - fixed) for a, _ in spans if a - fixed < end} | {end})
        if value in stops:
            return value
        if value > self.scroll_x:  # going right: the column it would cut goes out whole
            return next((x for x in stops if x >= value), end)
        return max((x for x in stops if x <= value), default=0.0)

    def render_line(self, y: int) -> Strip:
        strip = super().render_line(y)
        width = strip.cell_length
        left = self._row_label_column_width + self._fixed_width()  # where scrolling starts
        shift = self._row_label_column_width - int(self.scroll_x)
        keep_from, keep_to = left, width  # blank what a column cut at either edge shows
        for a, b in self._column_spans()[self.fixed_columns :]:
            a, b = a + shift, b + shift
            if a < left < b:
                keep_from = b
            if a < width < b:
                keep_to = a
        if (keep_from, keep_to) == (left, width):
            return strip
        keep_to = max(keep_to, keep_from)
        blank = self.rich_style
        return Strip.join(
            [
                strip.crop(0, left),
                Strip.blank(keep_from - left, blank),
                strip.crop(keep_from, keep_to),
                Strip.blank(width - keep_to, blank),
            ]
        )

    # --- reading ------------------------------------------------------------------------------

    @property
    def column_key(self) -> str:
        """The key of the cursor's column ("trunk", "x", "status", ...)."""
        if not self.columns_shown:
            return "trunk"
        j = min(self.cursor_column, len(self.columns_shown) - 1)
        return self.columns_shown[j].key

    def cell_screen_region(self, row: int, column: int) -> Region:
        """Where a cell is on the screen (for the inline editor)."""
        try:
            region = self._get_cell_region(Coordinate(row, column))  # DataTable's own layout
        except Exception:  # a Textual without it: just below the grid's header
            region = Region(0, 1, 10, 1)
        # row labels stay put; the cells scroll sideways and down under the header
        x = region.x - int(self.scroll_x)
        y = region.y - int(self.scroll_y)
        origin = self.content_region
        x = min(max(origin.x + x, origin.x), origin.right - 1)
        y = min(max(origin.y + y, origin.y + 1), origin.bottom - 1)
        return Region(x, y, max(region.width, 6), 1)

    # --- keys ---------------------------------------------------------------------------------

    def action_select_cursor(self) -> None:
        self._request(None)

    def on_key(self, event: events.Key) -> None:
        char = event.character
        if self._pending is not None:
            # an edit is on its way to open: what is typed meanwhile belongs to it
            if event.key == "enter":
                self._pending.append("\n")
            elif char and char.isprintable():
                self._pending.append(char)
            else:
                return
            event.stop()
            event.prevent_default()
            return
        # typing a number on a cell starts editing it with that character, as in a spreadsheet
        if starts_number(char) and self.row_count:
            event.stop()
            event.prevent_default()
            self._request(char)

    def _request(self, initial: str | None) -> None:
        if self.row_count:
            self._pending = []
            self.post_message(self.EditRequested(self, self.cursor_row, self.column_key, initial))

    def take_pending(self) -> str:
        """What was typed between asking for an edit and its editor opening ("\n": Enter)."""
        text = "".join(self._pending or [])
        self._pending = None
        return text


class CellEditScreen(TypeAhead, ModalScreen[None]):
    """An input over one cell. Enter asks ``commit(text)``: None means done (the screen
    closes), a text is why the value was refused (shown, the editor stays). Esc cancels."""

    DEFAULT_CSS = """
    CellEditScreen {
        background: $background 0%;
    }
    CellEditScreen #cell-input {
        position: absolute;
        border: none;
        height: 1;
        padding: 0 0;
        background: $accent 40%;
    }
    CellEditScreen #cell-input:focus {
        border: none;
        background: $accent 60%;
    }
    CellEditScreen #cell-help {
        position: absolute;
        height: auto;
        background: $panel;
        padding: 0 1;
    }
    """

    def __init__(
        self,
        *,
        value: str,
        prompt: str,
        at: Region,
        help_at: Region,
        commit: Callable[[str], str | None],
        select_all: bool = True,
    ) -> None:
        super().__init__()
        self.value = value
        self.prompt = prompt
        self.at = at
        self.help_at = help_at
        self._commit = commit
        self.select_all = select_all
        self.refused: str | None = None

    def compose(self) -> ComposeResult:
        yield PromptInput(self.value, id="cell-input", select=self.select_all)
        yield Static(self._help_text(), id="cell-help")

    def _help_text(self) -> Text:
        text = Text()
        if self.refused:
            text.append("refused: ", "bold red")
            text.append(self.refused, "red")
            text.append("  ")
        text.append(self.prompt, "bold")
        text.append("  Enter sets it, Esc cancels", "dim")
        return text

    def on_mount(self) -> None:
        box = self.query_one("#cell-input", Input)
        width = max(self.at.width + 2, 12)
        x = min(self.at.x, max(0, self.size.width - width))
        box.styles.width = width
        box.styles.offset = (x, self.at.y)
        help_ = self.query_one("#cell-help", Static)
        help_.styles.width = self.help_at.width
        help_.styles.offset = (self.help_at.x, self.help_at.y)
        box.focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        event.stop()
        self.commit(event.value)

    def commit(self, text: str) -> str | None:
        """Set the cell to ``text``: closes the editor, or returns (and shows) why not."""
        why = self._commit(text)
        if why is None:
            self.dismiss(None)
            return None
        self.refused = why
        self.query_one("#cell-help", Static).update(self._help_text())
        return why
