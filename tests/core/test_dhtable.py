"""The editable D-H table behind D-H Assist: edits, refusals, modes, limits, undo, files."""

import math

import numpy as np
import pytest

from tm_tui.core.dhfile import loads_dh
from tm_tui.core.dhtable import BUILD, MAX_FRAMES, MOVE, DHEditError, DHRow, DHTable
from tm_tui.core.presets import load_preset, preset_keys

TABLE_4_1 = [  # d, theta, a, alpha of the TeachMover (report, Table 4.1)
    ("195", "0", "0", "90"),
    ("0", "0", "177.8", "0"),
    ("0", "0", "177.8", "0"),
    ("0", "90", "0", "90"),
    ("96.5", "0", "0", "0"),
]


def snapshot(t):
    return (t.rows, t.q, t.convention, t.name, t.n, t.revision)


def test_rebuilding_the_teachmover_from_an_empty_table():
    t = DHTable.empty(5)
    assert t.tip == (0, 0, 0)
    for i, row in enumerate(TABLE_4_1):
        for column, text in zip(("d", "theta", "a", "alpha"), row, strict=True):
            t.set_cell(i, column, text)
    np.testing.assert_allclose(t.tip, (452.1, 0, 195), atol=1e-9)
    ref = load_preset("teachmover")
    for q in np.random.default_rng(1).uniform(-1, 1, (5, 5)):
        t.set_mode(MOVE)
        for i, v in enumerate(np.degrees(q)):
            t.set_q(i, v)
        np.testing.assert_allclose(t.frames(), ref.fkine_all(q), atol=1e-9)


@pytest.mark.parametrize(
    ("column", "text", "why"),
    [
        ("a", "abc", "must be a number in mm"),
        ("a", "", "must be a number"),
        ("a", "nan", "must be a number"),
        ("d", "1e9", "within ±10000 mm"),
        ("alpha", "400", "within ±360 deg"),
        ("a", "2 rad", "'2 rad' is an angle"),
        ("theta", "5 mm", "is a length"),
        ("q", "10", "switch to Move mode"),
        ("joint", "ball", r"revolute \(R\) or prismatic \(P\)"),
        ("q_min", "200", "must not be above the upper limit"),
        ("name", "two\nlines", "one line"),
        ("name", "tab\there", "without control characters"),  # its file could not hold it
    ],
)
def test_invalid_input_is_refused_and_changes_nothing(column, text, why):
    t = DHTable.from_chain(load_preset("teachmover"))
    before = snapshot(t)
    with pytest.raises(DHEditError, match=why):
        t.set_cell(1, column, text)
    assert snapshot(t) == before and not t.can_undo


def test_units_convert_on_entry():
    t = DHTable.empty(2)
    t.set_cell(0, "a", "7 in")
    t.set_cell(0, "d", "1.5 cm")
    t.set_cell(1, "alpha", f"{math.pi / 2} rad")
    t.set_cell(1, "theta", "-30°")
    assert (t.rows[0].a, t.rows[0].d, t.rows[1].alpha, t.rows[1].theta) == (177.8, 15, 90, -30)


def test_prismatic_joint_must_have_finite_limits():
    t = DHTable.empty(3)
    msg = t.toggle_joint(1)
    assert "prismatic" in msg and t.rows[1].limits == (0, 200) and t.rows[1].unit == "mm"
    before = snapshot(t)
    with pytest.raises(DHEditError, match="finite limits"):
        t.set_cell(1, "q_max", "none")
    assert snapshot(t) == before
    t.set_cell(0, "q_min", "none")  # a revolute joint may turn freely
    assert t.rows[0].limits is None and t.cell_text(0, "q_max") == "none"


def test_move_mode_locks_the_structure_and_moves_only_the_joint_variable():
    t = DHTable.from_chain(load_preset("teachmover"))
    t.set_mode(MOVE)
    before = snapshot(t)
    for action in (
        lambda: t.set_cell(0, "d", "10"),
        lambda: t.set_frame_count(3),
        lambda: t.toggle_joint(0),
        lambda: t.set_convention("modified"),
        lambda: t.nudge("alpha", +1),
    ):
        with pytest.raises(DHEditError, match="Build mode"):
            action()
    assert snapshot(t) == before
    t.set_active(1)
    t.nudge("theta", +1, coarse=True)  # theta of a revolute joint: moves q, not the structure
    assert t.q[1] == 15 and t.rows[1].theta == 0
    shoulder_up = t.T(1)
    assert shoulder_up[2, 3] > 195  # the upper arm tilts up: the elbow rises


def test_nudges_stop_at_the_limits():
    t = DHTable.from_chain(load_preset("teachmover"))
    t.set_mode(MOVE)
    t.set_active(2)  # the elbow: -149..0 deg
    with pytest.raises(DHEditError, match="upper limit, 0 deg"):
        t.nudge("q", +1)
    for _ in range(9):
        t.nudge("q", -1, coarse=True)
    assert t.q[2] == -135
    assert "stopped at its limit" in t.nudge("q", -1, coarse=True)
    assert t.q[2] == -149
    with pytest.raises(DHEditError, match="outside its range -149..0 deg"):
        t.set_cell(2, "q", "-150")


def test_build_mode_nudges_fine_and_coarse():
    t = DHTable.empty(1)
    t.nudge("a", +1)
    t.nudge("a", +1, coarse=True)
    t.nudge("alpha", -1, coarse=True)
    assert (t.rows[0].a, t.rows[0].alpha) == (11, -15)
    assert t.tip == pytest.approx((11, 0, 0))
    t.nudge("joint", +1)
    assert t.rows[0].joint == "prismatic"


def test_narrowing_limits_pulls_the_joint_inside():
    t = DHTable.empty(1)
    t.set_mode(MOVE)
    t.set_q(0, 120)
    t.set_mode(BUILD)
    msg = t.set_cell(0, "q_max", "90")
    assert t.q == (90,) and "moved to 90" in msg


def test_frame_count_grows_shrinks_and_restores_cut_frames():
    t = DHTable.from_chain(load_preset("teachmover"))
    t.set_active(4)
    t.set_frame_count(3)
    assert t.n == 3 and t.active == 2
    t.set_frame_count(6)
    assert t.rows[3].name == "pitch" and t.rows[4].name == "roll" and t.rows[5] == DHRow()
    t.set_frame_count(12)
    assert t.n == 12 and len(t.frames()) == 13
    for bad in (0, MAX_FRAMES + 1):
        with pytest.raises(DHEditError, match=f"1 to {MAX_FRAMES}"):
            t.set_frame_count(bad)


def test_convention_switch_changes_the_matrices():
    t = DHTable.empty(2)
    t.set_cell(0, "a", "100")
    t.set_cell(1, "alpha", "90")
    t.set_cell(1, "d", "50")
    standard = t.tip
    t.set_convention("modified")
    assert t.chain.convention == "modified"
    # standard: frame 2 slides d along z1, then twists; Craig: frame 2 twists about x1 first,
    # so the same d = 50 runs along the twisted z2 = -y
    np.testing.assert_allclose(standard, (100, 0, 50), atol=1e-9)
    np.testing.assert_allclose(t.tip, (100, -50, 0), atol=1e-9)
    np.testing.assert_allclose(t.A(0), t.chain.A(0, 0), atol=0)


def test_undo_and_redo():
    t = DHTable.empty(2)
    t.set_cell(0, "a", "100")
    for _ in range(5):
        t.nudge("a", +1)  # one run of nudges is one undo step
    t.set_cell(1, "name", "wrist")
    t.undo()
    assert t.rows[1].name == "" and t.rows[0].a == 105
    t.undo()
    assert t.rows[0].a == 100
    t.redo()
    assert t.rows[0].a == 105
    t.undo()
    t.undo()
    assert t.rows[0].a == 0
    with pytest.raises(DHEditError, match="nothing to undo"):
        t.undo()


def test_step_through_frames_end_at_the_active_frame():
    t = DHTable.from_chain(load_preset("puma560"))
    t.set_active(2)
    stages = t.step_through()
    assert len(stages) == 4
    np.testing.assert_allclose(stages[-1].world, t.T(2), atol=1e-9)
    np.testing.assert_allclose(
        stages[0].world[:3, 3], t.T(1)[:3, 3], atol=1e-9
    )  # Rz keeps the origin


@pytest.mark.parametrize("key", preset_keys())
def test_save_and_reload_is_identical(key, tmp_path):
    t = DHTable.from_chain(load_preset(key))
    t.set_cell(0, "a", "12.3")
    t.set_cell(0, "q_min", "-33.3")
    t.set_name("my arm")
    path = tmp_path / "arm.toml"
    t.save(path)
    back = DHTable.load(path)
    assert back.rows == t.rows and back.name == "my arm" and back.convention == t.convention
    again = tmp_path / "again.toml"
    back.save(again)
    assert again.read_text() == path.read_text()


def test_presets_start_inside_their_limits():
    stanford = DHTable.from_chain(load_preset("stanford"))
    assert stanford.q[2] == 304.8  # q = 0 is outside the boom's range
    assert stanford.chain.within_limits(stanford.q_chain)


def test_loading_another_arm_is_undoable():
    t = DHTable.empty(3)
    t.replace_with(loads_dh('format = "tm-tui-dh"\nversion = 1\n[[link]]\na_mm = 5\n'))
    assert t.n == 1 and t.rows[0].a == 5
    t.undo()
    assert t.n == 3


def test_typing_the_value_already_there_is_no_edit():
    t = DHTable.from_chain(load_preset("teachmover"))
    before = snapshot(t)
    t.set_cell(1, "a", "177.8")
    t.set_cell(1, "name", "shoulder")
    assert snapshot(t) == before and not t.can_undo


def test_undo_in_move_mode_moves_joints_but_keeps_the_structure():
    t = DHTable.empty(2)
    t.set_cell(0, "a", "100")
    t.set_mode(MOVE)
    t.set_q(0, 30)
    t.undo()  # the joint move: allowed
    assert t.q == (0, 0)
    with pytest.raises(DHEditError, match="switch to Build mode to undo"):
        t.undo()
    assert t.rows[0].a == 100
    t.set_mode(BUILD)
    t.undo()
    assert t.rows[0].a == 0
