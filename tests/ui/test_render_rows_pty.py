"""Send only what changed, in the real ``python -m tm_tui`` on a pseudo-terminal: jog keys that
arrive together (a laggy SSH link) are drawn as rows that changed, and the terminal ends up
showing exactly what a whole new picture shows."""

import fcntl
import os
import re
import signal
import struct
import termios

from tests.ui.pty_app import PtyApp

RIGHT, UP = b"\x1b[C", b"\x1b[A"


def _resize(app: PtyApp, cols: int, rows: int) -> None:
    fcntl.ioctl(app.fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    os.killpg(app.proc.pid, signal.SIGWINCH)


def test_jogs_sent_as_changed_rows_leave_the_screen_a_whole_redraw_shows(tmp_path):
    # a terminal that does not answer the cursor-position question: with answers, about one
    # resize in ten leaves the footer's last key stale (a known bug of the frame
    # acknowledgements on resize, open: see the closing note of issues 14/16/17)
    app = PtyApp(tmp_path, cols=80, rows=24, answers=False)
    try:
        assert app.started()
        # the other panes mount just after the first frame, then the arm connects
        assert app.wait_for(lambda t: "arm idle" in t), app.screen.text()
        app.read(0.5)
        # the trunk four steps, the shoulder's row, the shoulder three steps: in one write
        app.write(RIGHT * 4 + b"2" + RIGHT * 3)
        shown = re.compile(r"1 trunk\s+2\.0°.*2 shoulder\s+1\.5°", re.S)
        assert app.wait_for(lambda s: bool(shown.search(s)), timeout=10), app.screen.text()
        app.read(1.0)  # every frame of those keys
        by_rows = app.screen.text()
        # a resize makes Textual draw every cell again: the same picture, cell for cell
        _resize(app, 100, 24)
        assert app.wait_for(lambda s: s != by_rows, timeout=10)
        app.read(0.5)
        _resize(app, 80, 24)
        app.read(1.5)
        assert app.screen.text() == by_rows
    finally:
        app.close()
