"""``tm-tui bench --only terminal``: every row of issue 14's table is measured and printed
beside its goal, with the minimal app's figures and the ratios (the values themselves are for
people: they depend on the machine and are never asserted)."""

import re
import sys

import pytest

from tests.cli_helpers import error_line, tm
from tm_tui.bench import _pty
from tm_tui.bench.terminal import Apps, classroom

needs_pty = pytest.mark.skipif(bool(_pty.pty_missing()), reason=_pty.pty_missing() or "-")

# issue 14's table, row by row: (the figure's name, its unit, whether it has a goal)
ROWS = [
    ("bytes per jog key, 80x24, 256 colours", "B", True),
    ("bytes per jog key, 80x24, truecolor", "B", True),
    ("bytes per jog key, minimal app", "B", False),
    ("bytes per second animating, 80x24, 256 colours", "kB/s", True),
    ("bytes per second animating, 80x24, truecolor", "kB/s", True),
    ("bytes per second animating, 160x50", "kB/s", True),
    ("key to screen, 80x24: tm-tui median", "ms", False),
    ("key to screen, 80x24: minimal app", "ms", False),
    ("key to screen, 80x24: ratio to minimal", "x", True),
    ("key to its first frame, 80x24: tm-tui", "ms", False),  # where the time goes
    ("frames per jog key, 80x24: tm-tui", "frames", False),
    ("key to screen, 160x50: tm-tui median", "ms", False),
    ("key to screen, 160x50: minimal app", "ms", False),
    ("key to screen, 160x50: ratio to minimal", "x", True),
    ("start to first frame, 80x24: tm-tui", "ms", False),
    ("start to first frame, 80x24: minimal app", "ms", False),
    ("start to first frame, 80x24: ratio to minimal", "x", True),
    ("memory after visiting all four tabs", "MB", True),
    ("memory animating at 160x50", "MB", True),
    ("memory of the minimal app", "MB", False),
    ("CPU while animating, 80x24", "%", True),
    ("2 sessions, 2 jogging: key to screen, median", "ms", True),
    ("2 sessions, 2 jogging: key to screen, worst", "ms", True),
    ("2 sessions started at once: last first frame", "s", True),
    ("2 sessions started at once: first frame, median", "s", False),
    ("10 jog keys on a 512 kbit/s link: last key to final screen", "s", True),
]


@needs_pty
def test_the_quick_run_prints_every_row_of_the_table_beside_its_goal():
    out = tm(
        "bench",
        "--only",
        "terminal",
        "--quick",
        "--sessions",
        "2",
        "--link-kbps",
        "512",
        env={"COLUMNS": "220"},
    )
    lines = out.stdout.splitlines()
    for name, unit, has_goal in ROWS:
        row = [ln for ln in lines if f" {name} " in ln]
        assert len(row) == 1, f"no row {name!r} in\n{out.stdout}"
        cells = [c.strip() for c in row[0].split("│")]
        measured, goal, verdict = cells[3], cells[4], cells[5]
        # a number with its unit (and the range of the samples), never "skipped"
        assert re.fullmatch(rf"[0-9.,]+ {re.escape(unit)}( \(.*\))?", measured), row[0]
        if has_goal:
            assert goal.endswith(f" {unit}") and verdict in ("ok", "miss"), row[0]
        else:
            assert goal == "" and verdict == "", row[0]
    # what was measured, where: the checkout's app, named on stderr
    assert "bench terminal: the app of " in out.stderr


@needs_pty
def test_three_sessions_report_three_first_frames_and_every_jog():
    room = classroom(Apps(), 3, jogging=2, keys_each=2)
    assert len(room.first_frames) == 3 and all(s > 0 for s in room.first_frames)
    assert len(room.key_s) == 4 and all(s == s for s in room.key_s)  # none drew nothing


@pytest.mark.parametrize(
    "args, says",
    [
        (["--link-kbps", "0"], "--link-kbps: must be more than 0"),
        (["--link-kbps", "-5"], "--link-kbps: must be more than 0"),
        (["--link-kbps", "abc"], "--link-kbps: expected a number"),
        (["--link-kbps", "inf"], "is not a finite number"),
        (["--sessions", "0"], "--sessions: must be 1 or more"),
        (["--sessions", "2.5"], "--sessions: expected a whole number"),
        (["--python", "/no/such/python"], "--python: no such interpreter"),
        (["--python", ""], "the name is empty"),
    ],
)
def test_a_bad_option_value_is_refused_with_the_usage_line(args, says):
    out = tm("bench", "--only", "terminal", *args, ok=(2,))
    assert says in error_line(out)
    assert out.stderr.startswith("usage: tm-tui bench")


def test_a_terminal_option_without_the_terminal_suite_is_refused_not_ignored():
    out = tm("bench", "--only", "kinematics", "--sessions", "3", ok=(2,))
    assert "--sessions is for the terminal suite: add --only terminal" in error_line(out)


@needs_pty
def test_an_app_that_fails_to_start_is_reported_with_its_last_words_not_a_traceback(tmp_path):
    # another checkout whose app cannot start (say, a half-done edit): an interpreter that runs
    # anything but `-m tm_tui`, which fails the way a broken import does
    python = tmp_path / "python"
    python.write_text(
        "#!/bin/sh\n"
        'if [ "$1" = "-m" ]; then echo "ImportError: cannot import name Pane" >&2; exit 1; fi\n'
        f'exec {sys.executable} "$@"\n'
    )
    python.chmod(0o755)
    out = tm("bench", "--only", "terminal", "--quick", "--python", python, ok=(1,))
    assert "Traceback" not in out.stderr
    last = out.stderr.strip().splitlines()[-1]
    assert last.startswith("tm-tui bench: terminal: ") and "exited with code 1" in last
    assert "ImportError: cannot import name Pane" in last


def test_without_a_pty_the_suite_says_why_and_starts_nothing(monkeypatch):
    from tm_tui.bench import terminal

    monkeypatch.setattr(_pty.os, "name", "nt")
    monkeypatch.setattr(terminal, "PtyProcess", None)  # nothing may be started
    [figure] = terminal.run(quick=True)
    assert "Windows" in figure.skipped and figure.meets_target is None
