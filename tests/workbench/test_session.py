"""The session model: jogging, targets and their status, branches, waypoints, live link."""

import math
import subprocess
import sys
from dataclasses import replace

import pytest

from tm_tui.workbench.session import (
    ACTUAL,
    GRIP,
    POSE,
    STEP_SIZES,
    TARGET,
    WAYPOINTS,
    ArmState,
    Connection,
    Session,
    TargetStatus,
)


@pytest.fixture
def session():
    return Session()


def test_the_whole_workbench_imports_without_textual():
    """The live session, its arm lane, controller, playback and message log are plain Python:
    every module of the package is imported, and neither Textual nor Rich comes with it."""
    code = (
        "import importlib, pkgutil, sys, tm_tui.workbench as w; "
        "names = [m.name for m in pkgutil.walk_packages(w.__path__, 'tm_tui.workbench.')]; "
        "[importlib.import_module(n) for n in names]; "
        "print(len(names), any(m.split('.')[0] in {'textual', 'rich'} for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    count, ui_toolkit = out.stdout.split()
    assert int(count) >= 5 and ui_toolkit == "False"


def test_starts_at_home_with_the_target_on_the_tip(session):
    assert session.q_deg == (0, 0, 0, 0, 0) and session.grip_mm == 0
    assert session.target.xyz == pytest.approx((452.1, 0, 195))
    assert session.target.ok and session.branch == "elbow up"


def test_joint_jog_moves_the_tip_and_notifies(session):
    seen = []
    session.subscribe(seen.append)
    assert session.jog_joint(1, 10.0)
    assert session.q_deg[1] == pytest.approx(10)
    assert seen == [frozenset({POSE, TARGET})]
    assert session.target.z > 195 and session.target.ok


def test_joint_jog_stops_at_the_limit_then_says_so(session):
    session.jog_joint(0, 85.0)
    assert session.jog_joint(0, 10.0)  # ends on the limit
    assert session.q_deg[0] == pytest.approx(90)
    assert not session.jog_joint(0, 0.5)
    assert session.target.status is TargetStatus.LIMIT
    assert "trunk" in session.target.reason and "90" in session.target.reason
    assert session.q_deg[0] == pytest.approx(90)


def test_axis_jog_follows_with_ik_and_keeps_orientation(session):
    session.set_target(300, 0, 150, -45, 0)
    for axis, delta in (("x", 10), ("y", -20), ("z", 5), ("pitch", 4), ("roll", 30)):
        assert session.jog_axis(axis, delta), session.target.reason
    p = session.pose
    assert (p.x, p.y, p.z) == pytest.approx((310, -20, 155), abs=1e-6)
    assert math.degrees(p.pitch) == pytest.approx(-41) and math.degrees(p.roll) == pytest.approx(30)


def test_unreachable_target_leaves_the_model_and_walks_back(session):
    session.set_target(440, 0, 195, 0, 0)
    q_before = session.q
    assert not session.jog_axis("x", 50)
    t = session.target
    assert t.status is TargetStatus.UNREACHABLE and "too far" in t.reason and t.x == 490
    assert session.q == q_before  # the arm stays at its last valid pose
    assert session.message.level == "warning"
    assert session.jog_axis("x", -50) and session.target.ok and session.message.text == ""


def test_collision_target_is_red_with_a_reason(session):
    q_before = session.q
    # IK reaches it, but the fingertips would touch the table (closer than its margin)
    assert not session.set_target(300, 0, 3, -90, 0)
    assert session.target.status is TargetStatus.COLLISION
    assert "table" in session.target.reason and session.target.status.style == "red"
    assert session.q == q_before and session.message.level == "error"


def test_below_the_table_is_unreachable(session):
    assert not session.set_target(300, 0, -20, -90, 0)
    assert session.target.status is TargetStatus.UNREACHABLE
    assert "below the table" in session.target.reason


def test_grip_jog_clamps(session):
    assert session.jog_joint(GRIP, 10)
    assert session.grip_mm == 10
    session.jog_joint(GRIP, 100)
    assert session.grip_mm == pytest.approx(76.2)
    assert not session.jog_joint(GRIP, 1)
    assert "open" in session.message.text


def test_click_in_each_view_sets_that_plane(session):
    session.set_target(300, 0, 150, -45, 0)
    assert session.set_target_in_view("top", 280, 60)
    assert session.target.xyz == pytest.approx((280, 60, 150))
    assert session.set_target_in_view("front", 260, 200)
    assert session.target.xyz == pytest.approx((260, 60, 200))
    h = session.q[0]
    assert session.set_target_in_view("lateral", 300, 100)
    assert session.target.xyz == pytest.approx((300 * math.cos(h), 300 * math.sin(h), 100))


def test_step_sizes_cycle(session):
    names = [session.step.name]
    for _ in STEP_SIZES:
        names.append(session.cycle_step().name)
    assert names == ["fine", "medium", "coarse", "fine"]
    assert [s.mm for s in STEP_SIZES] == [0.5, 2, 10]


def test_only_one_branch_reaches_with_the_teachmover_limits(session):
    session.set_target(300, 0, 300, 0, 0)
    assert session.branches() == ["elbow up"]
    assert session.cycle_branch() == "elbow up" and "only one" in session.message.text


def test_branch_switch_when_the_elbow_bends_both_ways():
    base = Session().profile
    joints = tuple(
        replace(j, min_deg=-149.0, max_deg=149.0) if j.name == "elbow" else j for j in base.joints
    )
    session = Session(replace(base, joints=joints))
    session.set_target(300, 0, 300, 0, 0)
    assert session.branches() == ["elbow up", "elbow down"]
    assert session.cycle_branch() == "elbow down"
    assert session.q_deg[2] > 0 and session.pose.xyz == pytest.approx((300, 0, 300), abs=1e-6)
    # jogging keeps the chosen branch
    assert session.jog_axis("x", 10) and session.branch == "elbow down"
    assert session.cycle_branch() == "elbow up" and session.q_deg[2] < 0


def test_record_waypoints_and_home(session):
    seen = []
    session.subscribe(seen.append)
    session.jog_joint(1, 20)
    wp = session.record_waypoint()
    assert wp.q_deg[1] == pytest.approx(20)
    session.home()
    session.record_waypoint()
    assert [w.q_deg[1] for w in session.waypoints] == [20, 0]
    assert any(WAYPOINTS in s for s in seen)


def test_live_link_needs_an_arm(session):
    assert not session.set_live_link(True)
    assert not session.live_link and "no arm" in session.message.text


class FakeArm:
    """Records what the session asks of the controller (the real one is tested end to end)."""

    def __init__(self):
        self.calls = []

    def move(self, q_deg, grip_mm):
        self.calls.append(("move", tuple(q_deg), grip_mm))

    def implement(self, q_deg, grip_mm):
        self.calls.append(("implement", tuple(q_deg), grip_mm))

    def read(self, adopt):
        self.calls.append(("read", adopt))

    def stop(self):
        self.calls.append(("stop",))


def test_live_link_sends_accepted_jogs_only_and_stop_turns_it_off(session):
    arm = FakeArm()
    session.attach(arm)
    session.set_connection(Connection("virtual", "/dev/pts/9", ArmState.IDLE))
    assert session.set_live_link(True)
    session.jog_joint(1, 5)
    session.set_target(900, 0, 100)  # refused: nothing sent
    moves = [c for c in arm.calls if c[0] == "move"]
    assert len(moves) == 2 and moves[-1][1][1] == pytest.approx(5)
    session.emergency_stop()
    assert not session.live_link and arm.calls[-1] == ("stop",)
    session.jog_joint(1, 5)
    assert len([c for c in arm.calls if c[0] == "move"]) == 2


def test_ghost_and_adopt(session):
    seen = []
    session.subscribe(seen.append)
    session.set_actual((10, 20, -30, 0, 0), 5)
    assert ACTUAL in seen[-1] and session.ghost_differs
    assert session.adopt_actual()
    assert session.q_deg == pytest.approx((10, 20, -30, 0, 0)) and session.grip_mm == 5
    assert not session.ghost_differs


def test_disconnect_drops_live_link(session):
    session.attach(FakeArm())
    session.set_connection(Connection("port", "/dev/ttyUSB0", ArmState.IDLE))
    session.set_live_link(True)
    session.set_connection(Connection("port", "/dev/ttyUSB0", ArmState.ERROR, "unplugged"))
    assert not session.live_link


# --- typed targets -------------------------------------------------------------------------


def test_typed_cartesian_target_keeps_what_is_not_typed(session):
    assert session.set_target(300, 20, 150, -45, 10)
    assert session.go_to_typed("z=100 pitch=-90 grip=25"), session.target.reason
    p = session.pose
    assert (p.x, p.y, p.z) == pytest.approx((300, 20, 100), abs=1e-6)
    assert math.degrees(p.pitch) == pytest.approx(-90) and math.degrees(p.roll) == pytest.approx(10)
    assert session.grip_mm == 25 and session.target.ok


def test_typed_joint_target_keeps_the_other_joints(session):
    session.jog_joint(0, 20.0)
    assert session.go_to_typed("q2=30 q3=-60 grip=25"), session.target.reason
    assert session.q_deg == pytest.approx((20, 30, -60, 0, 0)) and session.grip_mm == 25


def test_typed_unreachable_target_says_what_a_jog_says():
    jogged, typed = Session(), Session()
    jogged.set_target(440, 0, 195, 0, 0)
    jogged.jog_axis("x", 50)
    q_before = typed.q
    assert not typed.go_to_typed("x=490 y=0 z=195 pitch=0")
    assert typed.target.status is TargetStatus.UNREACHABLE
    assert typed.target.reason == jogged.target.reason and "too far" in typed.target.reason
    assert typed.q == q_before and typed.message.level == "warning"


def test_typed_colliding_target_is_red(session):
    q_before = session.q
    assert not session.go_to_typed("x=300 y=0 z=3 pitch=-90")
    assert session.target.status is TargetStatus.COLLISION and "table" in session.target.reason
    assert session.q == q_before and session.message.level == "error"


def test_a_typed_cartesian_target_is_checked_with_the_typed_grip():
    from tm_tui.core.safety import check_pose

    grips = []

    def check(profile, q_deg, grip_mm):
        grips.append(grip_mm)
        return check_pose(profile, q_deg, grip_mm)

    session = Session(check=check)
    assert session.go_to_typed("x=300 z=100 pitch=-90 grip=30")
    assert grips and set(grips) == {30}  # never the old grip (0) for the new pose


def test_typed_values_out_of_range_are_refused_with_the_range(session):
    assert not session.go_to_typed("q2=150")
    assert session.target.status is TargetStatus.LIMIT
    assert "shoulder would be 150.0 deg, outside its range -35..144" in session.target.reason
    assert not session.go_to_typed("grip=100")
    assert session.target.status is TargetStatus.LIMIT and "76.2" in session.target.reason
    assert session.q_deg == (0, 0, 0, 0, 0) and session.grip_mm == 0


def test_a_typed_line_that_cannot_be_read_changes_nothing(session):
    before = session.target
    assert not session.go_to_typed("x=300 q2=30")
    assert session.target == before and session.q_deg == (0, 0, 0, 0, 0)
    assert "x" in session.message.text and "q2" in session.message.text


def test_a_joint_jog_into_the_table_is_a_red_collision_not_a_limit(session):
    # the shoulder's lowest angle is inside its range, but the straight arm meets the table
    session.set_joints((0, -20, 0, 0, 0), 0)
    q_before = session.q
    assert not session.jog_joint(1, -10.0)
    t = session.target
    assert t.status is TargetStatus.COLLISION and t.status.style == "red"
    assert "table" in t.reason and session.q == q_before


def test_a_target_only_a_joint_limit_forbids_is_a_limit_not_unreachable(session):
    # the arm reaches the point, but only with the roll past its range
    assert not session.set_target(300, 0, 150, 0, 400)
    t = session.target
    assert t.status is TargetStatus.LIMIT and t.status.style == "yellow"
    assert "roll" in t.reason


def test_a_ghost_shows_when_only_the_grip_differs(session):
    # the arm stands where the model does but its gripper is open wider
    session.set_actual(session.q_deg, session.grip_mm + 10)
    assert session.ghost_differs
    session.set_actual(session.q_deg, session.grip_mm + 0.2)  # within a half-step or so
    assert not session.ghost_differs
