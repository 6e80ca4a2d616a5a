"""A global option is honoured wherever it is written: before the command or after it.

``tm-tui --profile narrow.toml check prog.toml`` once checked against the built-in profile (the
subparser's default overwrote the value given before the command), and ``send`` put moves on
the wire that the chosen profile forbids. ``send`` runs against the virtual arm over a real pty.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.cli_helpers import tm
from tm_tui.core.arm import default_profile
from tm_tui.emulator import start_virtual_arm

ROOT = Path(__file__).parents[1]
PICK = ROOT / "programs" / "waypoints" / "pick_and_place.toml"
TEACHMOVER = (ROOT / "programs" / "profiles" / "teachmover.toml").read_text()


def profile_file(tmp_path, old: str, new: str, name: str) -> Path:
    """The TeachMover's profile with one line changed."""
    assert old in TEACHMOVER
    path = tmp_path / f"{name}.toml"
    path.write_text(TEACHMOVER.replace(old, new, 1))
    return path


@pytest.fixture
def narrow(tmp_path):
    # the trunk may turn 5 degrees either way: pick_and_place turns it to -35
    return profile_file(
        tmp_path, "min_deg = -90.0\nmax_deg = 90.0", "min_deg = -5\nmax_deg = 5", "n"
    )


@pytest.fixture
def raised_table(tmp_path):
    # a table 100 mm up: the program loads, but its low waypoints are under the table
    return profile_file(tmp_path, "table_z_mm = 0.0", "table_z_mm = 100.0", "raised")


@pytest.fixture
def arm():
    with start_virtual_arm(default_profile(), speedup=400) as server:
        yield server


def both_positions(profile, command, *args):
    """The profile before the command, and after it."""
    return [
        ("--profile", profile, command, *args),
        (command, *args, "--profile", profile),
    ]


def test_check_uses_the_profile_before_or_after_the_command(narrow, raised_table):
    tm("check", PICK)  # safe for the built-in TeachMover
    for args in both_positions(narrow, "check", PICK):
        assert "trunk -35 deg is outside its range -5..5" in tm(*args, ok=(2,)).stderr
    for args in both_positions(raised_table, "check", PICK):
        assert "FAILED" in tm(*args, ok=(1,)).stdout


def test_send_uses_the_profile_before_or_after_the_command_and_sends_nothing(
    arm, narrow, raised_table
):
    for profile, code in ((narrow, 2), (raised_table, 1)):
        for args in both_positions(profile, "send", PICK, "--port", arm.port):
            proc = tm(*args, ok=(code,))
            assert "outside its range" in proc.stderr or "refusing to send" in proc.stderr
            assert arm.history == []  # not a byte reached the arm


def test_port_and_baud_before_send_are_used(arm):
    proc = tm("--port", arm.port, "--baud", "2400", "send", PICK, "--offline")
    assert "at 2400 baud" in proc.stderr and len(arm.arm.memory) == 9


def test_a_rate_the_profile_names_is_allowed(arm, tmp_path):
    fast = profile_file(tmp_path, "baud = 9600", "baud = 19200", "fast")
    assert "19200" in tm("send", PICK, "--port", arm.port, "--baud", "19200", ok=(2,)).stderr
    assert arm.history == []
    proc = tm("--profile", fast, "send", PICK, "--port", arm.port, "--offline", "--baud", "19200")
    assert "at 19200 baud" in proc.stderr
    proc = tm("--profile", fast, "send", PICK, "--port", arm.port, "--offline")
    assert "at 19200 baud" in proc.stderr  # the profile's rate is the default
