"""Editing a program: every operation, its guards, undo/redo, and grid edits both ways."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.arm import default_profile
from tm_tui.core.errors import UnreachableError
from tm_tui.core.program import (
    Program,
    ProgramEditError,
    ProgramEditor,
    Waypoint,
    WaypointError,
    load_program,
    pose_of,
)
from tm_tui.core.teachmover import TeachMover

PROFILE = default_profile()
ARM = TeachMover(PROFILE)
A = Waypoint((10, 20, -30, 5, 0), 12.5, 140, "a")
B = Waypoint((-20, 40, -80, -30, 90), 30.0, None, "b")
C = Waypoint((0, 30, -60, 30, 0), 5.0, 200, "c")


def editor(*rows):
    prog = Program("t", PROFILE.name, 190, (Waypoint.home(), *rows))
    return ProgramEditor(prog, PROFILE)


def notes(ed):
    return [w.note for w in ed.program.waypoints]


def test_add_insert_delete_duplicate_and_move():
    ed = editor()
    ed.add(A)
    ed.add(B)
    assert notes(ed) == ["home", "a", "b"]
    change = ed.insert(1, C)
    assert notes(ed) == ["home", "c", "a", "b"] and change.row == 1
    ed.duplicate(2)
    assert notes(ed) == ["home", "c", "a", "a", "b"]
    ed.delete(3)
    assert notes(ed) == ["home", "c", "a", "b"]
    ch = ed.move_down(1)
    assert (
        notes(ed) == ["home", "a", "c", "b"] and ch.row == 2 and ch.label == "move waypoint 2 down"
    )
    ed.move_up(3)
    assert notes(ed) == ["home", "a", "b", "c"]


@pytest.mark.parametrize(
    "op, message",
    [
        (lambda ed: ed.delete(0), "waypoint 1 is home"),
        (lambda ed: ed.insert(0, A), "waypoint 1 is home"),
        (lambda ed: ed.move_up(1), "above home"),
        (lambda ed: ed.move_down(0), "waypoint 1 is home"),
        (lambda ed: ed.move_down(2), "below the last"),
        (lambda ed: ed.delete(7), "there is no waypoint 8"),
        (lambda ed: ed.set_joint(0, "trunk", 10), "waypoint 1 must be home"),
        (lambda ed: ed.set_joint(1, "elbow", 5), r"elbow 5 deg is outside its range -149\.\.0"),
        (lambda ed: ed.set_grip(1, 80), "grip opening 80 mm"),
        (lambda ed: ed.set_speed(1, 241), "speed 241 is outside"),
        (lambda ed: ed.set_note(1, "two\nlines"), "one line"),
        (lambda ed: ed.set_default_speed(-1), "default speed -1"),
        (lambda ed: ed.set_pose(0, ARM, z=100), "waypoint 1 is home"),
    ],
)
def test_edits_the_program_cannot_take_change_nothing(op, message):
    ed = editor(A, B)
    before, history = ed.program, ed.undo_label
    with pytest.raises(ProgramEditError, match=message):
        op(ed)
    assert ed.program == before and ed.undo_label == history


def test_home_keeps_its_place_but_takes_a_speed_and_a_note():
    ed = editor(A)
    ed.set_speed(0, 140)
    ed.set_note(0, "park")
    assert ed.program.waypoints[0] == Waypoint.home(140, "park")


def test_undo_and_redo_every_edit_exactly():
    ed = editor()
    states = [ed.program]
    for op in (
        lambda: ed.add(A),
        lambda: ed.add(B),
        lambda: ed.set_joint(1, "shoulder", 33.3),
        lambda: ed.set_grip(2, 7),
        lambda: ed.set_speed(2, 100),
        lambda: ed.set_speed(2, None),
        lambda: ed.set_note(1, "renamed"),
        lambda: ed.move_down(1),
        lambda: ed.duplicate(1),
        lambda: ed.delete(3),
        lambda: ed.set_pose(1, ARM, z=120.0),
        lambda: ed.rename("better"),
        lambda: ed.set_default_speed(150),
        lambda: ed.set_description("what it does"),
    ):
        assert op() is not None
        states.append(ed.program)
    for expected in reversed(states[:-1]):
        ed.undo()
        assert ed.program == expected
    assert not ed.can_undo and ed.undo() is None
    for expected in states[1:]:
        ed.redo()
        assert ed.program == expected
    assert not ed.can_redo


def test_a_new_edit_after_undo_drops_the_redo_history():
    ed = editor(A)
    ed.set_grip(1, 20)
    ed.undo()
    assert ed.redo_label == "set waypoint 2 grip to 20 mm"
    ed.set_grip(1, 21)
    assert not ed.can_redo and ed.undo_label == "set waypoint 2 grip to 21 mm"


def test_an_edit_that_changes_nothing_is_not_an_undo_step():
    ed = editor(A)
    assert ed.set_joint(1, "trunk", 10.0) is None and not ed.can_undo


def test_undo_rows_tell_the_grid_where_to_put_the_cursor():
    ed = editor(A, B, C)
    ch = ed.delete(2)
    assert ch.row == 2 and ch.undo_row == 2
    ch = ed.delete(2)  # the last row: the cursor moves up
    assert ch.row == 1
    assert ed.undo().undo_row == 2


def test_dirty_follows_the_saved_state_through_undo(tmp_path):
    path = tmp_path / "p.toml"
    ed = editor(A)
    assert ed.dirty  # never saved
    ed.save(path)
    assert not ed.dirty and load_program(path, PROFILE) == ed.program
    ed.set_grip(1, 3)
    assert ed.dirty
    ed.undo()
    assert not ed.dirty
    ed.redo()
    reopened = ProgramEditor.open(path, PROFILE)
    assert not reopened.dirty and reopened.path == path


def test_save_without_a_path_says_what_to_do():
    with pytest.raises(ProgramEditError, match="give a path"):
        editor().save()


def test_listeners_hear_every_change():
    ed = editor(A)
    heard = []
    stop = ed.subscribe(lambda kind, change, prog: heard.append((kind, len(prog))))
    ed.add(B)
    ed.undo()
    ed.redo()
    stop()
    ed.add(C)
    assert heard == [("edit", 3), ("undo", 2), ("redo", 3)]


# --- grid edits in both directions ---------------------------------------------------------------


def test_a_joint_cell_moves_the_derived_pose():
    ed = editor(A)
    before = pose_of(ed.program.waypoints[1], ARM)
    ed.set_cell(1, "shoulder", 30.0)
    after = pose_of(ed.program.waypoints[1], ARM)
    q = [math.radians(v) for v in (10, 30, -30, 5, 0)]
    assert after[:3] == pytest.approx(ARM.tip(q))
    assert after[3] == pytest.approx(before[3] + 10)  # pitch to ground = q2 + q3 + q4


@pytest.mark.parametrize(
    "column, value, index",
    [
        ("x", 300.0, 0),
        ("y", 50.0, 1),
        ("z", 120.0, 2),
        ("ground_pitch", -45.0, 3),
        ("tip_roll", 45.0, 4),
    ],
)
def test_a_cartesian_cell_moves_the_joints_by_ik(column, value, index):
    d = Waypoint((10, 40, -90, 0, 0), 12.5, 140, "d")  # tip about 310 mm out, 100 mm up
    ed = editor(d)
    before = pose_of(ed.program.waypoints[1], ARM)
    ed.set_cell(1, column, value, arm=ARM)
    wp = ed.program.waypoints[1]
    after = pose_of(wp, ARM)
    expected = list(before)
    expected[index] = value
    assert after == pytest.approx(expected, abs=2e-3)  # joints kept to 1e-4 deg
    assert wp.grip_mm == d.grip_mm and wp.speed == d.speed and wp.note == d.note
    # the solution nearest the old joints: not the one reaching back over the shoulder
    assert abs(wp.q_deg[0] - d.q_deg[0]) < 10


def test_an_unreachable_cartesian_cell_says_why_and_changes_nothing():
    ed = editor(A)
    before = ed.program
    with pytest.raises(UnreachableError, match="too far"):
        ed.set_cell(1, "x", 900.0, arm=ARM)
    with pytest.raises(UnreachableError, match="below the table"):
        ed.set_cell(1, "z", -10.0, arm=ARM)
    assert ed.program == before and ed.undo_label is None


def test_unknown_column_is_an_error():
    with pytest.raises(ValueError, match="no grid column"):
        editor(A).set_cell(1, "colour", 1)


def test_set_position_keeps_speed_and_note():
    ed = editor(A)
    ed.set_position(1, (5, 10, -20, 0, 0), 8.0)
    wp = ed.program.waypoints[1]
    assert wp.q_deg == (5, 10, -20, 0, 0) and wp.grip_mm == 8 and wp.speed == 140


def test_history_is_bounded():
    ed = ProgramEditor(Program.new(PROFILE), PROFILE, max_undo=5)
    for i in range(10):
        ed.add(Waypoint((i, 0, 0, 0, 0), 0))
    undone = 0
    while ed.undo():
        undone += 1
    assert undone == 5 and len(ed) == 6


OPS = st.lists(
    st.tuples(
        st.sampled_from(["add", "insert", "delete", "duplicate", "up", "down", "joint", "speed"]),
        st.integers(0, 8),
        st.floats(-30, 0),
    ),
    max_size=25,
)


@given(OPS)
def test_any_edit_sequence_undoes_to_the_start_and_redoes_to_the_end(ops):
    ed = editor(A)
    start = ed.program
    for op, i, v in ops:
        n = len(ed)
        try:
            if op == "add":
                ed.add(Waypoint((v, 0, v, 0, 0), 1.0))
            elif op == "insert":
                ed.insert(i % (n + 1), B)
            elif op == "delete":
                ed.delete(i % n)
            elif op == "duplicate":
                ed.duplicate(i % n)
            elif op == "up":
                ed.move_up(i % n)
            elif op == "down":
                ed.move_down(i % n)
            elif op == "joint":
                ed.set_joint(i % n, "elbow", v)
            else:
                ed.set_speed(i % n, None if i % 3 == 0 else 100 + i)
        except ProgramEditError:
            pass
        assert ed.program.waypoints[0].is_home
    end = ed.program
    while ed.undo():
        pass
    assert ed.program == start
    while ed.redo():
        pass
    assert ed.program == end


def test_waypoint_error_carries_number_and_key():
    ed = editor(A)
    with pytest.raises(WaypointError) as e:
        ed.set_joint(1, "pitch", 95)
    assert (e.value.number, e.value.key) == (2, "pitch_deg")
