"""The write side of the files people keep: a save is whole or not at all, keeps the file's
permissions, never overwrites a file someone else changed since it was read, and tidies away
what a killed save left behind (but never another save's file in flight)."""

import fcntl
import os
import subprocess
import sys
import textwrap

import pytest

from tm_tui.core.program import Program, ProgramEditor, Waypoint, load_program
from tm_tui.core.teachmover import default_profile
from tm_tui.core.tomlio import FileStamp, StaleFileError, atomic_write_text

PROFILE = default_profile()


def test_a_save_keeps_a_private_file_private(tmp_path):
    path = tmp_path / "secret.toml"
    path.write_text("a = 1\n")
    os.chmod(path, 0o600)
    atomic_write_text(path, "a = 2\n")
    assert path.read_text() == "a = 2\n"
    assert oct(path.stat().st_mode & 0o777) == oct(0o600)


def test_a_new_file_follows_the_umask(tmp_path):
    old = os.umask(0o077)
    try:
        atomic_write_text(tmp_path / "new.toml", "a = 1\n")
    finally:
        os.umask(old)
    assert oct((tmp_path / "new.toml").stat().st_mode & 0o777) == oct(0o600)


def test_a_stamp_tells_a_changed_file_even_with_the_same_size_and_mtime(tmp_path):
    path = tmp_path / "p.toml"
    stamp = atomic_write_text(path, "speed = 100\n")
    assert stamp == FileStamp.of(path)
    st = path.stat()
    path.write_text("speed = 200\n")  # same size
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))  # and the same mtime
    with pytest.raises(StaleFileError, match="changed by someone else"):
        atomic_write_text(path, "speed = 300\n", expect=stamp)
    assert path.read_text() == "speed = 200\n"  # nothing written
    assert [p.name for p in tmp_path.iterdir()] == ["p.toml"]  # and no temporary file left


def test_a_deleted_or_newly_created_file_is_not_silently_written(tmp_path):
    path = tmp_path / "p.toml"
    stamp = atomic_write_text(path, "a = 1\n")
    path.unlink()
    with pytest.raises(StaleFileError, match="deleted or moved"):
        atomic_write_text(path, "a = 2\n", expect=stamp)
    path.write_text("someone else's\n")
    with pytest.raises(StaleFileError, match="created by someone else"):
        atomic_write_text(path, "a = 2\n", expect=None)
    assert path.read_text() == "someone else's\n"


def test_an_editor_saves_over_its_own_file_only_while_nobody_else_changed_it(tmp_path):
    path = tmp_path / "p.toml"
    ProgramEditor(Program.new(PROFILE, "p"), PROFILE).save(path)
    mine = ProgramEditor.open(path, PROFILE)
    theirs = ProgramEditor.open(path, PROFILE)
    mine.add(Waypoint((10, 30, -60, -10, 0), 30))
    mine.save()
    mine.add(Waypoint((20, 30, -60, -10, 0), 30))
    mine.save()  # its own last save: no question
    theirs.add(Waypoint((-10, 30, -60, -10, 0), 30))
    with pytest.raises(StaleFileError):
        theirs.save()
    assert len(load_program(path, PROFILE).waypoints) == 3
    theirs.save(replace=True)  # the user chose to overwrite
    assert len(load_program(path, PROFILE).waypoints) == 2
    other = tmp_path / "other.toml"
    other.write_text("keep")
    with pytest.raises(StaleFileError):  # save as onto an existing file needs replace
        mine.save(other)
    assert other.read_text() == "keep"


def test_the_next_save_removes_a_killed_saves_temporary_file_but_not_a_live_one(tmp_path):
    path = tmp_path / "p.toml"
    atomic_write_text(path, "a = 1\n")
    killed = tmp_path / ".p.toml.ab12cd_9.tmp"  # what mkstemp names, left by a kill -9
    killed.write_text("half")
    # a temporary file another process is writing right now (it holds the lock)
    live = tmp_path / ".p.toml.zz99yy_1.tmp"
    live.write_text("in flight")
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            textwrap.dedent(
                f"""
                import fcntl, os, sys
                fd = os.open({str(live)!r}, os.O_RDWR)
                fcntl.flock(fd, fcntl.LOCK_EX)
                print("locked", flush=True)
                sys.stdin.read()
                """
            ),
        ],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        unrelated = tmp_path / ".p.toml.12345-abcd.tm-journal.tmp"  # a journal's, not ours
        unrelated.write_text("journal")
        atomic_write_text(path, "a = 2\n")
        assert not killed.exists()
        assert live.exists() and unrelated.exists()
        assert path.read_text() == "a = 2\n"
    finally:
        holder.stdin.close()
        holder.wait(timeout=10)


def test_a_temporary_file_is_locked_while_it_is_written(tmp_path, monkeypatch):
    """What tells a live temporary file from a killed one: its lock, held until the rename."""
    seen = []
    real_replace = os.replace

    def look(src, dst):
        fd = os.open(src, os.O_RDONLY)
        try:
            with pytest.raises(BlockingIOError):
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            seen.append(src)
        finally:
            os.close(fd)
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", look)
    atomic_write_text(tmp_path / "p.toml", "a = 1\n")
    assert seen
