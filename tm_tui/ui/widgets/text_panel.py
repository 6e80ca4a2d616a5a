"""``TextPanel``: a widget drawn from one Rich ``Text`` that sends only the rows that changed.

Over a slow link every row written costs: a jog changes one joint's value and bar, so the
joint panel's other five rows stay as they are on the terminal. ``update_content()`` builds the
text anew, compares it line by line with what is shown and refreshes only the rows that
differ; nothing at all when the text is the same (an unchanged panel is not re-rendered).
"""

from __future__ import annotations

from rich.text import Text
from textual.geometry import Region
from textual.widget import Widget

RowKey = tuple[str, tuple[tuple[int, int, str], ...], str]


def row_keys(text: Text) -> list[RowKey]:
    """What each line of ``text`` shows: its characters and where each style applies."""
    return [
        (line.plain, tuple((s.start, s.end, str(s.style)) for s in line.spans), str(line.style))
        for line in text.split("\n", allow_blank=True)
    ]


class TextPanel(Widget):
    """Draws ``content()``; call ``update_content()`` when what it shows may have changed."""

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self._text: Text | None = None
        self._rows: list[RowKey] | None = None
        self._text_width = -1

    def content(self) -> Text:
        """The whole panel as one text (a line per row); the subclass says what it shows."""
        raise NotImplementedError

    def render(self) -> Text:
        # Textual renders after a resize or a style change too: the text follows the width
        if self._text is None or self._text_width != self.size.width:
            self._remember(self.content())
        assert self._text is not None
        return self._text

    def update_content(self) -> None:
        """Rebuild the text and refresh the rows that changed (a new layout when the number of
        rows on screen changed)."""
        text = self.content()
        old_rows, old_shown = self._rows, self._shown_rows() if self._text is not None else None
        self._remember(text)
        new_rows = self._rows
        assert new_rows is not None
        if old_rows == new_rows:
            return
        shown = self._shown_rows()
        if old_rows is None or shown != old_shown:
            self.refresh(layout=True)
            return
        width = self.size.width
        if shown != len(new_rows) or len(old_rows) != len(new_rows) or not width:
            self.refresh()  # a line wraps: its rows on screen are not its lines
            return
        changed = [y for y, (a, b) in enumerate(zip(old_rows, new_rows, strict=True)) if a != b]
        self.refresh(*(Region(0, y, width, 1) for y in changed))

    def _remember(self, text: Text) -> None:
        self._text = text
        self._rows = row_keys(text)
        self._text_width = self.size.width

    def _shown_rows(self) -> int:
        """The rows the text takes on screen at this width (a long line wraps, unless the
        text says it never does)."""
        assert self._text is not None
        width = max(1, self.size.width)
        lines = self._text.split("\n", allow_blank=True)
        if self._text.no_wrap:
            return len(lines)
        return sum(max(1, -(-line.cell_len // width)) for line in lines)
