"""``tm-tui recover`` where the restore cannot go: every case is one clear line and exit 2,
never a traceback, and the unsaved work stays in its journal; ``--to ""`` is refused rather
than read as "the original file"."""

import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from tests.cli_helpers import ROOT, error_line, tm
from tm_tui.core.arm import default_profile
from tm_tui.core.journal import Journal
from tm_tui.core.program import ProgramEditor, Waypoint, load_program

PROFILE = default_profile()


@pytest.fixture
def crashed(tmp_path):
    """A program file and a crashed session's unsaved edit to it; (path, env, text on disk)."""
    env = {"XDG_STATE_HOME": str(tmp_path / "xdg")}
    path = tmp_path / "p.toml"
    ProgramEditor.untitled(PROFILE, "p").save(path)
    editor = ProgramEditor.open(path, PROFILE)
    journal = Journal(path, state_folder=tmp_path / "xdg" / "tm-tui" / "journal")
    journal.attach(editor)
    editor.add(Waypoint((10, 20, -40, 20, 0), 10, None, "the lost one"))
    journal.close()
    return path, env, path.read_text()


def still_recoverable(path: Path, env) -> bool:
    return tm("recover", path, env=env).stdout.startswith("1. 1 unsaved edit to p.toml")


def refused(proc: subprocess.CompletedProcess, *words: str) -> None:
    line = error_line(proc)
    assert all(w in line for w in words), proc.stderr


def test_an_empty_to_is_refused_and_the_original_is_not_written(crashed):
    path, env, on_disk = crashed
    refused(tm("recover", path, "--restore", "1", "--to", "", env=env, ok=(2,)), "--to")
    assert path.read_text() == on_disk and still_recoverable(path, env)


def test_a_folder_or_a_missing_folder_is_a_clear_error(crashed, tmp_path):
    path, env, on_disk = crashed
    proc = tm("recover", path, "--restore", "1", "--to", tmp_path, env=env, ok=(2,))
    refused(proc, "folder", "nothing was written")
    missing = tmp_path / "gone" / "p.toml"
    proc = tm("recover", path, "--restore", "1", "--to", missing, env=env, ok=(2,))
    refused(proc, "no folder", str(missing.parent))
    assert path.read_text() == on_disk and still_recoverable(path, env)


def test_a_new_file_is_never_written_over_an_existing_one(crashed, tmp_path):
    path, env, _ = crashed
    other = tmp_path / "other.toml"
    other.write_text("keep me")
    refused(tm("recover", path, "--restore", "1", "--to", other, env=env, ok=(2,)), "exists")
    assert other.read_text() == "keep me" and still_recoverable(path, env)


def test_a_read_only_folder_keeps_the_journal(crashed, tmp_path):
    path, env, _ = crashed
    if os.geteuid() == 0:  # root writes through permission bits: /sys refuses even root
        folder = Path("/sys")
        try:
            fd = os.open(folder / "tm-tui-probe", os.O_CREAT | os.O_WRONLY, 0o600)
        except OSError:
            pass
        else:
            os.close(fd)
            pytest.skip("no folder here that root cannot write to")
    else:
        folder = tmp_path / "locked"
        folder.mkdir()
        folder.chmod(0o555)
    proc = tm("recover", path, "--restore", "1", "--to", folder / "p.toml", env=env, ok=(2,))
    refused(proc, "cannot restore", "journal is kept")
    assert still_recoverable(path, env)


def test_a_full_disk_keeps_the_journal(crashed, tmp_path):
    """The write fails part-way, as on a full disk: the file-size limit stops it after a few
    bytes (EFBIG, the same path through the code as ENOSPC)."""
    path, env, on_disk = crashed

    def small_files() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (64, 64))

    proc = subprocess.run(
        [sys.executable, "-m", "tm_tui", "recover", str(path), "--restore", "1"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
        env={**os.environ, **env, "PYTHONDONTWRITEBYTECODE": "1"},
        preexec_fn=small_files,
    )
    refused(proc, "cannot restore", "nothing was lost")
    assert path.read_text() == on_disk  # the old file, whole
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")] == []
    assert still_recoverable(path, env)
    tm("recover", path, "--restore", "1", env=env)  # with room again it restores
    assert load_program(path, PROFILE).waypoints[-1].note == "the lost one"
