"""``TextPanel``: a widget drawn from one Rich ``Text`` that renders and sends only the rows
that changed.

Over a slow link every row written costs, and Textual renders a text widget whole whenever any
part of it is refreshed: a jog changes one joint's value and bar, so the joint panel's other
five rows should cost nothing. ``update_content()`` builds the text anew and compares it line by
line with what is shown; a line that is the same keeps its rendered rows, a changed line is
rendered alone (through Textual's own text rendering, so it looks exactly as before) and only
its rows are refreshed. When nothing changed nothing is refreshed at all.
"""

from __future__ import annotations

from rich.text import Text
from textual.geometry import Region
from textual.strip import Strip
from textual.visual import Visual, visualize
from textual.widget import Widget

LineKey = tuple[str, tuple[tuple[int, int, str], ...], str]


def line_keys(text: Text) -> list[LineKey]:
    """What each line of ``text`` shows: its characters and where each style applies."""
    return [_key(line) for line in text.split("\n", allow_blank=True)]


def _key(line: Text) -> LineKey:
    return (line.plain, tuple((s.start, s.end, str(s.style)) for s in line.spans), str(line.style))


class TextPanel(Widget):
    """Draws ``content()``; call ``update_content()`` when what it shows may have changed."""

    def __init__(self, *, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self._text: Text | None = None
        self._text_width = -1  # the width ``_text`` was built for (bars fill the width)
        self._rows: list[Strip] | None = None  # the rows on screen, for ``_rows_width``
        self._rows_width = -1
        self._rows_style: object = None  # the widget's style the rows were rendered in
        self._line_rows: dict[LineKey, list[Strip]] = {}  # rendered lines at ``_rows_width``

    def content(self) -> Text:
        """The whole panel as one text (a line per row); the subclass says what it shows."""
        raise NotImplementedError

    def render(self) -> Text:
        # Textual measures an auto height with this; the rows themselves come from render_line
        return self._current_text()

    def _current_text(self) -> Text:
        if self._text is None or self._text_width != self.size.width:
            self._text = self.content()
            self._text_width = self.size.width
        return self._text

    def _rows_stale(self) -> bool:
        """The rows were rendered at another width or in another style (a new theme, focus)."""
        return (
            self._rows is None
            or self._rows_width != self.size.width
            or self._rows_style != self.visual_style
        )

    def render_line(self, y: int) -> Strip:
        if self._rows_stale():
            self._rows = self._render_rows(self._current_text())
        if 0 <= y < len(self._rows):
            return self._rows[y]
        return Strip.blank(self.size.width, self.visual_style.rich_style)

    def update_content(self) -> None:
        """Rebuild the text and refresh the rows that changed (a new layout when the number of
        rows changed)."""
        if not self.is_on_screen:
            # a hidden pane's panel (an animation runs on another tab): nothing to render or
            # send; one refresh makes Textual forget the old rows, and the panel is drawn
            # whole when it shows again. Asking on every change would make Textual lay out the
            # whole screen again for each frame, as it does for a widget it cannot see
            if self._rows is not None:
                self._rows = self._text = None
                self.refresh(layout=True)
            return
        text = self.content()
        old = self._rows
        self._text, self._text_width = text, self.size.width
        if self._rows_stale():
            self._rows = None
            self.refresh(layout=True)
            return
        assert old is not None
        rows = self._render_rows(text)
        self._rows = rows
        height = self.styles.height
        if len(rows) != len(old) and (height is None or height.is_auto):
            self.refresh(layout=True)  # its height follows its rows: a new layout
            return
        # a panel of a set height: a row past the end of the shorter list changed too
        changed = [
            y
            for y in range(max(len(old), len(rows)))
            if y >= len(old) or y >= len(rows) or old[y] is not rows[y]
        ]
        width = self.size.width
        if changed:
            self.refresh(*(Region(0, y, width, 1) for y in changed))

    def _render_rows(self, text: Text) -> list[Strip]:
        """The rows of ``text`` at this width: each line's rows rendered once, reused while the
        line stays the same."""
        width, style = self.size.width, self.visual_style
        if width != self._rows_width or style != self._rows_style:
            self._line_rows.clear()
            self._rows_width, self._rows_style = width, style
        cache, kept = self._line_rows, {}
        rows: list[Strip] = []
        for line in text.split("\n", allow_blank=True):
            key = _key(line)
            strips = cache.get(key) or kept.get(key)
            if strips is None:
                visual: Visual = visualize(self, line, markup=False)
                strips = Visual.to_strips(self, visual, width, None, self.visual_style)
            kept[key] = strips
            rows += strips
        self._line_rows = kept  # only the lines shown now: the cache never grows
        return rows
