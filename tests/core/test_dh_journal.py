"""D-H tables are work too: every edit of a table is journaled (fsynced) like a program's, a
killed session's table comes back, and only the file's content counts (moving a joint is
not unsaved work)."""

import textwrap

import pytest

from tests.core.crash import killed_child
from tm_tui.core.arm import default_profile
from tm_tui.core.dhfile import load_dh, loads_dh, save_dh
from tm_tui.core.dhtable import MOVE, DHTable
from tm_tui.core.journal import DH_TABLE, Journal, find_all_recoverable, find_recoverable
from tm_tui.core.presets import load_preset
from tm_tui.core.tomlio import StaleFileError

PROFILE = default_profile()


@pytest.fixture
def table_file(tmp_path):
    path = tmp_path / "arm.toml"
    save_dh(load_preset("planar2r"), path)
    return path


def test_the_journal_holds_every_edit_and_gives_the_table_back(table_file, tmp_path):
    table = DHTable.load(table_file)
    journal = Journal(table.path, kind=DH_TABLE, state_folder=tmp_path / "state")
    journal.attach(table)
    table.set_cell(0, "a", "321")
    table.set_cell(1, "a", "123")
    journal.close()  # as a crash leaves it (the lock goes with the process)
    (rec,) = find_recoverable(table_file, state_folder=tmp_path / "state")
    assert rec.kind is DH_TABLE and rec.edits == 2
    assert rec.check(PROFILE) == table.chain
    assert "the D-H table arm.toml" in rec.summary()


def test_moving_a_joint_is_not_unsaved_work_but_a_structure_edit_is(table_file, tmp_path):
    table = DHTable.load(table_file)
    journal = Journal(table.path, kind=DH_TABLE, state_folder=tmp_path / "state")
    journal.attach(table)
    table.set_mode(MOVE)
    table.set_q(0, 45.0)
    assert not table.dirty and journal.path is None  # the file holds no joint values
    table.set_mode("build")
    table.set_cell(0, "a", "300")
    assert table.dirty and journal.path is not None
    table.undo()
    assert not table.dirty


def test_a_clean_save_removes_the_journal_and_a_stale_file_is_not_overwritten(table_file, tmp_path):
    table = DHTable.load(table_file)
    journal = Journal(table.path, kind=DH_TABLE, state_folder=tmp_path / "state")
    journal.attach(table)
    table.set_cell(0, "a", "251")
    assert journal.path.exists()
    kept = journal.path
    table.save()
    assert not kept.exists() and not table.dirty
    assert load_dh(table_file).links[0].a == 251
    other = DHTable.load(table_file)
    table.set_cell(0, "a", "260")
    table.save()
    other.set_cell(0, "a", "999")
    with pytest.raises(StaleFileError):
        other.save()
    assert load_dh(table_file).links[0].a == 260


def test_a_killed_session_leaves_its_table_for_recovery(table_file, tmp_path):
    state = tmp_path / "state"
    script = textwrap.dedent(
        f"""
        import sys
        from tm_tui.core.dhtable import DHTable
        from tm_tui.core.journal import DH_TABLE, Journal
        table = DHTable.load({str(table_file)!r})
        journal = Journal(table.path, kind=DH_TABLE, state_folder={str(state)!r})
        journal.attach(table)
        for i, a in enumerate(("111", "222", "333")):
            table.set_cell(i % 2, "a", a)
        print(table.file_text().count("\\n"), flush=True)
        sys.stdin.read()
        """
    )
    with killed_child("-c", script) as child:
        assert child.stdout.readline().strip()
        assert find_all_recoverable(state_folder=state) == []  # a live session's: not offered
    (rec,) = find_all_recoverable(state_folder=state)
    assert rec.kind is DH_TABLE and rec.edits == 3
    chain = loads_dh(rec.text)
    assert [lk.a for lk in chain.links] == [333, 222]
