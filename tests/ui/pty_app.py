"""The real ``python -m tm_tui`` in a pseudo-terminal, and the screen it draws.

Keys are written to the terminal exactly as a terminal sends them (several in one write when a
test wants them to arrive together, as over a laggy SSH link); what the app writes back is
played onto a small character grid (cursor moves, text; colours ignored), so a test reads the
screen a user sees.
"""

from __future__ import annotations

import codecs
import fcntl
import os
import re
import select
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

from tm_tui.ui.app import FIRST_FRAME_ENV

ROOT = Path(__file__).resolve().parents[2]
# what an xterm sends for the function keys
F1, F2, F3, F4, F5 = b"\x1bOP", b"\x1bOQ", b"\x1bOR", b"\x1bOS", b"\x1b[15~"
ESC = b"\x1b"

# CSI (cursor moves, colours: groups 1 and 2), OSC (titles), or a two-character ESC sequence
_ESCAPE = re.compile(r"\x1b(?:\[([0-9;?<=>]*)[ -/]*([@-~])|\].*?(?:\x07|\x1b\\)|[^\[\]])", re.S)


class Screen:
    """Enough of a terminal to read Textual's output: absolute cursor moves and text."""

    def __init__(self, cols: int, rows: int) -> None:
        self.cols, self.rows = cols, rows
        self.cells = [[" "] * cols for _ in range(rows)]
        self.x = self.y = 0
        self._rest = ""
        self._decoder = codecs.getincrementaldecoder("utf-8")("replace")

    def feed(self, data: bytes) -> None:
        text = self._rest + self._decoder.decode(data)
        self._rest = ""
        # a sequence cut at the end of a read waits for the rest
        cut = text.rfind("\x1b")
        if cut != -1 and len(text) - cut < 64 and not _ESCAPE.match(text, cut):
            text, self._rest = text[:cut], text[cut:]
        i = 0
        while i < len(text):
            m = _ESCAPE.match(text, i) if text[i] == "\x1b" else None
            if m:
                if m.group(2):
                    self._csi(m.group(1), m.group(2))
                i = m.end()
                continue
            ch = text[i]
            if ch == "\r":
                self.x = 0
            elif ch == "\n":
                self.y = min(self.y + 1, self.rows - 1)
            elif ch >= " ":
                if 0 <= self.y < self.rows and 0 <= self.x < self.cols:
                    self.cells[self.y][self.x] = ch
                self.x += 1
            i += 1

    def _csi(self, params: str, final: str) -> None:
        nums = [int(p) if p.isdigit() else 0 for p in params.split(";")] if params else []
        if final in "Hf":
            row = nums[0] if nums and nums[0] else 1
            col = nums[1] if len(nums) > 1 and nums[1] else 1
            self.y, self.x = row - 1, col - 1
        elif final == "J" and (nums[:1] == [2]):
            self.cells = [[" "] * self.cols for _ in range(self.rows)]
        elif final == "K":
            for x in range(self.x, self.cols):
                self.cells[self.y][x] = " "
        elif final == "C":
            self.x += nums[0] if nums and nums[0] else 1
        elif final == "D":
            self.x -= nums[0] if nums and nums[0] else 1
        elif final == "G":
            self.x = (nums[0] if nums and nums[0] else 1) - 1

    def text(self) -> str:
        return "\n".join("".join(row) for row in self.cells)


CURSOR_QUERY, CURSOR_ANSWER = b"\x1b[6n", b"\x1b[1;1R"


class PtyApp:
    """``python -m tm_tui ARGS`` in a COLSxROWS pty, started and read like a real terminal."""

    def __init__(
        self,
        tmp_path: Path,
        *args: str,
        cols: int = 80,
        rows: int = 24,
        env=None,
        answers: bool = True,
    ):
        master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
        self.first_frame = tmp_path / "first-frame"
        self.first_frame.unlink(missing_ok=True)
        full_env = dict(os.environ, TERM="xterm-256color", LANG="C.UTF-8", PYTHONPATH=str(ROOT))
        full_env.pop("LC_ALL", None)
        full_env.update(env or {})
        full_env[FIRST_FRAME_ENV] = str(self.first_frame)
        full_env.setdefault("XDG_STATE_HOME", str(tmp_path / "state"))
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "tm_tui", *args],
            stdin=slave,
            stdout=slave,
            stderr=slave,
            env=full_env,
            cwd=tmp_path,
            start_new_session=True,
        )
        os.close(slave)
        self.fd = master
        self.screen = Screen(cols, rows)
        # like xterm, tmux and every terminal in a lab, it answers the app's cursor-position
        # question (the app asks after each frame, to know the frame has arrived)
        self.answers = answers
        self._tail = b""
        self.bytes_read = 0

    def read(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            r, _, _ = select.select([self.fd], [], [], left)
            if not r:
                return
            try:
                self.take(os.read(self.fd, 65536))
            except OSError:
                return

    def take(self, data: bytes) -> None:
        """What the terminal does with ``data`` read from the app: show it, answer questions."""
        self.bytes_read += len(data)
        self.screen.feed(data)
        seen = self._tail + data
        if self.answers:
            for _ in range(seen.count(CURSOR_QUERY) - self._tail.count(CURSOR_QUERY)):
                os.write(self.fd, CURSOR_ANSWER)
        self._tail = seen[-len(CURSOR_QUERY) + 1 :]

    def wait_for(self, cond, timeout: float = 20.0) -> bool:
        """Read until ``cond(screen text)`` holds (False if it never does in ``timeout``)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.read(0.05)
            if cond(self.screen.text()):
                return True
            if self.proc.poll() is not None:
                return False
        return False

    def started(self) -> bool:
        """The first frame is drawn (the app says so through its marker file)."""
        return self.wait_for(lambda _: self.first_frame.exists())

    def write(self, data: bytes) -> None:
        """All of ``data`` in one write: the app reads the keys together."""
        os.write(self.fd, data)

    def close(self) -> None:
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait(timeout=10)
        os.close(self.fd)
