"""The edit journal: every change on disk at once; after a crash the work comes back."""

import json

import pytest

from tests.core.crash import killed_child
from tests.core.journal_child import do_edit
from tm_tui.core import journal as journal_module
from tm_tui.core.arm import default_profile
from tm_tui.core.journal import (
    Journal,
    JournalError,
    find_all_recoverable,
    find_recoverable,
    recover_into,
    state_dir,
)
from tm_tui.core.program import Program, ProgramEditor, Waypoint, dumps_program, save_program

PROFILE = default_profile()
A = Waypoint((10, 20, -30, 5, 0), 12.5, 140, "a")
B = Waypoint((-20, 40, -80, -30, 90), 30.0, None, "b")


@pytest.fixture
def state(tmp_path):
    return tmp_path / "state"


@pytest.fixture
def program_file(tmp_path):
    path = tmp_path / "work" / "arm.toml"
    path.parent.mkdir()
    save_program(Program("arm", PROFILE.name, 190, (Waypoint.home(), A)), path)
    return path


def open_with_journal(path, state):
    ed = ProgramEditor.open(path, PROFILE)
    j = Journal(path, state_folder=state)
    j.attach(ed)
    return ed, j


def journals(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tm-journal"))


def test_nothing_is_written_until_the_first_change(program_file, state):
    ed, j = open_with_journal(program_file, state)
    assert j.path is None and journals(program_file.parent) == []
    ed.add(B)
    assert j.path.parent == program_file.parent and j.path.name.startswith(".arm.toml.")
    assert j.path.name.endswith(".tm-journal")


def test_every_change_is_on_disk_when_the_edit_returns(program_file, state):
    ed, j = open_with_journal(program_file, state)
    ed.add(B)
    ed.set_grip(2, 7.0)
    ed.undo()
    lines = j.path.read_text().splitlines()
    header, records = json.loads(lines[0]), [json.loads(x) for x in lines[1:]]
    assert header["journal"] == "tm-tui-journal" and header["program_path"] == str(program_file)
    assert [r["label"] for r in records] == [
        "insert waypoint 3",
        "set waypoint 3 grip to 7 mm",
        "undo set waypoint 3 grip to 7 mm",
    ]
    assert records[-1]["text"] == dumps_program(ed.program)


def test_a_clean_save_removes_the_journal_and_a_later_edit_starts_a_new_one(program_file, state):
    ed, j = open_with_journal(program_file, state)
    ed.add(B)
    first = j.path
    assert list(state.glob("*.tm-journal-ref"))  # a pointer, for a start without a file name
    ed.save()
    assert not first.exists() and j.path is None and not list(state.glob("*"))
    assert find_recoverable(program_file, state_folder=state) == []
    ed.set_note(2, "after the save")
    assert j.path.exists()


def test_discard_removes_and_close_keeps(program_file, state):
    ed, j = open_with_journal(program_file, state)
    ed.add(B)
    j.close()  # quit with unsaved changes, keeping them
    (found,) = find_recoverable(program_file, state_folder=state)
    found.discard()
    assert journals(program_file.parent) == [] and not list(state.glob("*"))


def test_untitled_programs_journal_in_the_state_folder(monkeypatch, tmp_path):
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "xdg"))
    assert state_dir() == tmp_path / "xdg" / "tm-tui" / "journal"
    ed = ProgramEditor.untitled(PROFILE)
    j = Journal(None)
    j.attach(ed)
    ed.add(A)
    assert j.path.parent == state_dir() and j.path.name.startswith("untitled.")
    j.close()
    (rec,) = find_all_recoverable()
    assert rec.program_path is None and "an untitled program" in rec.summary()
    assert rec.load(PROFILE).waypoints[1] == A


def block_beside(journal, program_file):
    """Make the folder beside the program refuse the journal (as a read-only folder would,
    and unlike chmod, also for root): a folder sits where the journal's file must go."""
    journal.session = "1-feed"
    (program_file.parent / f".{program_file.name}.1-feed.tm-journal.tmp").mkdir()


def test_a_folder_that_refuses_the_journal_sends_it_to_the_state_folder(program_file, state):
    ed = ProgramEditor.open(program_file, PROFILE)
    j = Journal(program_file, state_folder=state)
    j.attach(ed)
    block_beside(j, program_file)
    ed.add(B)
    assert j.path.parent == state and not list(state.glob("*.tm-journal-ref"))
    j.close()
    (rec,) = find_recoverable(program_file, state_folder=state)
    assert rec.load(PROFILE).waypoints[2] == B


def test_an_unwritable_journal_warns_but_never_loses_the_edit(program_file, tmp_path):
    blocked = tmp_path / "blocked"
    blocked.write_text("a file where the state folder should be")
    ed = ProgramEditor.open(program_file, PROFILE)
    j = Journal(program_file, state_folder=blocked / "sub")
    problems = []
    j.attach(ed, on_problem=problems.append)
    block_beside(j, program_file)
    ed.add(B)
    assert ed.program.waypoints[-1] == B and ed.dirty
    assert problems and "cannot write the edit journal" in problems[0]
    assert "save soon" in problems[0] and j.problem == problems[0]
    with pytest.raises(JournalError):
        j.record(ed.program, "again")


def test_a_torn_last_line_is_ignored(program_file, state):
    ed, j = open_with_journal(program_file, state)
    ed.add(B)
    ed.set_note(2, "kept")
    j.close()
    with open(j.path, "ab") as fh:  # a crash in the middle of writing the next record
        fh.write(b'{"n":3,"label":"set waypoint 3 no')
    (rec,) = find_recoverable(program_file, state_folder=state)
    assert rec.edits == 2 and rec.label == "set waypoint 3 note"
    assert rec.load(PROFILE).waypoints[2].note == "kept"


def test_compaction_keeps_the_last_state_and_the_file_small(program_file, state, monkeypatch):
    monkeypatch.setattr(journal_module, "COMPACT_AFTER", 4)
    ed, j = open_with_journal(program_file, state)
    for n in range(1, 12):
        do_edit(ed, n)
    assert len(j.path.read_text().splitlines()) <= 1 + 4
    j.close()
    (rec,) = find_recoverable(program_file, state_folder=state)
    assert rec.edits == 11 and rec.load(PROFILE) == ed.program


def test_edits_undone_back_to_the_file_leave_nothing_to_recover(program_file, state):
    ed, j = open_with_journal(program_file, state)
    ed.add(B)
    ed.undo()
    j.close()
    assert find_recoverable(program_file, state_folder=state) == []
    assert journals(program_file.parent) == []  # tidied away


def test_recovery_warns_when_the_file_changed_since(program_file, state):
    ed, j = open_with_journal(program_file, state)
    ed.add(B)
    j.close()
    save_program(Program("arm", PROFILE.name, 100, (Waypoint.home(),)), program_file)
    (rec,) = find_recoverable(program_file, state_folder=state)
    assert rec.base_changed and "changed on disk" in rec.summary()


def test_two_sessions_on_one_file_keep_separate_journals(program_file, state):
    ed1, j1 = open_with_journal(program_file, state)
    ed2, j2 = open_with_journal(program_file, state)
    ed1.add(A)
    ed2.add(B)
    assert j1.path != j2.path
    # both alive: neither is offered for recovery, and neither is touched
    assert find_recoverable(program_file, state_folder=state) == []
    assert j1.path.exists() and j2.path.exists()


# --- a real crash ------------------------------------------------------------------------------


def start_child(program_file, state, *mode):
    """The journal's child editing ``program_file``; SIGKILLed when the with block ends."""
    return killed_child("-m", "tests.core.journal_child", str(program_file), str(state), *mode)


def replay(program_file, edits):
    ed = ProgramEditor.open(program_file, PROFILE)
    for n in range(1, edits + 1):
        do_edit(ed, n)
    return ed.program


def test_work_comes_back_after_the_process_is_killed_mid_editing(program_file, state):
    on_disk = program_file.read_bytes()
    with start_child(program_file, state, "forever") as child:
        seen = 0
        while seen < 25:
            seen = int(child.stdout.readline())
    # killed while it keeps editing
    assert program_file.read_bytes() == on_disk  # the file itself was never touched
    (rec,) = find_recoverable(program_file, state_folder=state)
    assert rec.edits >= seen  # everything it reported done is there
    assert rec.load(PROFILE) == replay(program_file, rec.edits)

    # take the work back into a new session: one undoable change, journaled anew
    j = Journal(program_file, state_folder=state)
    ed = recover_into(rec, PROFILE, j)
    assert ed.dirty and ed.program == replay(program_file, rec.edits)
    assert not rec.journal_path.exists() and j.path.exists()
    assert ed.undo_label == "recover unsaved work"
    ed.undo()
    assert ed.program == ProgramEditor.open(program_file, PROFILE).program and not ed.dirty
    ed.redo()
    ed.save()
    assert program_file.read_text() == dumps_program(ed.program)
    assert find_recoverable(program_file, state_folder=state) == []


def test_a_running_session_is_not_offered_but_found_once_it_is_killed(program_file, state):
    with start_child(program_file, state, "hold", "3") as child:
        lines = [child.stdout.readline().strip() for _ in range(4)]
        assert lines == ["1", "2", "3", "held"]
        assert find_recoverable(program_file, state_folder=state) == []
        assert find_all_recoverable(state_folder=state) == []
        assert len(journals(program_file.parent)) == 1  # still there, untouched
    (rec,) = find_all_recoverable(state_folder=state)  # found through its pointer
    assert rec.program_path == program_file.resolve() and rec.edits == 3
    assert rec.load(PROFILE) == replay(program_file, 3)
    assert "3 unsaved edits to arm.toml" in rec.summary()


def test_work_on_a_file_that_has_since_vanished_is_recovered_unsaved(program_file, state):
    ed, j = open_with_journal(program_file, state)
    ed.add(B)
    j.close()
    program_file.unlink()
    (rec,) = find_recoverable(program_file, state_folder=state)
    assert rec.base_changed
    j2 = Journal(program_file, state_folder=state)
    back = recover_into(rec, PROFILE, j2)
    assert back.dirty and back.program.waypoints[-1] == B and back.path == program_file.resolve()
    assert j2.path.exists() and not rec.journal_path.exists()
    back.save()
    assert program_file.exists() and j2.path is None


def test_find_all_lists_every_crashed_session_newest_first(program_file, state, tmp_path):
    ed, j = open_with_journal(program_file, state)
    ed.add(B)
    j.close()
    other = ProgramEditor.untitled(PROFILE)
    j2 = Journal(None, state_folder=state)
    j2.attach(other)
    other.add(A)
    j2.close()
    found = find_all_recoverable(state_folder=state)
    assert [r.program_path for r in found] == [None, program_file.resolve()]


def test_a_relative_xdg_state_home_is_ignored_as_the_spec_says(monkeypatch, tmp_path):
    from tm_tui.core.journal import state_dir

    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.setenv("XDG_STATE_HOME", "relative/state")
    assert state_dir() == tmp_path / ".local" / "state" / "tm-tui" / "journal"
    monkeypatch.setenv("XDG_STATE_HOME", str(tmp_path / "abs"))
    assert state_dir() == tmp_path / "abs" / "tm-tui" / "journal"


def test_each_change_is_synced_to_disk_before_the_edit_returns(program_file, state, monkeypatch):
    # what reaches the disk, in order: every write of the journal is followed by a sync of it
    # before the edit returns, and a new journal file is synced before it is renamed into place
    import os

    events = []
    real_write, real_replace = os.write, os.replace
    real_syncs = {name: getattr(os, name) for name in ("fsync", "fdatasync") if hasattr(os, name)}

    def write(fd, data):
        events.append(("write", fd))
        return real_write(fd, data)

    def replace(src, dst):
        events.append(("rename", str(dst)))
        return real_replace(src, dst)

    def syncer(name):
        def sync(fd):
            events.append(("sync", fd))
            return real_syncs[name](fd)

        return sync

    monkeypatch.setattr(os, "write", write)
    monkeypatch.setattr(os, "replace", replace)
    for name in real_syncs:
        monkeypatch.setattr(os, name, syncer(name))
    ed, j = open_with_journal(program_file, state)
    for change in (lambda: ed.add(B), lambda: ed.set_grip(2, 7.0)):
        events.clear()
        change()
        writes = [i for i, (kind, _) in enumerate(events) if kind == "write"]
        assert writes, "the change was not written to the journal"
        last = writes[-1]
        fd = events[last][1]
        assert ("sync", fd) in events[last + 1 :], f"journal not synced after its write: {events}"
        renames = [i for i, e in enumerate(events) if e == ("rename", str(j.path))]
        for r in renames:  # a new journal file: its bytes are synced before the rename
            assert any(kind == "sync" for kind, _ in events[:r])


def test_a_journal_is_readable_by_its_owner_only(program_file, state):
    # it holds the program's contents: it must not be more readable than the user's own files
    import stat

    ed, j = open_with_journal(program_file, state)
    ed.add(B)
    assert stat.S_IMODE(j.path.stat().st_mode) == 0o600
