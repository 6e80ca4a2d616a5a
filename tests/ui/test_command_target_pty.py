"""The typed target in the real ``python -m tm_tui`` on a pseudo-terminal: ``t`` and the whole
target arrive in one write (a paste, or fast typing over SSH), and every character after ``t``
lands in the target line, none is taken for a jog key by the pane."""

import re

from tests.ui.pty_app import PtyApp


def test_t_and_the_target_in_one_write_all_go_to_the_target_line(tmp_path):
    app = PtyApp(tmp_path, cols=100, rows=32)
    try:
        assert app.started()
        app.read(0.5)  # the other panes mount just after the first frame
        app.write(b"tx=300 z=100 pitch=-90\r")  # one write: read by the app together

        def reached(screen: str) -> bool:
            return bool(re.search(r"x\s+300\.0 mm.*z\s+100\.0 mm.*pitch\s+-90\.0", screen, re.S))

        assert app.wait_for(reached, timeout=8), app.screen.text()
        assert "not a target" not in app.screen.text()
    finally:
        app.close()
