"""The serial console's log: every line sent and received, when, and what it means. Plain Python.

``ConsoleLog`` is a bounded ring of ``ConsoleEntry`` (a line sent, a line received, or a note of
the console's own: an error, a refused move, an override). It reassembles received chunks into
CR-terminated lines, has each line decoded (``protocol.decode``), renders an entry in the raw,
decoded or hex view, searches, and appends every new entry to a log file while one is open
(``LogFile``: one line per entry, flushed at once, so a crash loses nothing written).

``Inbox`` is the hand-off from the link's thread (where listeners run) to the UI thread: the
listener pushes and wakes the UI only for the first item since the UI last took them, so a
burst of bytes costs one wake-up (the pane then drains at most every ~50 ms).
"""

from __future__ import annotations

import os
import threading
import time
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tm_tui.protocol.decode import Decoder

TX, RX, NOTE = "tx", "rx", "note"
DECODED, RAW, HEX = "decoded", "raw", "hex"
MODES = (DECODED, RAW, HEX)
INFO, WARNING, ERROR, OVERRIDE = "info", "warning", "error", "override"
DEFAULT_CAPACITY = 20_000  # lines kept for scrolling back (the issue asks for 10,000 at least)
BODY_COLUMN = 24  # decoded view: the meaning starts after this many characters of the line
ARROWS = {TX: "→", RX: "←", NOTE: "·"}
ASCII_ARROWS = {TX: "->", RX: "<-", NOTE: "--"}
FILE_KINDS = {TX: "TX", RX: "RX"}


@dataclass(slots=True)
class ConsoleEntry:
    """One line of the console. ``data`` is the raw bytes (CR included) of a line sent or
    received, or the text of a note; ``complete`` is False for received bytes that never got
    their CR (a garbled or cut-off reply)."""

    seq: int
    ts: float
    kind: str
    data: bytes
    meaning: str = ""
    level: str = INFO
    complete: bool = True

    @property
    def note_text(self) -> str:
        return self.data.decode("utf-8", "replace")


# --- rendering helpers -------------------------------------------------------------------------


def clock(ts: float) -> str:
    """Local time of day with milliseconds: ``12:03:04.123``."""
    ms = int(round((ts % 1) * 1000))
    if ms == 1000:
        ts, ms = ts + 1, 0  # rounding up into the next second
    return time.strftime("%H:%M:%S", time.localtime(ts)) + f".{ms:03d}"


def stamp(ts: float) -> str:
    """Local date and time with milliseconds, for the log file: ``2025-05-01 12:03:04.123``."""
    return time.strftime("%Y-%m-%d ", time.localtime(ts)) + clock(ts)


_ESCAPES = {13: "\\r", 10: "\\n", 9: "\\t", 92: "\\\\"}


def printable(data: bytes, *, show_cr: bool = True) -> str:
    """Bytes as text a person can read: ASCII as it is, CR and LF as \\r and \\n, anything
    else as \\xNN. Without ``show_cr`` the one CR that ends a line is left out."""
    if not show_cr and data.endswith(b"\r"):
        data = data[:-1]
    out = []
    for b in data:
        if b in _ESCAPES:
            out.append(_ESCAPES[b])
        elif 32 <= b < 127:
            out.append(chr(b))
        else:
            out.append(f"\\x{b:02x}")
    return "".join(out)


def hexdump(data: bytes) -> str:
    """Bytes as hex pairs: ``40 52 45 41 44 0D``."""
    return " ".join(f"{b:02X}" for b in data)


# --- the thread hand-off -----------------------------------------------------------------------


class Inbox:
    """Items pushed from any thread, taken in order on one (the UI). ``push`` returns True when
    the consumer should be woken: the first item since the last ``take``."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._items: list[Any] = []
        self._woken = False

    def push(self, item: Any) -> bool:
        with self._lock:
            self._items.append(item)
            if self._woken:
                return False
            self._woken = True
            return True

    def take(self) -> list[Any]:
        with self._lock:
            items, self._items = self._items, []
            self._woken = False
            return items

    def __len__(self) -> int:
        with self._lock:
            return len(self._items)


# --- the log file ------------------------------------------------------------------------------


class LogFile:
    """Appends console entries to a text file, one line each, flushed as it is written.

    Each line is tab-separated: date and time (ms), ``TX`` / ``RX`` (or a note's level in upper
    case), the bytes as printable text (``\\r`` for the CR), and the meaning. A file that cannot
    be opened raises ``OSError`` at once, with the path in its message.
    """

    def __init__(self, path: str | os.PathLike, header: str = ""):
        self.path = Path(path).expanduser().absolute()
        self.lines = 0
        self._f = open(self.path, "a", encoding="utf-8", newline="\n")  # noqa: SIM115
        started = stamp(time.time())
        self._put(f"# tm-tui serial log, opened {started}" + (f": {header}" if header else ""))

    def _put(self, line: str) -> None:
        self._f.write(line + "\n")
        self._f.flush()  # every line on disk now: the log is most wanted after a crash

    def write(self, entry: ConsoleEntry) -> None:
        if entry.kind == NOTE:
            fields = (stamp(entry.ts), entry.level.upper(), entry.note_text.replace("\t", " "))
        else:
            kind = FILE_KINDS[entry.kind]
            body = printable(entry.data) + ("" if entry.complete else " (no CR)")
            fields = (stamp(entry.ts), kind, body, entry.meaning)
        self._put("\t".join(fields))
        self.lines += 1

    def close(self, footer: str = "") -> None:
        if self._f.closed:
            return
        try:
            self._put(f"# closed {stamp(time.time())}" + (f": {footer}" if footer else ""))
        finally:
            self._f.close()

    @property
    def closed(self) -> bool:
        return self._f.closed


# --- the log -----------------------------------------------------------------------------------


class ConsoleLog:
    """The console's lines, oldest first, at most ``capacity`` of them (older ones drop off).

    ``log[i]`` is the i-th entry kept; ``entry.seq`` counts from the first ever (so a position
    survives older entries dropping off: ``index_of(seq)``).
    """

    def __init__(self, decoder: Decoder | None = None, capacity: int = DEFAULT_CAPACITY):
        if capacity < 1:
            raise ValueError("capacity must be at least 1")
        self.decoder = decoder
        self.capacity = capacity
        self._entries: deque[ConsoleEntry] = deque(maxlen=capacity)
        self._seq = 0
        self._rx = b""  # received bytes after the last CR
        self._rx_ts = 0.0
        self._widest = dict.fromkeys(MODES, 0)
        self.file: LogFile | None = None
        self.file_error: str = ""  # why the log file stopped, if it failed

    # --- reading -------------------------------------------------------------------------------

    def __len__(self) -> int:
        return len(self._entries)

    def __getitem__(self, i: int) -> ConsoleEntry:
        return self._entries[i]

    def __iter__(self) -> Iterator[ConsoleEntry]:
        return iter(self._entries)

    @property
    def first_seq(self) -> int:
        """The seq of the oldest entry kept (== ``total`` when empty)."""
        return self._entries[0].seq if self._entries else self._seq

    @property
    def total(self) -> int:
        """Entries ever added (kept or dropped)."""
        return self._seq

    @property
    def dropped(self) -> int:
        return self._seq - len(self._entries)

    def index_of(self, seq: int) -> int | None:
        i = seq - self.first_seq
        return i if 0 <= i < len(self._entries) else None

    # --- adding --------------------------------------------------------------------------------

    def feed(self, kind: str, data: bytes, ts: float) -> int:
        """Bytes the link sent (``tx``, whole lines) or received (``rx``, any chunk). Returns
        how many entries were added."""
        before = self._seq
        data = bytes(data)
        if kind == TX:
            self._flush_rx()
            for line in _lines(data):
                meaning = self.decoder.sent(line) if self.decoder else None
                self._add(TX, ts, line, meaning)
        elif kind == RX:
            *lines, self._rx = (self._rx + data).split(b"\r")
            for line in lines:  # a line is stamped when its CR arrives
                meaning = self.decoder.received(line) if self.decoder else None
                self._add(RX, ts, line + b"\r", meaning)
            self._rx_ts = ts
        else:
            raise ValueError(f"kind must be {TX!r} or {RX!r}, got {kind!r}")
        return self._seq - before

    def note(self, text: str, level: str = INFO, ts: float | None = None) -> ConsoleEntry:
        """A line of the console's own (not on the wire): what went wrong, an override."""
        self._flush_rx()
        return self._add(NOTE, time.time() if ts is None else ts, text.encode("utf-8"), None, level)

    def expire(self) -> None:
        """The command in flight timed out: what still arrives is described as late."""
        self._flush_rx()
        if self.decoder is not None:
            self.decoder.expire()

    def flush_partial(self) -> None:
        """Show received bytes that have no CR yet as an incomplete line."""
        self._flush_rx()

    def _flush_rx(self) -> None:
        if not self._rx:
            return
        data, self._rx = self._rx, b""
        meaning = self.decoder.received(data) if self.decoder else None
        self._add(RX, self._rx_ts, data, meaning)  # no CR: marked incomplete

    def _add(self, kind: str, ts: float, data: bytes, meaning, level: str | None = None):
        entry = ConsoleEntry(
            self._seq,
            ts,
            kind,
            data,
            meaning.text if meaning is not None else "",
            level or (meaning.level if meaning is not None else INFO),
            complete=kind != RX or data.endswith(b"\r"),
        )
        self._seq += 1
        self._entries.append(entry)
        for mode in MODES:
            n = len(self.text(entry, mode))
            if n > self._widest[mode]:
                self._widest[mode] = n
        if self.file is not None:
            try:
                self.file.write(entry)
            except OSError as exc:
                self._file_failed(exc)
        return entry

    # --- rendering -----------------------------------------------------------------------------

    def columns(self, entry: ConsoleEntry, mode: str, *, ascii: bool = False) -> tuple[str, ...]:
        """(time, arrow, line, meaning) as the view shows them in ``mode``."""
        arrow = (ASCII_ARROWS if ascii else ARROWS)[entry.kind]
        if entry.kind == NOTE:
            text = entry.note_text
            return clock(entry.ts), arrow, text if not ascii else to_ascii(text), ""
        cut = "" if entry.complete else " (no CR)"
        if mode == HEX:
            return clock(entry.ts), arrow, hexdump(entry.data) + cut, ""
        if mode == RAW:
            return clock(entry.ts), arrow, printable(entry.data) + cut, ""
        body = printable(entry.data, show_cr=False) + cut
        meaning = entry.meaning if not ascii else to_ascii(entry.meaning)
        return clock(entry.ts), arrow, body, meaning

    def text(self, entry: ConsoleEntry, mode: str = DECODED, *, ascii: bool = False) -> str:
        """One entry as one line of plain text, exactly as the view shows it."""
        t, arrow, body, meaning = self.columns(entry, mode, ascii=ascii)
        line = f"{t} {arrow} {body}"
        if meaning:
            line = f"{line:<{14 + len(arrow) + BODY_COLUMN}}  {meaning}"
        return line

    def widest(self, mode: str) -> int:
        """The longest line seen in ``mode`` (characters), for horizontal scrolling."""
        return self._widest[mode]

    # --- searching -----------------------------------------------------------------------------

    def search(
        self,
        query: str,
        mode: str = DECODED,
        start: int | None = None,
        *,
        backwards: bool = True,
        ascii: bool = False,
    ) -> int | None:
        """The index of the next entry (before ``start`` when searching backwards, after it
        otherwise; from the newest or oldest end when ``start`` is None) whose text in ``mode``
        contains ``query``, ignoring case; wraps around once. None when nothing matches."""
        n = len(self._entries)
        if not query or not n:
            return None
        needle = query.casefold()
        if start is None:
            start = n if backwards else -1
        step = -1 if backwards else 1
        entries = self._entries
        for k in range(1, n + 1):
            i = (start + step * k) % n
            if needle in self.text(entries[i], mode, ascii=ascii).casefold():
                return i
        return None

    # --- the log file --------------------------------------------------------------------------

    def start_file(self, path: str | os.PathLike, header: str = "") -> LogFile:
        """Append every entry from now on to ``path`` (raises OSError if it cannot be opened)."""
        self.stop_file()
        self.file = LogFile(path, header)
        self.file_error = ""
        return self.file

    def stop_file(self, footer: str = "") -> LogFile | None:
        f, self.file = self.file, None
        if f is not None:
            try:
                f.close(footer)
            except OSError as exc:
                self.file_error = f"could not finish the log file {f.path}: {exc}"
        return f

    def _file_failed(self, exc: OSError) -> None:
        f, self.file = self.file, None
        assert f is not None
        try:
            f.close()
        except OSError:
            pass
        self.file_error = f"stopped logging to {f.path}: {exc.strerror or exc}"
        self.note(self.file_error, ERROR)


def _lines(data: bytes) -> list[bytes]:
    """Whole lines with their CR (a write is normally exactly one)."""
    parts = data.split(b"\r")
    out = [p + b"\r" for p in parts[:-1]]
    if parts[-1]:
        out.append(parts[-1])
    return out


def to_ascii(text: str) -> str:
    """Text for a plain ASCII terminal (--ascii): degrees spelt out, anything else as ?."""
    return text.replace("°", " deg").encode("ascii", "replace").decode("ascii")
