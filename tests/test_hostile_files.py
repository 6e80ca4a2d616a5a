"""Files that are not files: each reader refuses them promptly with a one-line reason, exit 2.

A FIFO blocks a plain ``open()`` until a writer appears and /dev/zero never ends, so each case
runs the CLI in a subprocess with a timeout: a regression fails the test instead of hanging it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.cli_helpers import error_line
from tm_tui.core.arm import default_profile
from tm_tui.core.program import Program, Waypoint, save_program
from tm_tui.emulator import start_virtual_arm

ROOT = Path(__file__).parents[1]
PICK = ROOT / "programs" / "waypoints" / "pick_and_place.toml"
PROFILE_TEXT = (ROOT / "programs" / "profiles" / "teachmover.toml").read_text()
GIVE_UP_S = 60  # far beyond any real run; only a hang gets near it


def run(*args) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(
            [sys.executable, "-m", "tm_tui", *map(str, args)],
            capture_output=True,
            text=True,
            cwd=ROOT,
            timeout=GIVE_UP_S,
            stdin=subprocess.DEVNULL,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"tm-tui {' '.join(map(str, args))} hung on a file that is not a file")


def hostile(tmp_path: Path, kind: str) -> tuple[Path, str]:
    """(path, what the error must say) for one kind of file that is not a usable file."""
    p = tmp_path / f"{kind}.toml"
    if kind == "fifo":
        os.mkfifo(p)
        return p, "named pipe"
    if kind == "zero":
        return Path("/dev/zero"), "device"
    if kind == "urandom":
        return Path("/dev/urandom"), "device"
    if kind == "folder":
        p.mkdir()
        return p, "folder"
    if kind == "loop":
        os.symlink(p, p)
        return p, "symbolic link loop"
    if kind == "missing":
        return p, "no such file"
    if kind == "deep":
        p.write_text("format = " + "[" * 100_000 + "\n")
        return p, "nested too deeply"
    if kind == "binary":
        p.write_bytes(b'format = "tm-tui-program"\nname = "\xff\xfe"\n')
        return p, "not UTF-8"
    if kind == "huge":  # sparse: 17 MB of nothing, bigger than any file tm-tui keeps
        with open(p, "wb") as f:
            f.truncate(17 * 1024 * 1024)
        return p, "too big"
    if kind == "link-to-fifo":
        fifo = tmp_path / "pipe"
        os.mkfifo(fifo)
        os.symlink(fifo, p)
        return p, "named pipe"
    raise AssertionError(kind)


KINDS = [
    "fifo",
    "zero",
    "urandom",
    "folder",
    "loop",
    "missing",
    "deep",
    "binary",
    "huge",
    "link-to-fifo",
]


def assert_refused(proc: subprocess.CompletedProcess, path: Path, why: str) -> None:
    line = error_line(proc)
    assert str(path) in line and why in line, proc.stderr


@pytest.mark.parametrize("kind", KINDS)
def test_a_program_that_is_not_a_file_is_refused(tmp_path, kind):
    path, why = hostile(tmp_path, kind)
    assert_refused(run("check", path), path, why)


@pytest.mark.parametrize("kind", KINDS)
def test_a_profile_that_is_not_a_file_is_refused(tmp_path, kind):
    path, why = hostile(tmp_path, kind)
    assert_refused(run("check", PICK, "--profile", path), path, why)


@pytest.mark.parametrize(
    "command",
    [
        ("compile", "{}"),
        ("fk", "--dh", "{}", "--q", "0,0"),
        ("dh", "{}"),
        ("{}",),  # the app opens FILE: reported before the app starts
        ("send", "{}", "--port", "loop://"),
    ],
    ids=["compile", "fk --dh", "dh", "app", "send"],
)
@pytest.mark.parametrize("kind", ["fifo", "zero"])
def test_every_reader_refuses_a_fifo_and_a_device(tmp_path, command, kind):
    path, why = hostile(tmp_path, kind)
    assert_refused(run(*(str(path) if a == "{}" else a for a in command)), path, why)


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_an_unreadable_file_is_refused(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text(PICK.read_text())
    path.chmod(0)
    assert_refused(run("check", path), path, "permission denied")


def test_an_infinitely_low_table_sends_nothing(tmp_path):
    """``table_z_mm = -inf`` once turned the table check off: a move under the table was sent."""
    profile = tmp_path / "lab.toml"
    profile.write_text(PROFILE_TEXT.replace("table_z_mm = 0.0 ", "table_z_mm = -inf ", 1))
    program = tmp_path / "dig.toml"
    # shoulder down, hand pointing down: the tip far below the real table top
    home = Waypoint.home()
    save_program(
        Program("dig", default_profile().name, 240, (home, Waypoint((0, -35, 0, -55, 0), 0))),
        program,
    )
    with start_virtual_arm(default_profile(), speedup=400) as arm:
        proc = run("send", program, "--port", arm.port, "--profile", profile)
        assert proc.returncode == 2, proc.stderr
        assert "collision.table_z_mm" in proc.stderr and "finite" in proc.stderr
        assert f"{profile}, line " in proc.stderr and "Traceback" not in proc.stderr
        assert arm.history == []  # not a byte reached the arm
