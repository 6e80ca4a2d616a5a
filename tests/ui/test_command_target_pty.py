"""The typed target in the real ``python -m tm_tui`` on a pseudo-terminal: ``t`` and the whole
target arrive in one write (a paste, or fast typing over SSH), and every character after ``t``
lands in the target line, none is taken for a jog key by the pane."""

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

import pytest

from tm_tui.ui.app import FIRST_FRAME_ENV

ROOT = Path(__file__).resolve().parents[2]
_ESCAPES = re.compile(rb"\x1b(?:\[[0-9;?<=>]*[ -/]*[@-~]|\].*?(?:\x07|\x1b\\)|[^\[\]])", re.S)


class Terminal:
    """``python -m tm_tui`` in a 100x32 pty; its output is kept with the escape codes removed
    (Textual writes each changed run of a line as one piece, so a panel row stays readable)."""

    def __init__(self, tmp_path: Path):
        master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 32, 100, 0, 0))
        self.marker = tmp_path / "first-frame"
        env = dict(os.environ, TERM="xterm-256color", LANG="C.UTF-8", PYTHONPATH=str(ROOT))
        env.update({FIRST_FRAME_ENV: str(self.marker), "XDG_STATE_HOME": str(tmp_path / "s")})
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "tm_tui"],
            stdin=slave,
            stdout=slave,
            stderr=slave,
            env=env,
            cwd=tmp_path,
            start_new_session=True,
        )
        os.close(slave)
        self.fd = master
        self.raw = b""

    def text(self) -> str:
        return _ESCAPES.sub(b"", self.raw).decode("utf-8", "replace")

    def read(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            r, _, _ = select.select([self.fd], [], [], left)
            if r:
                try:
                    self.raw += os.read(self.fd, 65536)
                except OSError:
                    return

    def wait_for(self, cond, timeout: float = 20.0) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.read(0.05)
            if cond():
                return True
            assert self.proc.poll() is None, f"tm-tui exited: {self.text()[-2000:]!r}"
        return False

    def close(self) -> None:
        os.killpg(self.proc.pid, signal.SIGKILL)
        self.proc.wait(timeout=10)
        os.close(self.fd)


# The app forwards each key to the widget focused when the key is read, before the key ahead
# of it is handled, so the first character after t still goes to the pane; the key-order
# fix of issue 12 item 1 (branch h5-keys: each key waits for the one before it) makes this
# pass (checked on h5-keys with this branch's changes applied). Remove the mark on merging it.
@pytest.mark.xfail(strict=True, reason="needs the key-order fix of issue 12 item 1 (h5-keys)")
def test_t_and_the_target_in_one_write_all_go_to_the_target_line(tmp_path):
    term = Terminal(tmp_path)
    try:
        assert term.wait_for(term.marker.exists)
        term.read(0.5)  # the other panes mount just after the first frame
        since = len(term.raw)
        os.write(term.fd, b"tx=300 z=100 pitch=-90\r")  # one write: read by the app together

        def reached():
            shown = _ESCAPES.sub(b"", term.raw[since:]).decode("utf-8", "replace")
            return re.search(r"x\s+300\.0 mm.*z\s+100\.0 mm.*pitch\s+-90\.0", shown, re.S)

        assert term.wait_for(reached, timeout=8), term.text()[-3000:]
        assert "not a target" not in term.text()
    finally:
        term.close()
