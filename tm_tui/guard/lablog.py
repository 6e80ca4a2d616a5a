"""The lab log: one line per client line, for an instructor to see who did what.

Tab-separated, one record a line, flushed as it is written (a guard killed mid-session loses
nothing already said), in files that rotate at ``max_bytes`` keeping ``keep`` old ones::

    2026-05-01 14:02:11.207  alice (local link)  '@STEP 240, 1, 2, 3, 4, 5, 6,\\r'
        @STEP 240,1,2,3,4,5,6  sent  1

fields: the time in ms, the client (the user for the local link, the address for TCP), the line
as it came (Python bytes notation: CR and any binary byte visible), what went to the arm (``-``:
nothing), the verdict (``sent``, ``refused: why``, ``answered by the guard``, ...) and the reply
the client got.
"""

from __future__ import annotations

import logging
import logging.handlers
import sys
import threading
import time
from pathlib import Path


def _stamp(t: float) -> str:
    return time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(t)) + f".{int(t * 1000) % 1000:03d}"


def _clean(text: str) -> str:
    return text.replace("\t", " ").replace("\r", "\\r").replace("\n", "\\n")


class LabLog:
    """Writes the records; ``echo`` also prints each to stderr (a guard run in a terminal)."""

    def __init__(
        self, path: str | Path | None, *, max_bytes: int = 1_000_000, keep: int = 10, echo=False
    ):
        self.path = None if path is None else Path(path)
        self.echo = echo
        self._lock = threading.Lock()
        self._handler: logging.Handler | None = None
        if self.path is not None:
            # RotatingFileHandler flushes after every record (StreamHandler.emit)
            self._handler = logging.handlers.RotatingFileHandler(
                self.path, maxBytes=max_bytes, backupCount=keep, encoding="utf-8", delay=True
            )
            self._handler.setFormatter(logging.Formatter("%(message)s"))

    def line(self, client: str, received: bytes, sent: str | None, verdict: str, reply: bytes):
        """One client line and what became of it."""
        fields = [
            _stamp(time.time()),
            client,
            repr(bytes(received)),
            sent or "-",
            verdict,
            repr(bytes(reply)) if reply else "-",
        ]
        self._write("\t".join(_clean(f) for f in fields))

    def event(self, client: str, what: str) -> None:
        """Not a line: a client connected, was refused at connect, left; the guard started."""
        self._write(
            "\t".join(_clean(f) for f in (_stamp(time.time()), client, "-", "-", what, "-"))
        )

    def _write(self, text: str) -> None:
        with self._lock:
            if self._handler is not None:
                record = logging.LogRecord("tm_tui.guard", logging.INFO, "", 0, text, None, None)
                self._handler.handle(record)
            if self.echo:
                print(text, file=sys.stderr, flush=True)

    def close(self) -> None:
        with self._lock:
            if self._handler is not None:
                self._handler.close()
                self._handler = None
