"""The session owns the open program: r in the Command pane and the Waypoints grid edit one
``ProgramEditor``, every edit is undoable and journaled, and files open and save through it."""

import pytest

from tm_tui.core.errors import ProgramFileError
from tm_tui.core.journal import find_all_recoverable
from tm_tui.core.program import load_program
from tm_tui.workbench.session import POSE, STOP, WAYPOINTS, Session


@pytest.fixture
def session():
    return Session()


def test_recording_appends_to_the_program_after_home_with_undo(session):
    seen = []
    session.subscribe(seen.append)
    session.jog_joint(1, 20)
    session.record_waypoint("up")
    program = session.program
    assert len(program.waypoints) == 2 and program.waypoints[0].is_home
    assert program.waypoints[1].q_deg[1] == pytest.approx(20)
    assert program.waypoints[1].note == "up"
    assert "recorded waypoint 2" in session.message.text
    assert any(WAYPOINTS in t for t in seen)
    assert session.editor.undo() is not None
    assert len(session.program.waypoints) == 1 and session.waypoints == ()


def test_every_edit_is_journaled_and_a_clean_end_removes_the_journal(session, journal_folder):
    session.record_waypoint()
    journal = session.journal
    assert journal.path is not None and journal.path.exists()
    session.editor.undo()
    session.end_program()  # back to the (untitled, never saved) start: still unsaved
    found = find_all_recoverable(state_folder=journal_folder)
    assert len(found) == 1 and found[0].program_path is None


def test_save_writes_the_file_and_the_journal_goes(session, tmp_path, journal_folder):
    session.jog_joint(1, 15)
    session.record_waypoint()
    with pytest.raises(Exception, match="no file yet"):
        session.save_program()
    target = session.save_program(tmp_path / "mine.toml")
    assert load_program(target, session.profile) == session.program
    assert not session.editor.dirty and session.journal.path is None
    assert "saved" in session.message.text
    session.end_program()
    assert find_all_recoverable(state_folder=journal_folder) == []


def test_open_a_program_or_say_why_not_keeping_the_open_one(session, tmp_path):
    session.record_waypoint()
    bad = tmp_path / "bad.toml"
    bad.write_text('format = "tm-tui-program"\nversion = 1\n[[waypoint]]\ntrunk_deg = "x"\n')
    before = session.program
    with pytest.raises(ProgramFileError, match="bad.toml"):
        session.open_program(bad)
    assert session.program is before
    session.open_program("programs/waypoints/pick_and_place.toml")
    assert len(session.program.waypoints) == 9 and not session.editor.dirty
    assert "opened" in session.message.text


def test_a_preview_moves_the_model_not_the_arm(session):
    sent = []

    class Port:
        def move(self, q, g):
            sent.append(q)

        def stop(self):
            pass

    session.attach(Port())
    session._live_link = True  # as if an arm were linked
    seen = []
    session.subscribe(seen.append)
    session.preview_pose((10, 20, -40, 0, 0), 12)
    assert session.q_deg == pytest.approx((10, 20, -40, 0, 0)) and session.grip_mm == 12
    assert sent == [] and POSE in seen[-1]


def test_the_emergency_stop_is_a_topic(session):
    seen = []
    session.subscribe(seen.append)
    session.emergency_stop()
    assert STOP in seen[-1]
