"""The message history (F6): the last messages of every pane, each in full, newest last."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.widgets import Static

from tm_tui.ui.widgets.dialogs import Page
from tm_tui.workbench.message_log import MessageLog

LEVEL_STYLES = {"info": "", "warning": "yellow", "error": "bold red"}


def history_text(log: MessageLog) -> Text:
    """One paragraph per message: its time, where it was said, the whole text (wrapped)."""
    out = Text()
    for i, m in enumerate(log):
        if i:
            out.append("\n")
        out.append(m.clock(), "dim")
        if m.where:
            out.append(f" {m.where}", "dim")
        out.append("  ")
        out.append(m.text, LEVEL_STYLES.get(m.level, ""))
    if not len(log):
        out.append("no messages yet", "dim")
    return out


class MessageHistoryScreen(Page):
    """The last messages in full. F6, q or Esc closes it."""

    BINDINGS = [
        Binding("f6,q", "close", "close", id="messages.close"),
    ]

    DEFAULT_CSS = """
    MessageHistoryScreen > VerticalScroll { width: 96%; max-width: 120; }
    """

    def __init__(self, log: MessageLog) -> None:
        super().__init__()
        self.log_of_messages = log

    def compose(self) -> ComposeResult:
        scroll = VerticalScroll()
        scroll.border_title = "messages, newest last (F6 or q closes)"
        with scroll:
            yield Static(history_text(self.log_of_messages), id="message-history")

    def on_mount(self) -> None:
        self.query_one(VerticalScroll).scroll_end(animate=False)
