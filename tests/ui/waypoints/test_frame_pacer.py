"""The animation's frame pacing: cheap frames come as often as looks smooth, costly ones
only as often as their share of the CPU allows, and a link that cannot take them slows them."""

import pytest

from tm_tui.ui.waypoints.frame_pacer import CPU_SHARE, FASTEST_S, SLOWEST_S, FramePacer


def test_cheap_frames_come_at_the_smooth_rate():
    pacer = FramePacer()
    for _ in range(20):
        interval = pacer.shown(cpu_s=0.001)  # 1 ms a frame: 2 % of a core at 20 a second
    assert interval == FASTEST_S


def test_costly_frames_are_spaced_to_keep_to_their_share_of_a_core():
    pacer = FramePacer()
    for _ in range(40):
        interval = pacer.shown(cpu_s=0.010)  # 10 ms a frame: 20 % of a core at 20 a second
    assert 0.010 / interval == pytest.approx(CPU_SHARE, rel=0.02)
    # and back to the smooth rate once the frames are cheap again
    for _ in range(40):
        interval = pacer.shown(cpu_s=0.0005)
    assert interval == FASTEST_S


def test_one_slow_frame_does_not_halve_the_rate():
    pacer = FramePacer()
    pacer.shown(cpu_s=0.001)
    assert pacer.shown(cpu_s=0.030) < 0.030 / CPU_SHARE / 2


def test_a_busy_link_slows_the_frames_down_to_a_floor_rate():
    pacer = FramePacer()
    intervals = [pacer.dropped() for _ in range(20)]
    assert intervals == sorted(intervals) and intervals[0] > FASTEST_S
    assert intervals[-1] == SLOWEST_S  # never slower: the motion must still be followed
    assert pacer.frames_dropped == 20 and pacer.frames_shown == 0
