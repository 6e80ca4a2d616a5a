"""What a program does on the arm: targets, relative moves that never drift, the timeline."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.arm import default_profile
from tm_tui.core.plan import Timeline, plan_download, plan_moves, run_seconds, waypoint_targets
from tm_tui.core.program import Program, ProgramTooLongError, Waypoint, load_program
from tm_tui.core.steps import joints_from_steps, steps_from_joints

PROFILE = default_profile()
EXAMPLES = sorted((Path(__file__).parents[2] / "programs" / "waypoints").glob("*.toml"))


def prog(*rows, speed=190):
    return Program("t", PROFILE.name, speed, (Waypoint.home(), *rows))


A = Waypoint((10, 20, -30, 5, 0), 12.5, 140)
B = Waypoint((-20, 40, -80, -30, 90), 30.0)


def test_moves_go_home_first_then_from_target_to_target():
    p = prog(A, B)
    moves = plan_moves(PROFILE, p, start_steps=(100, -50, 0, 7, 7, 30))
    assert [m.number for m in moves] == [1, 2, 3]
    assert moves[0].relative == (-100, 50, 0, -7, -7, -30)  # from wherever it is, to home
    assert moves[0].target == (0,) * 6
    assert moves[1].target == steps_from_joints(PROFILE, A.q_deg, A.grip_mm)
    assert moves[1].relative == moves[1].target
    assert moves[2].relative == tuple(
        b - a for a, b in zip(moves[1].target, moves[2].target, strict=True)
    )
    assert [m.speed for m in moves] == [190, 140, 190]


@given(
    st.lists(
        st.tuples(
            st.floats(-90, 90),
            st.floats(-35, 144),
            st.floats(-149, 0),
            st.floats(-90, 90),
            st.floats(-360, 360),
            st.floats(0, 76.2),
        ),
        min_size=1,
        max_size=40,
    )
)
def test_the_counters_end_exactly_on_the_last_target_however_long_the_run(rows):
    p = prog(*(Waypoint(r[:5], r[5]) for r in rows))
    moves = plan_moves(PROFILE, p)
    counters = np.sum([m.relative for m in moves], axis=0)
    assert tuple(int(v) for v in counters) == moves[-1].target
    q, g = joints_from_steps(PROFILE, moves[-1].target)
    # half a step of every motor: the arm ends where the last waypoint says
    assert np.allclose(q, p.waypoints[-1].q_deg, atol=0.25) and abs(g - rows[-1][5]) < 0.1


def test_move_time_follows_the_speed_model():
    p = prog(A)
    m = plan_moves(PROFILE, p)[1]
    assert m.longest == max(abs(v) for v in m.target)
    assert m.seconds == pytest.approx(PROFILE.speed.move_seconds(m.longest, 140))
    slower = plan_moves(PROFILE, prog(Waypoint(A.q_deg, A.grip_mm, 100)))[1]
    assert slower.seconds > m.seconds


def test_download_steps_hold_absolute_targets_and_speeds():
    p = prog(A, B)
    steps = plan_download(PROFILE, p)
    assert [s.step for s in steps] == [1, 2, 3]
    assert [s.positions for s in steps] == waypoint_targets(PROFILE, p)
    assert [s.speed for s in steps] == [190, 140, 190]


def test_download_refuses_a_program_longer_than_memory():
    p = prog(*([A] * PROFILE.program_steps))  # one more than memory holds
    with pytest.raises(ProgramTooLongError, match=r"54 waypoints .* holds 53 steps"):
        plan_download(PROFILE, p)
    plan_download(PROFILE, prog(*([A] * (PROFILE.program_steps - 1))))


def test_timeline_passes_through_every_waypoint_at_its_time():
    p = prog(A, B, Waypoint(B.q_deg, 0.0, 240))
    tl = Timeline(PROFILE, p)
    assert tl.duration == pytest.approx(run_seconds(tl.moves))
    start = tl.at(0.0)
    assert start.q_deg == pytest.approx((0,) * 5) and start.index == 0
    for k, t in enumerate(tl.waypoint_times):
        f = tl.at(t)
        q, g = joints_from_steps(PROFILE, tl.moves[k].target)
        assert f.q_deg == pytest.approx(q) and f.grip_mm == pytest.approx(g)
    end = tl.at(tl.duration + 5)  # past the end: stays at the last waypoint
    assert end.index == 3 and end.fraction == 1.0 and end.t == tl.duration


def test_timeline_moves_in_a_straight_line_of_motor_steps():
    p = prog(A, B)
    tl = Timeline(PROFILE, p)
    t0, t1 = tl.waypoint_times[1], tl.waypoint_times[2]
    mid = tl.at((t0 + t1) / 2)
    assert mid.index == 2 and mid.fraction == pytest.approx(0.5)
    expect = (np.array(tl.moves[1].target) + tl.moves[2].target) / 2
    q, g = joints_from_steps(PROFILE, expect)
    assert mid.q_deg == pytest.approx(q)
    # progress through the run only goes forward
    ts = np.linspace(0, tl.duration, 200)
    idx = [tl.index_at(t) for t in ts]
    assert idx == sorted(idx) and idx[-1] == 2


def test_zero_length_moves_get_a_visible_beat_when_asked():
    p = prog(A, A)
    assert Timeline(PROFILE, p).moves[2].seconds == 0
    tl = Timeline(PROFILE, p, min_move_s=0.25)
    assert tl.waypoint_times[2] - tl.waypoint_times[1] == pytest.approx(0.25)


def test_sample_is_vectorised_and_agrees_with_at():
    tl = Timeline(PROFILE, prog(A, B))
    ts = np.linspace(0, tl.duration, 17)
    Q, G = tl.sample(ts)
    assert Q.shape == (17, 5) and G.shape == (17,)
    for t, q, g in zip(ts, Q, G, strict=True):
        f = tl.at(t)
        assert f.q_deg == pytest.approx(q) and f.grip_mm == pytest.approx(g)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_examples_fit_memory_and_take_a_sensible_time(path):
    p = load_program(path, PROFILE)
    plan_download(PROFILE, p)
    secs = run_seconds(plan_moves(PROFILE, p))
    assert 5 < secs < 120  # a demo you can watch


def test_the_beat_of_a_zero_length_move_takes_no_time_on_the_arm():
    from tm_tui.core.plan import program_seconds

    p = prog(A, A, B)  # home -> home (zero length) ... A -> A (zero length)
    tl = Timeline(PROFILE, p, min_move_s=0.3)
    arm = run_seconds(plan_moves(PROFILE, p))
    assert tl.duration == pytest.approx(arm + 0.6)  # the animation shows two beats
    assert tl.arm_seconds_at(tl.duration) == pytest.approx(arm) == program_seconds(PROFILE, p)
    assert tl.arm_seconds_at(tl.waypoint_times[2]) == pytest.approx(
        plan_moves(PROFILE, p)[1].seconds
    )
    # from the arrival at waypoint 3: the move to B only
    assert program_seconds(PROFILE, p, start=2) == pytest.approx(plan_moves(PROFILE, p)[3].seconds)


def test_one_rounding_for_every_duration_shown():
    from tm_tui.core.plan import format_seconds

    shown = [format_seconds(v) for v in (6.5, 6.76, 0.0, 67.04)]
    assert shown == ["6.5 s", "6.8 s", "0.0 s", "67.0 s"]  # never "about 6 s" or "7 s"
