"""The pseudo-terminal driver the ``ui`` and ``terminal`` suites share: a real program in a real
pty, read the way a terminal reads it (optionally at a slow link's rate), its frames timed.

A :class:`PtyProcess` plays the terminal: it answers the cursor-position question (``CSI 6
n``) as every terminal does, and Textual's question whether the terminal
supports synchronized output (``CSI ? 2026 $ p``) with yes, as kitty, WezTerm, foot, iTerm2,
Windows Terminal and tmux 3.4+ do. Textual then brackets every screen update in
``CSI ? 2026 h`` ... ``CSI ? 2026 l``, so the end of a frame is a byte in the stream rather than
a guess. The output for a key is complete when a frame has ended after the key, no frame is
half-written, and nothing more comes for a quiet gap; the time taken is that of the last
frame's end, so the gap itself is never counted.

POSIX only (``pty``, ``termios``, ``fcntl`` and ``/proc``): those modules are imported where
they are used, so ``tm-tui bench`` still loads on Windows and says why the figures are skipped.
"""

from __future__ import annotations

import os
import re
import select
import signal
import subprocess
import tempfile
import time
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import NamedTuple

# the app's own start-up marker (tm_tui.ui.app.FIRST_FRAME_ENV; a test checks they agree): it
# is a plain name here so that timing another checkout's app never imports this one's UI
FIRST_FRAME_ENV = "TM_TUI_FIRST_FRAME_FILE"
CURSOR_QUERY = b"\x1b[6n"  # tm-tui asks after each frame, to know it has arrived
CURSOR_ANSWER = b"\x1b[1;1R"
SYNC_QUERY = b"\x1b[?2026$p"
SYNC_SUPPORTED = b"\x1b[?2026;2$y"  # "reset, can be set": the terminal supports it
FRAME_START = b"\x1b[?2026h"
FRAME_END = b"\x1b[?2026l"
READ_SIZE = 65536
LAST_OUTPUT = 4096  # bytes kept of what the program wrote last: its traceback, if it fails
# a CSI or OSC sequence, or another two-character escape: removed to show the text of a failure
_ESCAPES = re.compile(rb"\x1b(?:\[[0-?]*[ -/]*[@-~]|\][^\x07\x1b]*(?:\x07|\x1b\\)?|.)", re.S)


class AppFailed(RuntimeError):
    """The program under test exited or drew nothing: the message says which, and ends with
    the last lines it wrote (a traceback, say)."""


def pty_missing() -> str:
    """Why the pseudo-terminal figures cannot be measured here ("" when they can)."""
    if os.name != "posix":
        return "needs a POSIX pseudo-terminal (not on Windows)"
    if not Path("/proc/self/stat").is_file():
        return "needs /proc for memory and CPU (Linux)"
    return ""


class Link:
    """A slow link between the app and the terminal: at most ``kbps`` kbit/s are read, in
    windows of ``window_s``; what the app writes beyond that waits in the pty (then in the
    app), as it waits in the SSH connection. ``windows`` is the bytes read in each window."""

    def __init__(self, kbps: float, window_s: float = 0.01) -> None:
        self.window_s = window_s
        self.budget = max(1, int(kbps * 1000 / 8 * window_s))  # bytes per window
        self.windows: list[int] = []
        self._window_end = 0.0

    def allowance(self, now: float) -> int:
        """Bytes that may still be read in the window ``now`` falls in."""
        if now >= self._window_end:
            self.windows.append(0)
            self._window_end = now + self.window_s
        return self.budget - self.windows[-1]

    def took(self, n: int) -> None:
        self.windows[-1] += n

    def wait(self, now: float) -> float:
        """Seconds until the next window opens."""
        return max(0.0, self._window_end - now)


class KeyOutput(NamedTuple):
    """What a key made the app write: ``seconds`` from the key to the end of its last frame
    (NaN: nothing drawn), ``bytes``, ``frames``, and ``first_frame_s`` to the end of its first."""

    seconds: float
    bytes: int
    frames: int
    first_frame_s: float


class PtyProcess:
    """``argv`` started in a ``cols`` x ``rows`` pty with ``env`` added, timed like a user sees
    it: when the process started, when its first frame was drawn (the marker file the app
    writes, see FIRST_FRAME_ENV), every byte it wrote and when each frame ended; with
    ``record``, what it wrote is kept in ``output`` (for a test to read the screen)."""

    def __init__(
        self,
        argv: Sequence[str],
        *,
        cols: int = 80,
        rows: int = 24,
        env: dict[str, str | None] | None = None,
        link: Link | None = None,
        record: bool = False,
    ) -> None:
        import fcntl
        import struct
        import termios

        self._tmp = tempfile.TemporaryDirectory(prefix="tm-tui-bench-")
        tmp = Path(self._tmp.name)
        self.marker = tmp / "first-frame"
        full = dict(os.environ, TERM="xterm-256color", LANG="C.UTF-8")
        for name in ("LC_ALL", "COLORTERM", "NO_COLOR", FIRST_FRAME_ENV):
            full.pop(name, None)
        full["XDG_STATE_HOME"] = str(tmp / "state")  # no one's unsaved work, no recover offer
        for name, value in (env or {}).items():  # None: not set at all
            if value is None:
                full.pop(name, None)
            else:
                full[name] = value
        full[FIRST_FRAME_ENV] = str(self.marker)
        master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
        self.cols, self.rows = cols, rows
        self.link = link
        self.bytes = 0  # everything read so far
        self.frames = 0  # frame ends seen
        self.last_frame_end = float("nan")  # when the last one was read (monotonic)
        self.last_read = float("nan")
        self.in_frame = False  # a frame has started and not ended yet
        self._tail = b""  # the end of the last read: a marker may be cut between two reads
        self.output: bytearray | None = bytearray() if record else None
        self._last = bytearray()
        self.started = time.monotonic()
        self.proc = subprocess.Popen(
            list(argv),
            stdin=slave,
            stdout=slave,
            stderr=slave,
            env=full,
            cwd=tmp,
            start_new_session=True,
        )
        os.close(slave)
        self.fd = master

    # -- reading, as a terminal does -------------------------------------------------------

    def pump(self) -> int:
        """Read what is waiting (at most what the link allows now); the bytes read, or -1 when
        the program has closed the terminal."""
        limit = READ_SIZE
        now = time.monotonic()
        if self.link is not None:
            limit = self.link.allowance(now)
            if limit <= 0:
                return 0
        try:
            data = os.read(self.fd, limit)
        except OSError:  # EIO: the program has gone
            return -1
        if not data:
            return -1
        now = time.monotonic()
        if self.link is not None:
            self.link.took(len(data))
        self.bytes += len(data)
        self.last_read = now
        if self.output is not None:
            self.output += data
        self._last = (self._last + data)[-LAST_OUTPUT:]
        seen = self._tail + data
        if SYNC_QUERY in seen and SYNC_QUERY not in self._tail:
            os.write(self.fd, SYNC_SUPPORTED)
        # answered when read, as a terminal at the far end of the link answers
        for _ in range(seen.count(CURSOR_QUERY) - self._tail.count(CURSOR_QUERY)):
            os.write(self.fd, CURSOR_ANSWER)
        ends = seen.count(FRAME_END) - self._tail.count(FRAME_END)
        if ends > 0:
            self.frames += ends
            self.last_frame_end = now
        start, end = seen.rfind(FRAME_START), seen.rfind(FRAME_END)
        if start != -1 or end != -1:
            self.in_frame = start > end
        self._tail = seen[-16:]
        return len(data)

    def read_for(self, seconds: float) -> None:
        """Read (and drop) what the program writes for ``seconds``."""
        read_all([self], seconds)

    def settle(self, gap: float, timeout: float = 10.0) -> bool:
        """Read until nothing has come for ``gap`` s and no frame is half-written (False if
        that does not happen within ``timeout``)."""
        end = time.monotonic() + timeout
        quiet_since = time.monotonic()
        while (now := time.monotonic()) < end:
            if now - quiet_since >= gap and not self.in_frame:
                return True
            got = read_all([self], min(gap, end - now), stop_on_data=True)
            if got:
                quiet_since = time.monotonic()
            if self.proc.poll() is not None:
                return False
        return False

    def wait_first_frame(self, timeout: float = 60.0) -> float:
        """Seconds from the start to the first frame (the app writes the moment into its
        marker file, on the same monotonic clock)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            read_all([self], 0.01)
            t = self.first_frame()
            if t is not None:
                return t
            if self.proc.poll() is not None:
                read_all([self], 0.2)  # what it wrote last
                raise AppFailed(
                    f"{self.name} exited with code {self.proc.returncode} before its first"
                    f" frame{self.last_lines()}"
                )
        raise AppFailed(f"{self.name} drew no first frame within {timeout:.0f} s")

    def last_lines(self, n: int = 6) -> str:
        """The last ``n`` lines of text the program wrote (escapes removed), after ": "."""
        text = _ESCAPES.sub(b"", bytes(self._last)).decode("utf-8", "replace")
        lines = [ln.rstrip() for ln in text.replace("\r", "\n").splitlines() if ln.strip()]
        return (": " + " | ".join(lines[-n:])) if lines else ""

    def first_frame(self) -> float | None:
        """Seconds from the start to the first frame (None while there is none)."""
        at = self.first_frame_at()
        return None if at is None else at - self.started

    def first_frame_at(self) -> float | None:
        """The moment (monotonic) of the first frame, None while there is none."""
        try:
            text = self.marker.read_text().strip()
        except FileNotFoundError:
            return None
        return float(text) if text else None

    @property
    def name(self) -> str:
        return " ".join(Path(a).name for a in self.proc.args[1:3])  # type: ignore[index]

    # -- keys -------------------------------------------------------------------------------

    def write(self, keys: bytes) -> float:
        """Send ``keys`` in one write, as a terminal does; the moment they were sent."""
        t = time.monotonic()
        os.write(self.fd, keys)
        return t

    def press(self, key: bytes, gap: float = 0.2, timeout: float = 10.0) -> KeyOutput:
        """Send ``key`` to a settled screen and read until the output for it is complete (a
        frame has ended, none is half-written, nothing more for ``gap`` s)."""
        self.settle(gap)
        frames, before = self.frames, self.bytes
        sent = self.write(key)
        first = float("nan")
        end = sent + timeout
        while time.monotonic() < end:
            if self.frames > frames:
                if first != first:
                    first = self.last_frame_end - sent
                if self.settle(gap, timeout=end - time.monotonic()):
                    break
            read_all([self], 0.05, stop_on_data=True)
        drawn = self.frames > frames
        return KeyOutput(
            seconds=self.last_frame_end - sent if drawn else float("nan"),
            bytes=self.bytes - before,
            frames=self.frames - frames,
            first_frame_s=first,
        )

    # -- the process, as /proc sees it -----------------------------------------------------

    def rss_mb(self) -> float:
        for line in Path(f"/proc/{self.proc.pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
        return float("nan")

    def cpu_seconds(self) -> float:
        fields = Path(f"/proc/{self.proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime

    def close(self) -> None:
        """End the program (and anything it started) and free the pty."""
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.proc.wait(timeout=10)
        os.close(self.fd)
        self._tmp.cleanup()

    def __enter__(self) -> PtyProcess:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()


def read_all(procs: Iterable[PtyProcess], seconds: float, stop_on_data: bool = False) -> int:
    """Read every program's output for up to ``seconds`` (each at its link's rate); with
    ``stop_on_data``, return as soon as something was read. The bytes read."""
    procs = list(procs)
    end = time.monotonic() + seconds
    total = 0
    while (left := end - time.monotonic()) > 0:
        now = time.monotonic()
        ready, waits = [], [left]
        for p in procs:
            if p.link is not None and p.link.allowance(now) <= 0:
                waits.append(p.link.wait(now))  # this window's budget is spent
            else:
                ready.append(p.fd)
        if not ready:
            time.sleep(min(waits))
            continue
        readable, _, _ = select.select(ready, [], [], min(waits))
        by_fd = {p.fd: p for p in procs}
        for fd in readable:
            n = by_fd[fd].pump()
            if n < 0:
                procs.remove(by_fd[fd])
            else:
                total += n
        if (stop_on_data and total) or not procs:
            break
    return total
