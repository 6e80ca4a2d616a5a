"""What a headless app would write to its terminal, and what its screen looks like, cell by cell.

A headless run draws nothing, so ``Written`` renders each real compositor update the app
produces (the same ``render_segments`` a terminal driver writes) and keeps the text; ``chops``
says which cells of which rows it wrote. ``visible_cells`` is the screen as a user sees it: a
space's colour is its background only.
"""

from __future__ import annotations

import re

from rich.segment import Segment
from rich.style import Style

_MOVE = re.compile(r"\x1b\[(\d+);(\d+)H")
_SGR = re.compile(r"\x1b\[[0-9;]*m")


class Written:
    """Every update the app sends to the screen from now on, as terminal text."""

    def __init__(self, app) -> None:
        self.app = app
        self.chunks: list[str] = []
        display = app._display

        def record(screen, renderable) -> None:
            if renderable is not None and hasattr(renderable, "render_segments"):
                self.chunks.append(renderable.render_segments(app.console))
            display(screen, renderable)

        app._display = record

    @property
    def text(self) -> str:
        return "".join(self.chunks)

    def chops(self) -> list[tuple[int, int, int]]:
        """(row, first column, end column) of each run of cells written after a cursor move."""
        out = []
        for chunk in self.chunks:
            moves = list(_MOVE.finditer(chunk))
            for m, nxt in zip(moves, [*moves[1:], None], strict=True):
                body = chunk[m.end() : nxt.start() if nxt else len(chunk)]
                cells = len(_SGR.sub("", body).replace("\r", "").replace("\n", ""))
                if cells:
                    y, x = int(m.group(1)) - 1, int(m.group(2)) - 1
                    out.append((y, x, x + cells))
        return out

    def rows(self) -> set[int]:
        return {y for y, _, _ in self.chops()}


def _cell_style(text: str, style: Style | None) -> tuple:
    style = style or Style()
    if text == " ":  # a space shows its background only
        return (style.bgcolor, style.reverse)
    return (style.color, style.bgcolor, style.bold, style.dim, style.italic, style.reverse)


def visible_cells(app) -> list[list[tuple[str, tuple]]]:
    """Each row of the screen as (character, what its style shows) per cell."""
    rows = []
    for strip in app.screen._compositor.render_strips():
        cells = []
        for seg in Segment.filter_control(strip):
            cells += [(ch, _cell_style(ch, seg.style)) for ch in seg.text]
        rows.append(cells)
    return rows


def unchanged_chops(written: Written, before, after) -> list[tuple[int, int, int]]:
    """The runs written although none of their cells looks different afterwards."""
    return [(y, a, b) for y, a, b in written.chops() if before[y][a:b] == after[y][a:b]]


def rows_of(widget) -> range:
    """The screen rows a widget covers."""
    r = widget.region
    return range(r.y, r.bottom)


class HiddenDrawRequests:
    """Widgets that asked the screen to be drawn while it could not show them (each such ask
    makes Textual lay out the whole screen again): how many times each asked."""

    def __init__(self, app) -> None:
        self.asked: dict[object, int] = {}
        compositor = app.screen._compositor
        update = compositor.update_widgets

        def record(widgets) -> None:
            visible = compositor.visible_widgets.keys()
            for widget in widgets:
                if widget not in visible:
                    self.asked[widget] = self.asked.get(widget, 0) + 1
            update(widgets)

        compositor.update_widgets = record
