"""Safety along a move and over a whole waypoint program.

A move is checked as the arm makes it (all motors linearly in half-step space), from the counters
where the arm stands; a program is checked waypoint by waypoint and move by move from home.
"""

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from tm_tui.core.arm import default_profile
from tm_tui.core.errors import CollisionError, JointLimitError, StepRangeError
from tm_tui.core.safety import (
    check_move,
    check_pose,
    check_program,
    check_segment,
    check_steps,
    collision_capsules,
)
from tm_tui.core.steps import joints_from_steps, steps_float_batch, steps_from_joints
from tm_tui.core.teachmover import TeachMover

P = default_profile()
C = P.collision
ARM = TeachMover(P)
FLOOR = C.table_z_mm + C.table_margin_mm
L2 = P.geometry.wrist_to_tip_mm
HOME = (0.0, 0.0, 0.0, 0.0, 0.0)


def hand_at(wrist_r, wrist_z, pitch_deg, roll_deg=0.0):
    """Joints (deg) with the wrist at (wrist_r, 0, wrist_z) and the hand at pitch_deg to ground."""
    p = math.radians(pitch_deg)
    tip = (wrist_r + L2 * math.cos(p), wrist_z + L2 * math.sin(p))
    return ARM.ik(tip[0], 0.0, tip[1], p, math.radians(roll_deg))[0].q_deg


def hand_down(r, tip_z):
    return hand_at(r, tip_z + L2, -90.0)


# --- along a move --------------------------------------------------------------------------------

WRIST_Z = 90.0


def test_a_move_whose_ends_are_safe_can_dip_below_the_table():
    # the wrist stays put while the hand swings from 45 deg down-forward to 45 deg down-back:
    # halfway it points straight down, its tip 6.5 mm below the table
    start, end = hand_at(250, WRIST_Z, -45), hand_at(250, WRIST_Z, -135)
    assert check_pose(P, start, 0) and check_pose(P, end, 0)
    r = check_segment(P, start, 0.0, end, 0.0)
    assert r.kind == "collision" and r.parts[1] == "table"
    assert (
        r.message == "the fingers would go 6.5 mm below the table 18% of the way through the move"
    )
    assert r.depth_mm == pytest.approx(FLOOR - (WRIST_Z - L2), abs=1e-6)
    # contact begins when the fingers' rounded ends reach the margin:
    # wrist z + (L2 - rf) sin(phi) - rf = floor, with phi linear from -45 to -135 deg
    rf = C.finger_radius_mm
    phi = math.degrees(math.asin((FLOOR + rf - WRIST_Z) / (L2 - rf)))
    assert r.fraction == pytest.approx((phi + 45) / -90, abs=1e-4)
    # the reported pose is that point of the move, and touches there
    expected = np.add(start, r.fraction * np.subtract(end, start))
    np.testing.assert_allclose(r.q_deg, expected, atol=1e-6)
    assert check_pose(P, r.q_deg, 0).clearance_mm == pytest.approx(0, abs=0.01)


def test_the_same_dip_higher_up_is_safe_and_reports_its_closest_approach():
    start, end = hand_at(250, 130, -45), hand_at(250, 130, -135)
    r = check_segment(P, start, 0.0, end, 0.0)
    assert r.kind == "ok" and r.closest[1] == "table"
    assert r.clearance_mm == pytest.approx(130 - L2 - FLOOR, abs=0.05)  # straight down
    assert r.fraction is None and r.samples > 10


def test_opening_the_gripper_swings_a_finger_into_the_upper_arm():
    # rolled -90 the fingers open in the arm's plane; the left one meets the upper arm
    q = (0, 140, -141, -90, -90)
    r = check_segment(P, q, 0.0, q, 76.2)
    assert r.kind == "collision" and r.parts == ("left finger", "upper arm")
    grip_at_contact = 76.2 * r.fraction
    assert r.grip_mm == pytest.approx(grip_at_contact, abs=1e-6)
    assert check_pose(P, q, grip_at_contact - 0.05) and not check_pose(P, q, grip_at_contact + 0.05)


def test_a_move_ending_just_inside_the_table_margin_is_refused():
    # the hand comes straight down and stops 0.3 mm inside the margin: only the last sample
    # of the path is inside it, so a check that skips that sample calls the move safe
    start, end = hand_down(250, 60.0), hand_down(250, FLOOR - 0.3)
    assert check_pose(P, start, 0.0)
    r = check_segment(P, start, 0.0, end, 0.0)
    assert r.kind == "collision" and r.parts[1] == "table"
    assert r.depth_mm == pytest.approx(0.3, abs=1e-6) and r.fraction > 0.9
    assert "within 4.7 mm of the table" in r.message


def test_an_open_hand_rolling_near_the_table_dips_a_finger_under_it():
    # forearm straight down, hand horizontal and open: at roll 0 and 180 the fingers are side
    # by side, at roll 90 one hangs 38 mm lower. Only the roll moves, so the path's samples
    # must be counted from the roll (else the move is its two ends, both safe)
    q0, q1 = (0, 3.26, -93.26, 90, 0), (0, 3.26, -93.26, 90, 180)
    dip = check_pose(P, (0, 3.26, -93.26, 90, 90), 76.2).clearance_mm
    # a table set so that at roll 90 the lower finger is 2 mm under its surface
    low = replace(P, collision=replace(C, table_z_mm=C.table_z_mm + dip + C.table_margin_mm + 2))
    assert check_pose(low, q0, 76.2) and check_pose(low, q1, 76.2)
    assert check_pose(low, (0, 3.26, -93.26, 90, 90), 76.2).message.endswith(
        "finger would go 2.0 mm below the table"
    )
    r = check_segment(low, q0, 76.2, q1, 76.2)
    assert r.kind == "collision" and r.parts[1] == "table" and "finger" in r.parts[0]
    assert 0 < r.fraction < 0.5 and r.samples > 10


def test_the_limits_of_both_ends_come_first():
    r = check_segment(P, HOME, 0, (0, 150, 0, 0, 0), 0)
    assert r.kind == "limit" and r.fraction == 1.0 and r.parts == ("shoulder",)
    assert r.message.startswith("the target is out of range: shoulder would be 150.00 deg")
    r = check_segment(P, (0, 0, 0, 0, 0), 80.0, HOME, 0)
    assert r.kind == "limit" and r.fraction == 0.0 and r.message.startswith("the start")


def test_samples_are_dense_enough_that_nothing_jumps_more_than_the_path_step():
    start = (-90.0, -20.0, 0.0, 45.0, -360.0)
    end = (90.0, 137.0, -132.0, -54.0, 360.0)
    r = check_segment(P, start, 0.0, end, 76.2)
    assert r.kind == "ok"
    n = r.samples
    # the motors' straight line, sampled as the check does, drawn with the trunk held still
    # (no distance depends on it: table and column are round about the trunk axis)
    S = steps_float_batch(P, np.array([start, end]), np.array([0.0, 76.2]))
    points = []
    for t in np.linspace(0, 1, n):
        q, g = joints_from_steps(P, S[0] + t * (S[1] - S[0]))
        caps = collision_capsules(P, (0.0, *q[1:]), g)
        points.append([p for c in caps for p in (c.p0, c.p1)])
    jumps = np.linalg.norm(np.diff(np.array(points), axis=0), axis=2)
    assert jumps.max() <= C.path_step_mm
    assert jumps.max() > C.path_step_mm / 4  # and not wastefully dense
    finer = replace(P, collision=replace(C, path_step_mm=C.path_step_mm / 2))
    assert check_segment(finer, start, 0.0, end, 76.2).samples == pytest.approx(2 * n, rel=0.01)


def test_opening_the_gripper_alone_is_sampled_as_densely():
    # only the grip changes: the fingers still must not jump more than the path step
    q = (0.0, 30.0, -60.0, 0.0, 0.0)
    r = check_segment(P, q, 0.0, q, 76.2)
    assert r.kind == "ok"
    S = steps_float_batch(P, np.array([q, q]), np.array([0.0, 76.2]))
    points = []
    for t in np.linspace(0, 1, r.samples):
        qq, g = joints_from_steps(P, S[0] + t * (S[1] - S[0]))
        points.append([p for c in collision_capsules(P, qq, g) for p in (c.p0, c.p1)])
    jumps = np.linalg.norm(np.diff(np.array(points), axis=0), axis=2)
    assert jumps.max() <= C.path_step_mm


def test_a_trunk_swing_changes_no_distance():
    a, b = (-90.0, 20.0, -60.0, -30.0, 0.0), (90.0, 20.0, -60.0, -30.0, 0.0)
    r = check_segment(P, a, 10.0, b, 10.0)
    assert r and r.samples == 2
    assert r.clearance_mm == pytest.approx(check_pose(P, a, 10.0).clearance_mm)


# --- from the arm's counters (what the protocol layer calls) -------------------------------------


def test_check_move_passes_a_safe_move_and_raises_on_a_collision():
    a, b = hand_down(250, 40.0), hand_down(150, 40.0)
    assert check_move(P, steps_from_joints(P, a, 0), steps_from_joints(P, b, 0)) is None
    start = steps_from_joints(P, hand_at(250, WRIST_Z, -45), 0)
    end = steps_from_joints(P, hand_at(250, WRIST_Z, -135), 0)
    with pytest.raises(CollisionError, match="below the table 18% of the way") as info:
        check_move(P, start, end)
    assert info.value.result.parts[1] == "table"
    assert 0.17 < info.value.result.fraction < 0.18


def test_check_move_refuses_targets_out_of_range():
    target = steps_from_joints(P, (0, 150, -90, 0, 0), 0, check=False)
    with pytest.raises(JointLimitError) as info:
        check_move(P, steps_from_joints(P, HOME, 0), target)
    assert info.value.joint == "shoulder" and "the target is out of range" in str(info.value)
    # an arm standing past a limit (jogged there with the pendant) may be brought back in
    beyond = steps_from_joints(P, (0, 145, -90, 0, 0), 0, check=False)
    check_move(P, beyond, steps_from_joints(P, (0, 140, -90, 0, 0), 0))
    with pytest.raises(JointLimitError, match="the start is out of range: shoulder"):
        check_move(P, beyond, steps_from_joints(P, (0, 140, -90, 0, 0), 0), from_actual=False)
    with pytest.raises(StepRangeError, match="32767"):
        check_move(P, (0,) * 6, (0, 0, 0, 0, 0, 40000))
    with pytest.raises(ValueError, match="six motor counts"):
        check_move(P, (0,) * 6, (0,) * 5)


def test_a_target_rounded_onto_a_limit_is_not_refused():
    # whole half-steps can read back a little past the limit the target was set on
    target, over = None, 0.0
    for shoulder in np.linspace(10, 40, 61):
        q = (0.0, float(shoulder), -30.0, 90.0, 0.0)
        back, _ = joints_from_steps(P, steps_from_joints(P, q, 0))
        if back[3] - 90.0 > over:
            target, over = q, back[3] - 90.0
    assert over > 0.01  # a naive check would refuse it
    assert check_pose(P, target, 0)
    check_move(P, steps_from_joints(P, HOME, 0), steps_from_joints(P, target, 0))


def test_an_arm_already_in_the_margin_may_move_out_but_not_deeper():
    # jogged with the pendant until the fingertips are 2 mm above the table
    stuck = hand_down(250, 2.0)
    assert check_pose(P, stuck, 0).kind == "collision"
    here = steps_from_joints(P, stuck, 0)
    already = -check_pose(P, *joints_from_steps(P, here)).clearance_mm  # counters are whole
    up = check_steps(P, here, steps_from_joints(P, hand_down(250, 30.0), 0))
    assert (
        up.kind == "ok"
        and up.message
        == (
            f"safe: the fingers start {already:.1f} mm into the table margin, "
            "and this move does not take it deeper"
        )
        and "does not take it deeper" in up.message
    )
    swing = list(stuck)
    swing[0] = 40.0  # the trunk turns: the fingertips stay 2 mm above the table
    assert check_steps(P, here, steps_from_joints(P, swing, 0))
    down = check_steps(P, here, steps_from_joints(P, hand_down(250, 1.0), 0))
    assert down.kind == "collision" and "may only lessen that" in down.message
    # the same start is not excused when planning: it is not where the arm stands
    assert not check_segment(P, stuck, 0, hand_down(250, 30.0), 0)
    planned = steps_from_joints(P, hand_down(250, 30.0), 0)
    with pytest.raises(CollisionError, match="at the start of the move"):
        check_move(P, here, planned, from_actual=False)


# --- programs ------------------------------------------------------------------------------------


def wp(q, grip=0.0, speed=None, name=None):
    return SimpleNamespace(q_deg=tuple(q), grip_mm=grip, speed=speed, name=name)


def test_a_safe_program_passes_every_waypoint_and_move():
    program = [
        wp(hand_down(250, 60.0), 40.0, name="above"),
        wp(hand_down(250, 20.0), 40.0),
        wp(hand_down(250, 20.0), 10.0, speed=140),
        wp((45, 30, -60, -30, 0), 10.0),
    ]
    report = check_program(P, program)
    assert report.ok and report and len(report.waypoints) == len(report.segments) == 4
    lines = report.lines()
    assert len(lines) == 8
    assert lines[0].startswith("move home -> 1: ok, ") and " s: " in lines[0]
    assert lines[0].endswith(" at the closest")
    near = report.waypoints[0]
    assert lines[1] == (
        f"waypoint 1 (above): ok: {near.clearance_mm:.0f} mm between the fingers and the "
        f"{near.closest[1]}"
    )
    assert all(": ok" in line for line in lines)
    assert report.summary == "4 waypoints, 4 moves: all safe"


def test_a_program_reports_each_problem_where_it_is():
    program = [
        wp((56, 11, -99, -83, 0)),  # safe, but the move from home goes through the table
        wp((0, 150, -90, 0, 0)),  # out of range
        wp(hand_down(250, 2.0)),  # inside the table margin
        wp((0, 30, -60, -30, 0)),
    ]
    report = check_program(P, program)
    assert not report.ok
    assert report.waypoints[0] and report.segments[0].kind == "collision"
    assert report.segments[0].parts[1] == "table" and 0 < report.segments[0].fraction < 1
    assert report.waypoints[1].kind == "limit" and report.waypoints[1].parts == ("shoulder",)
    assert report.segments[1].kind == report.segments[2].kind == "limit"
    assert report.waypoints[2].kind == "collision"
    assert report.segments[3].kind == "collision" and report.segments[3].fraction == 0.0
    lines = report.lines()
    assert lines[0].startswith("move home -> 1: COLLISION: the fingers would go ")
    assert (
        lines[2]
        == "move 1 -> 2: OUT OF RANGE: not checked: it ends at waypoint 2, which is out of range"
    )
    assert lines[3].startswith("waypoint 2: OUT OF RANGE: shoulder would be 150.00 deg")
    assert lines[4] == (
        "move 2 -> 3: OUT OF RANGE: not checked: it starts at waypoint 2, which is out of range"
    )
    assert "at the start of the move" in lines[6]
    assert [(what, i) for what, i, _ in report.failures()] == [
        ("move", 0),
        ("move", 1),
        ("waypoint", 1),
        ("move", 2),
        ("waypoint", 2),
        ("move", 3),
    ]
    assert report.summary == (
        "4 waypoints, 4 moves: 6 problems: move home -> 1 (collision), move 1 -> 2 (limit), "
        "waypoint 2 (limit), move 2 -> 3 (limit) and 2 more"
    )
    with pytest.raises(JointLimitError):
        report.segments[2].raise_if_unsafe()


def test_a_program_can_start_elsewhere_and_estimates_move_times():
    start = (-90.0, 0.0, 0.0, 0.0, 0.0)
    report = check_program(P, [wp(HOME, speed=240)], start_q_deg=start)
    assert report.ok and report.lines()[0].startswith("move start -> 1: ok, 3.5 s: ")
    # 90 deg of trunk at 19.64 half-steps/deg is 1768 half-steps, at 500 half-steps/s
    assert report.seconds[0] == pytest.approx(1768 / P.speed.half_steps_per_second(240))
    assert check_program(P, []).ok and check_program(P, []).lines() == []


def test_the_bench_suite_runs_its_cases_as_described():
    from tm_tui.bench import safety as bench

    figures = bench.run(quick=True)
    targets = {f.name.split(" (")[0].split(",")[0]: f.target for f in figures}
    assert targets["pose check"] == 50 and targets["worst-case segment"] == 2
    assert targets["50-waypoint program"] == 100
    assert all(f.value > 0 for f in figures)
