"""Line moves: the file key, the cut into pieces, refusals, and what runs and is stored."""

import math

import numpy as np
import pytest

from tests.line_helpers import ARM, PROFILE, at_pose, random_lines, stray_mm, tip
from tm_tui.core.errors import ProgramFileError
from tm_tui.core.line_move import LineMoveError, executed_steps, plan_line
from tm_tui.core.plan import Timeline, plan_download, plan_moves, program_seconds
from tm_tui.core.program import (
    Program,
    ProgramEditor,
    ProgramTooLongError,
    Waypoint,
    check_fits_memory,
    dumps_program,
    loads_program,
    safety_report,
    stored_step_count,
)
from tm_tui.core.steps import steps_from_joints

A = at_pose(220, -50, 30)
B = at_pose(220, 50, 30, move="line")


def program(*rows, speed=240):
    return Program("t", PROFILE.name, speed, (Waypoint.home(), *rows))


# --- the file ---------------------------------------------------------------------------------


def test_a_line_move_round_trips_through_the_file_and_a_joint_move_writes_no_key():
    prog = program(A, Waypoint(B.q_deg, 5.0, None, "", "line", 40.0))
    text = dumps_program(prog)
    assert text.count('move = "line"') == 1 and "tip_speed_mm_s = 40.0" in text
    assert "move = " not in text.split("[[waypoint]]")[2]  # the joint waypoint: no key
    assert loads_program(text, PROFILE) == prog


FILE = """format = "tm-tui-program"
version = 1
[[waypoint]]
trunk_deg = 0.0
shoulder_deg = 0.0
elbow_deg = 0.0
pitch_deg = 0.0
roll_deg = 0.0
grip_mm = 0.0
[[waypoint]]
trunk_deg = 10.0
shoulder_deg = 30.0
elbow_deg = -60.0
pitch_deg = -50.0
roll_deg = 0.0
grip_mm = 0.0
"""


@pytest.mark.parametrize(
    "extra, key, words",
    [
        ('move = "curve"\n', "waypoint.2.move", 'must be "joint" or "line", got \'curve\''),
        ("move = 1\n", "waypoint.2.move", "expected"),
        ("tip_speed_mm_s = 20.0\n", "waypoint.2.tip_speed_mm_s", 'add move = "line"'),
        ('move = "line"\nspeed = 200\n', "waypoint.2.speed", "tip_speed_mm_s"),
        ('move = "line"\ntip_speed_mm_s = -3.0\n', "waypoint.2.tip_speed_mm_s", "outside"),
    ],
)
def test_a_bad_move_key_is_an_error_naming_the_waypoint_and_key(extra, key, words):
    with pytest.raises(ProgramFileError) as info:
        loads_program(FILE + extra, PROFILE, "p.toml")
    assert f"'{key}'" in str(info.value) and words in str(info.value)


def test_the_move_to_home_cannot_be_a_line():
    text = FILE.replace(
        "grip_mm = 0.0\n[[waypoint]]", 'grip_mm = 0.0\nmove = "line"\n[[waypoint]]', 1
    )
    with pytest.raises(ProgramFileError, match="waypoint.1.move.*joint move"):
        loads_program(text, PROFILE, "p.toml")


# --- the cut into pieces -----------------------------------------------------------------------


def fewest_equal_pieces(a, b, tolerance):
    """The test's own search: n equal pieces (IK at k/n, rounded to half-steps, each piece a
    straight move in step space, sampled through FK); the first n whose path stays close."""
    pa, pb = ARM.pose(a.q_rad), ARM.pose(b.q_rad)
    ta, tb = np.array(pa.xyz), np.array(pb.xyz)
    for n in range(1, 60):
        counters = [steps_from_joints(PROFILE, a.q_deg, a.grip_mm)]
        cur = a.q_rad
        for k in range(1, n):
            s = k / n
            x, y, z = ta + s * (tb - ta)
            sol = ARM.ik(
                x,
                y,
                z,
                pa.pitch + s * (pb.pitch - pa.pitch),
                pa.roll + s * (pb.roll - pa.roll),
                current=cur,
            )[0]
            cur = sol.q
            counters.append(
                steps_from_joints(PROFILE, sol.q_deg, a.grip_mm + s * (b.grip_mm - a.grip_mm))
            )
        counters.append(steps_from_joints(PROFILE, b.q_deg, b.grip_mm))
        if stray_mm(counters, ta, tb, 60) <= tolerance:
            return n
    raise AssertionError("no equal cut found")


@pytest.mark.parametrize("a, b", random_lines(4, seed=5))
def test_a_line_takes_no_more_pieces_than_the_fewest_equal_pieces_that_stay_close(a, b):
    plan = plan_line(PROFILE, a, b, 3)
    assert plan.pieces <= fewest_equal_pieces(a, b, PROFILE.lines.tolerance_mm)


def test_a_tighter_tolerance_takes_more_pieces_and_keeps_to_it():
    loose, tight = plan_line(PROFILE, A, B, 3, 2.0), plan_line(PROFILE, A, B, 3, 0.3)
    assert tight.pieces > loose.pieces
    counters = [steps_from_joints(PROFILE, A.q_deg, A.grip_mm)]
    counters += [steps_from_joints(PROFILE, q, g) for q, g in tight.points]
    assert stray_mm(counters, tip(A.q_deg), tip(B.q_deg)) <= 0.3


def test_the_tip_speed_sets_each_pieces_speed_so_the_line_takes_its_length_over_the_speed():
    slow = plan_line(PROFILE, A, Waypoint(B.q_deg, 0.0, None, "", "line", 10.0), 3)
    fast = plan_line(PROFILE, A, Waypoint(B.q_deg, 0.0, None, "", "line", 40.0), 3)
    assert sum(slow.seconds) == pytest.approx(100 / 10, rel=0.05)  # a 100 mm line at 10 mm/s
    assert sum(fast.seconds) == pytest.approx(100 / 40, rel=0.05)
    assert min(fast.speeds) > max(slow.speeds)


# --- refusals ----------------------------------------------------------------------------------


def test_a_line_from_the_straight_arm_at_home_is_refused_as_a_singularity():
    prog = program(at_pose(300, 0, 150, pitch=0, move="line"))
    with pytest.raises(LineMoveError) as info:
        executed_steps(PROFILE, prog)
    assert info.value.reason == "singular" and "straightens the elbow" in str(info.value)
    assert "(0 % of the way, 0 mm from waypoint 1)" in str(info.value)


def test_a_line_over_the_trunk_axis_is_refused_saying_where_along_it():
    # high above the shoulder, the hand pointing up: both ends reachable, 160 mm apart
    a = at_pose(0, -80, 500, pitch=90)
    b = at_pose(0, 80, 500, pitch=90, move="line", current=a)
    with pytest.raises(LineMoveError) as info:
        executed_steps(PROFILE, program(a, b))
    err = info.value
    assert err.reason == "singular" and "trunk axis" in str(err)
    # the tip comes within 20 mm of the axis 60 mm along the line
    assert "(38 % of the way, 60 mm from waypoint 2)" in str(err)


def test_a_line_that_leaves_the_reach_is_refused_where_it_leaves():
    a = at_pose(60, -150, 150)
    b = at_pose(60, 150, 150, move="line", current=a)  # the straight way passes too close
    with pytest.raises(LineMoveError, match=r"leaves the arm's reach: too close.*% of the way"):
        executed_steps(PROFILE, program(a, b))


def test_a_refused_line_is_a_failed_move_in_the_safety_report_and_no_run_time():
    prog = program(at_pose(300, 0, 150, pitch=0, move="line"))
    report = safety_report(PROFILE, prog)
    assert not report.ok and report.segments[1].kind == "limit"
    assert "straightens the elbow" in report.segments[1].message
    assert program_seconds(PROFILE, prog) is None


# --- safety checks the pieces ------------------------------------------------------------------


def test_safety_checks_the_line_itself_not_the_joint_move_between_its_ends():
    # past the base column: the joint move swings round it, the straight line goes into it
    a = at_pose(90, -150, 40)
    b = at_pose(90, 150, 40, current=a)
    joint = safety_report(PROFILE, program(a, b))
    line = safety_report(PROFILE, program(a, Waypoint(b.q_deg, 0.0, move="line")))
    assert joint.ok
    seg = line.segments[2]
    assert seg.kind == "collision" and "base column" in seg.message
    assert seg.message.startswith("piece ") and "of the line" in seg.message
    assert 0.2 < seg.fraction < 0.5  # where along the whole line contact begins


# --- what runs and what is stored --------------------------------------------------------------


def test_every_piece_is_a_move_and_a_stored_step():
    prog = program(A, B)
    n = plan_line(PROFILE, A, B, 3).pieces
    assert n >= 2
    moves = plan_moves(PROFILE, prog)
    assert len(moves) == 2 + n and [m.number for m in moves] == [1, 2] + [3] * n
    assert moves[-1].target == steps_from_joints(PROFILE, B.q_deg, B.grip_mm)
    assert len(plan_download(PROFILE, prog)) == stored_step_count(PROFILE, prog) == 2 + n


def test_a_program_whose_pieces_overflow_memory_is_refused_though_its_waypoints_fit():
    rows = []
    while len(rows) < 30:
        rows += [A, B, Waypoint(A.q_deg, 0.0, move="line")]
    prog = program(*rows[:30])
    assert len(prog.waypoints) <= PROFILE.program_steps < stored_step_count(PROFILE, prog)
    with pytest.raises(ProgramTooLongError, match="stored steps for 31 waypoints"):
        check_fits_memory(PROFILE, prog)
    check_fits_memory(PROFILE, program(*[Waypoint(w.q_deg, 0.0) for w in rows[:30]]))


def test_the_timeline_counts_a_lines_pieces_as_one_waypoint():
    prog = program(A, B)
    tl = Timeline(PROFILE, prog)
    assert len(tl.waypoint_times) == 3
    half = 0.5 * (tl.waypoint_times[1] + tl.waypoint_times[2])
    frame = tl.at(half)
    assert frame.index == 2 and 0.3 < frame.fraction < 0.7
    # the animated tip is on the line (within the tolerance) half-way
    a, b = tip(A.q_deg), tip(B.q_deg)
    p = tip(frame.q_deg)
    u = float((p - a) @ (b - a) / ((b - a) @ (b - a)))
    assert np.linalg.norm(p - (a + u * (b - a))) <= PROFILE.lines.tolerance_mm


def test_the_editor_accepts_a_line_and_refuses_one_to_home():
    ed = ProgramEditor(program(A), PROFILE)
    ed.insert(2, B)
    assert ed.program.waypoints[2].is_line
    with pytest.raises(Exception, match="home"):
        ed.set(0, Waypoint(Waypoint.home().q_deg, 0.0, None, "home", "line"))
    assert math.isfinite(program_seconds(PROFILE, ed.program))


def test_the_profiles_tolerance_sets_the_cut_and_a_bad_one_names_its_key():
    from tm_tui.core.arm import builtin_profile_text, profile_from_dict
    from tm_tui.core.errors import ProfileError
    from tm_tui.core.tomlio import parse_toml

    def profile(tol: str):
        text = builtin_profile_text().replace("tolerance_mm = 1.0", f"tolerance_mm = {tol}")
        return profile_from_dict(parse_toml(text, "p.toml", ProfileError), text, "p.toml")

    fine = profile("0.3")
    assert fine.lines.tolerance_mm == 0.3
    b = Waypoint(B.q_deg, 0.0, move="line")
    assert plan_line(fine, A, b, 3).pieces > plan_line(PROFILE, A, b, 3).pieces
    with pytest.raises(ProfileError, match="lines.tolerance_mm.*at least 0.05"):
        profile("0.0")
