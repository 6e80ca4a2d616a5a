"""The pseudo-terminal driver of the terminal benchmark: a real program in a real pty, read as a
terminal reads it (figures are for people; these tests check what can be checked without a
clock: what was read, when the link allowed it, what the screen shows)."""

import sys

import pytest

from tm_tui.bench import _pty
from tm_tui.bench._pty import Link, PtyProcess, read_all
from tm_tui.bench.terminal import Apps

pytestmark = pytest.mark.skipif(bool(_pty.pty_missing()), reason=_pty.pty_missing() or "-")

# writes 200 kB at once, far more than a 64 kbit/s link carries while the test reads
FLOOD = "import sys, time; sys.stdout.write('y' * 200_000); sys.stdout.flush(); time.sleep(30)"


def test_a_slow_link_reads_no_more_than_its_rate_in_any_window():
    link = Link(64)  # 8 kB/s: 80 bytes per 10 ms window
    assert link.budget == 80
    with PtyProcess([sys.executable, "-c", FLOOD], link=link) as p:
        read_all([p], 0.3)
        # every window read at most its budget, and the pacing did hold the flood back: the
        # windows that had data waiting were read full, and most of the 200 kB is still unread
        assert max(link.windows) <= link.budget
        assert sum(link.windows) == p.bytes
        assert link.windows.count(link.budget) >= 2
        assert p.bytes < 100_000
        unpaced = PtyProcess([sys.executable, "-c", FLOOD])
        with unpaced:
            read_all([unpaced], 0.3)
        assert unpaced.bytes > 4 * link.budget  # the same program, read as fast as it writes


def test_the_minimal_app_draws_its_first_frame_and_answers_a_key(tmp_path):
    from tests.ui.pty_app import Screen

    with PtyProcess(Apps().minimal(), cols=80, rows=24, record=True) as p:
        assert p.wait_first_frame(timeout=30) > 0
        assert p.settle(0.3)
        screen = Screen(80, 24)
        screen.feed(bytes(p.output))
        assert "x 200.0 mm" in screen.text()
        out = p.press(b"x")
        screen.feed(bytes(p.output[-out.bytes :]))
        # the key's output ends in a whole frame (the driver said the terminal synchronises)
        assert out.seconds == out.seconds and out.frames >= 1 and not p.in_frame
        assert _pty.FRAME_END in p.output[-out.bytes :]
        assert "x 200.5 mm" in screen.text()


def test_tm_tui_answers_a_jog_key_with_one_complete_output():
    with PtyProcess(Apps().tm_tui(), cols=80, rows=24) as p:
        p.wait_first_frame(timeout=30)
        p.settle(0.5)
        out = p.press(b"x")
        assert out.seconds >= out.first_frame_s and out.bytes > 0 and out.frames >= 1
        assert not p.in_frame


def test_another_interpreter_runs_its_own_checkout(monkeypatch, tmp_path):
    """A venv's python is a link to the same binary as this one: it must still not be handed
    this checkout's path, or ``--python`` of another checkout measures this one."""
    other = tmp_path / "python"
    other.symlink_to(sys.executable)
    monkeypatch.setenv("PYTHONPATH", "/this/checkout")
    show = "import os; print('PYTHONPATH=' + repr(os.environ.get('PYTHONPATH')))"
    with PtyProcess([str(other), "-c", show], env=Apps(str(other)).env(), record=True) as p:
        p.proc.wait(timeout=30)
        read_all([p], 0.5)
    assert "PYTHONPATH=None" in p.output.decode()
    assert Apps().env()["PYTHONPATH"]  # this interpreter: this checkout, wherever it runs


def test_the_marker_name_is_the_apps():
    from tm_tui.ui.app import FIRST_FRAME_ENV

    assert _pty.FIRST_FRAME_ENV == FIRST_FRAME_ENV
