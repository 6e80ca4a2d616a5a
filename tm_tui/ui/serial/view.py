"""A virtualised view of the serial console's log: only the rows on screen are ever rendered, so
scrolling back through 20,000 lines costs what scrolling through 20 does.

One row per entry (time, arrow, the line, its meaning); wider lines scroll sideways. A cursor row
(up/down when the view has focus, or the current search match) picks the line the pane shows in
full below the log. New lines scroll into view while the view follows the end; scrolled back, it
stays on the lines shown even as the oldest drop off the ring.
"""

from __future__ import annotations

from rich.style import Style
from rich.text import Text
from textual.binding import Binding
from textual.cache import LRUCache
from textual.geometry import Size
from textual.message import Message
from textual.scroll_view import ScrollView
from textual.strip import Strip

from tm_tui.ui.serial.log import DECODED, NOTE, RX, TX, ConsoleEntry, ConsoleLog

_LEVEL_CLASS = {
    "warning": "console-view--warning",
    "error": "console-view--error",
    "override": "console-view--override",
}


class ConsoleView(ScrollView, can_focus=True):
    """The console's lines, newest at the bottom."""

    COMPONENT_CLASSES = {
        "console-view--time",
        "console-view--tx",
        "console-view--rx",
        "console-view--note",
        "console-view--meaning",
        "console-view--warning",
        "console-view--error",
        "console-view--override",
        "console-view--cursor",
        "console-view--match",
    }

    DEFAULT_CSS = """
    ConsoleView {
        background: $surface;
        color: $foreground;
        overflow-x: auto;
        overflow-y: scroll;
        scrollbar-size-vertical: 1;
        scrollbar-size-horizontal: 1;
    }
    ConsoleView > .console-view--time { color: $text-muted; }
    ConsoleView > .console-view--tx { color: $accent; text-style: bold; }
    ConsoleView > .console-view--rx { color: $success; }
    ConsoleView > .console-view--note { color: $text-muted; }
    ConsoleView > .console-view--meaning { color: $foreground 80%; text-style: italic; }
    ConsoleView > .console-view--warning { color: $warning; }
    ConsoleView > .console-view--error { color: $error; text-style: bold; }
    ConsoleView > .console-view--override { color: $error; text-style: bold reverse; }
    ConsoleView > .console-view--cursor { background: $primary 40%; }
    ConsoleView:focus > .console-view--cursor { background: $primary 70%; }
    ConsoleView > .console-view--match { background: $warning 50%; }
    """

    BINDINGS = [
        Binding("up", "cursor(-1)", "older line", show=False),
        Binding("down", "cursor(1)", "newer line", show=False),
        Binding("home", "cursor_home", "oldest line", show=False),
        Binding("end", "cursor_end", "newest line, follow", show=False),
    ]

    class CursorMoved(Message):
        """The cursor row changed (``seq`` None: no cursor)."""

        def __init__(self, seq: int | None) -> None:
            super().__init__()
            self.seq = seq

    def __init__(self, log: ConsoleLog, *, ascii: bool = False, id: str | None = None):
        super().__init__(id=id)
        self.console = log
        self.ascii = ascii
        self.mode = DECODED
        self.search_text = ""
        self.cursor: int | None = None  # seq of the cursor row
        self.follow = True  # keep the newest line in view
        self._first_seq = log.first_seq
        self._cache: LRUCache[tuple, Strip] = LRUCache(1024)

    # --- the log changed ---------------------------------------------------------------------

    def update_lines(self) -> None:
        """New entries were added to the log: size, scroll position and rows follow."""
        log = self.console
        shift = log.first_seq - self._first_seq  # entries that dropped off the front
        self._first_seq = log.first_seq
        at_end = self.follow or self.is_vertical_scroll_end
        self.virtual_size = Size(log.widest(self.mode) + 1, len(log))
        if at_end:  # after the layout: a new horizontal scrollbar takes a row
            self.scroll_end(animate=False, x_axis=False)
        elif shift:
            self.scroll_to(y=max(0, self.scroll_y - shift), animate=False, immediate=True)
        if self.cursor is not None and log.index_of(self.cursor) is None:
            self.set_cursor(None)
        self.refresh()

    def set_mode(self, mode: str) -> None:
        self.mode = mode
        self.virtual_size = Size(self.console.widest(mode) + 1, len(self.console))
        self.refresh()

    def set_search(self, text: str) -> None:
        self.search_text = text
        self.refresh()

    # --- cursor and following ----------------------------------------------------------------

    def set_cursor(self, seq: int | None, *, scroll: bool = True) -> None:
        self.cursor = seq
        if seq is not None and scroll:
            i = self.console.index_of(seq)
            if i is not None:
                height = self.scrollable_content_region.height or 1
                if not self.scroll_y <= i < self.scroll_y + height:
                    self.scroll_to(y=max(0, i - height // 2), animate=False, immediate=True)
                self.follow = i == len(self.console) - 1
        self.post_message(self.CursorMoved(seq))
        self.refresh()

    def follow_end(self) -> None:
        """Back to the newest line, following new ones (no cursor)."""
        self.follow = True
        self.cursor = None
        self.scroll_end(animate=False, x_axis=False)
        self.post_message(self.CursorMoved(None))
        self.refresh()

    def action_cursor(self, delta: int) -> None:
        log = self.console
        if not len(log):
            return
        last = len(log) - 1
        i = log.index_of(self.cursor) if self.cursor is not None else None
        i = last if i is None else min(max(i + delta, 0), last)
        self.set_cursor(log[i].seq)

    def action_cursor_home(self) -> None:
        if len(self.console):
            self.follow = False
            self.set_cursor(self.console[0].seq)

    def action_cursor_end(self) -> None:
        self.follow_end()

    def on_focus(self) -> None:
        if self.cursor is None and len(self.console):
            self.set_cursor(self.console[len(self.console) - 1].seq)

    def watch_scroll_y(self, old_value: float, new_value: float) -> None:
        super().watch_scroll_y(old_value, new_value)
        if new_value < old_value:
            self.follow = False  # scrolled back: stay on these lines
        elif self.is_vertical_scroll_end:
            self.follow = True

    # --- rendering ---------------------------------------------------------------------------

    def notify_style_update(self) -> None:
        super().notify_style_update()
        self.forget_drawn_rows()

    def forget_drawn_rows(self) -> None:
        """Draw every row afresh next time (the styles changed; or a benchmark of a page jump)."""
        self._cache.clear()

    def render_line(self, y: int) -> Strip:
        scroll_x, scroll_y = self.scroll_offset
        i = scroll_y + y
        width = self.scrollable_content_region.width
        base = self.rich_style
        if i >= len(self.console):
            return Strip.blank(width, base)
        entry = self.console[i]
        strip = self._strip(entry, base)
        if entry.seq == self.cursor:  # the cursor bar runs to the right edge
            base = base + self.get_component_rich_style("console-view--cursor")
        return strip.crop_extend(scroll_x, scroll_x + width, base)

    def _strip(self, entry: ConsoleEntry, base: Style) -> Strip:
        is_cursor = entry.seq == self.cursor
        key = (entry.seq, self.mode, self.ascii, is_cursor, self.search_text, entry.complete)
        strip = self._cache.get(key)
        if strip is None:
            text = self.line_text(entry, cursor=is_cursor, base=base)
            strip = Strip(text.render(self.app.console), text.cell_len)
            self._cache[key] = strip
        return strip

    def line_text(
        self, entry: ConsoleEntry, *, cursor: bool = False, base: Style | None = None
    ) -> Text:
        """One entry as styled text (the same characters ``ConsoleLog.text`` gives)."""
        log = self.console
        plain = log.text(entry, self.mode, ascii=self.ascii)
        t, arrow, body, meaning = log.columns(entry, self.mode, ascii=self.ascii)
        style = self.get_component_rich_style
        text = Text(plain, style=base or "", no_wrap=True, end="")
        text.stylize(style("console-view--time"), 0, len(t))
        a0 = len(t) + 1
        b0 = a0 + len(arrow) + 1
        if entry.kind == NOTE:
            kind_style = style(_LEVEL_CLASS.get(entry.level, "console-view--note"))
            text.stylize(kind_style, a0, b0 + len(body))
        else:
            kind_style = style("console-view--tx" if entry.kind == TX else "console-view--rx")
            text.stylize(kind_style, a0, a0 + len(arrow))
            if entry.kind == RX and not entry.complete:
                text.stylize(style("console-view--warning"), b0, b0 + len(body))
            elif entry.kind == TX:
                text.stylize(kind_style, b0, b0 + len(body))
            if meaning:
                m0 = len(plain) - len(meaning)
                mstyle = style(_LEVEL_CLASS.get(entry.level, "console-view--meaning"))
                text.stylize(mstyle, m0, len(plain))
        if self.search_text:
            needle = self.search_text.casefold()
            folded = plain.casefold()
            start = folded.find(needle)
            while start >= 0 and needle:
                text.stylize(style("console-view--match"), start, start + len(needle))
                start = folded.find(needle, start + len(needle))
        if cursor:
            text.stylize(style("console-view--cursor"))
        return text


__all__ = ["ConsoleView", "RX", "TX"]
