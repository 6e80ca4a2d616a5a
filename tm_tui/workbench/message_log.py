"""The last messages, word for word: every pane's status line can cut a long message short at
80 columns; this keeps each one whole for the message history (F6). Plain Python, no Textual."""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field

KEEP = 50  # enough to scroll back through a session's recent steps


@dataclass(frozen=True)
class LoggedMessage:
    text: str
    level: str = "info"  # info, warning, error
    where: str = ""  # the pane that said it ("" for the session's own)
    at: float = field(default_factory=time.time)

    def clock(self) -> str:
        return time.strftime("%H:%M:%S", time.localtime(self.at))


class MessageLog:
    """The newest ``KEEP`` messages; a message said again in a row is kept once."""

    def __init__(self, keep: int = KEEP) -> None:
        self._items: deque[LoggedMessage] = deque(maxlen=keep)

    def add(self, text: str, level: str = "info", where: str = "") -> None:
        if not text:
            return
        last = self._items[-1] if self._items else None
        if last is not None and (last.text, last.level, last.where) == (text, level, where):
            return
        self._items.append(LoggedMessage(text, level, where))

    def __iter__(self):
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)


def fit_message(text: str, width: int, rows: int) -> str:
    """``text`` as it fits in ``rows`` lines of ``width`` columns: whole when it fits, else
    its end, which says what to do ("... Press MODE+CLEAR on the pendant and download again."):
    messages here put the action last, so a short status line loses the start, never that."""
    import textwrap

    width, rows = max(8, width), max(1, rows)

    def lines(s: str) -> int:
        return len(textwrap.wrap(s, width)) or 1

    if lines(text) <= rows:
        return text
    words = text.split()
    for k in range(1, len(words)):
        tail = "… " + " ".join(words[k:])
        if lines(tail) <= rows:
            return tail
    return "… " + words[-1] if words else text
