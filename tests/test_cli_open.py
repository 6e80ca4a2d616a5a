"""``tm-tui FILE`` starts the app with that waypoint program open; commands are unchanged."""

import subprocess
import sys
from pathlib import Path

from tm_tui.cli import _program_argument, build_parser

ROOT = Path(__file__).parents[1]


def test_a_first_word_that_is_not_a_command_is_the_program_to_open():
    p = build_parser()
    assert _program_argument(p, ["pick.toml"]) == ([], "pick.toml")
    assert _program_argument(p, ["--port", "/dev/ttyUSB0", "--ascii", "a.toml"]) == (
        ["--port", "/dev/ttyUSB0", "--ascii"],
        "a.toml",
    )
    assert _program_argument(p, ["--baud=2400", "a.toml"]) == (["--baud=2400"], "a.toml")
    assert _program_argument(p, ["check", "a.toml"]) == (["check", "a.toml"], None)
    assert _program_argument(p, ["--profile", "check", "send", "x"]) == (
        ["--profile", "check", "send", "x"],
        None,
    )


def test_a_program_that_will_not_open_is_reported_before_the_app_starts(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('format = "tm-tui-program"\nversion = 1\n[[waypoint]]\ntrunk_deg = "x"\n')
    for path, words in ((bad, "bad.toml"), (tmp_path / "missing.toml", "missing.toml")):
        proc = subprocess.run(
            [sys.executable, "-m", "tm_tui", str(path)],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=60,
        )
        assert proc.returncode == 2 and words in proc.stderr, proc.stderr
