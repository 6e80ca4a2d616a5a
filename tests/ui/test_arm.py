"""The session driving the virtual TeachMover end to end: a real pty, the real serial code.

The controller runs its jobs on a plain thread here; in the app they run on Textual thread
workers and report back through typed messages (tested at the end, and in
test_arm_messages.py).
"""

import math
import threading
import time

import pytest

from tests.ui.serial_helpers import arm_connected, connected_session, until, wait_for
from tm_tui.core.steps import steps_from_joints
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.command.pane import CommandPane
from tm_tui.workbench.controller import ArmController
from tm_tui.workbench.lane import ArmLane
from tm_tui.workbench.session import ArmState, Session

SPEEDUP = 40.0  # the virtual arm moves 40x faster than a real one


@pytest.fixture
def linked():
    with connected_session(SPEEDUP) as pair:
        yield pair


def counters(ctl):
    return ctl.server.arm.counters


def expected_steps(session):
    return steps_from_joints(session.profile, session.q_deg, session.grip_mm)


def test_connects_to_the_virtual_arm_over_a_pty(linked):
    session, ctl = linked
    c = session.connection
    assert c.kind == "virtual" and c.device.startswith("/dev/") and c.label == "virtual arm"
    assert session.actual == ((0, 0, 0, 0, 0), 0)  # powered on at home
    assert not session.ghost_differs


def test_implement_moves_the_arm_to_the_model_pose(linked):
    session, ctl = linked
    session.set_target(300, 80, 150, -45, 20)
    session.jog_joint(5, 25)
    assert counters(ctl) == (0,) * 6  # nothing moves before implement
    assert session.ghost_differs  # the ghost shows where the arm really is
    assert session.implement()
    assert wait_for(lambda: not ctl.lane.busy and ctl.stats.moves == 1)
    assert counters(ctl) == expected_steps(session)
    assert wait_for(lambda: not session.ghost_differs)
    assert session.connection.state is ArmState.IDLE


def test_implement_says_when_it_is_done_and_what_failed(linked):
    session, ctl = linked
    session.set_target(300, 0, 150, -45, 0)
    assert session.implement() and "implementing" in session.message.text
    assert wait_for(lambda: not ctl.lane.busy and ctl.stats.moves == 1)
    assert wait_for(lambda: session.message.text.startswith("implemented"), what="the done line")
    assert session.message.level == "info" and "implementing" not in session.message.text
    # a move the safety check refuses (the fingers into the table) says so, and sends nothing
    ctl.implement((0, -35, 0, -90, 0), 0)
    assert wait_for(lambda: not ctl.lane.busy and "not implemented" in session.message.text)
    assert "refused" in session.message.text and session.message.level == "error"
    assert ctl.stats.moves == 1
    # with the target out of reach, implement says it goes to the last valid pose, then done
    assert not session.jog_axis("x", 500)
    assert session.implement() and "last valid pose" in session.message.text
    assert wait_for(lambda: session.message.text.startswith("implemented"), what="the done line")


def test_live_link_follows_a_burst_of_jogs_one_command_at_a_time(linked):
    session, ctl = linked
    session.set_target(300, 0, 200, -30, 0)
    assert session.set_live_link(True)
    assert wait_for(lambda: not ctl.lane.busy)
    moves_before = ctl.stats.moves
    for _ in range(12):  # faster than the arm can follow
        assert session.jog_axis("z", 2.0)
    assert wait_for(lambda: not ctl.lane.busy)
    sent = ctl.stats.moves - moves_before
    assert 1 <= sent < 12  # coalesced: the arm skipped the stale targets
    assert counters(ctl) == expected_steps(session)  # and ended at the latest one
    assert session.target.z == pytest.approx(224)


def test_read_from_arm_adopts_a_pose_taught_with_the_pendant(linked):
    session, ctl = linked
    taught = steps_from_joints(session.profile, (20, 35, -70, -10, 15), 12)
    ctl.server.arm.counters = taught  # as if moved with the teach pendant
    assert session.read_from_arm()
    assert wait_for(lambda: not ctl.lane.busy)
    assert session.q_deg == pytest.approx((20, 35, -70, -10, 15), abs=0.06)
    assert session.grip_mm == pytest.approx(12, abs=0.1)
    assert "actual pose" in session.message.text


def test_a_refused_move_sends_nothing(linked):
    session, ctl = linked
    history = len(ctl.server.history)
    # model and arm disagree about a pose the safety check refuses: the table
    ctl.move((0, -35, 0, -90, 0), 0)  # fingers into the table
    assert wait_for(lambda: not ctl.lane.busy)
    steps = [h for h in ctl.server.history[history:] if h.startswith(b"@STEP")]
    assert steps == [] and counters(ctl) == (0,) * 6
    assert "refused" in session.message.text


def test_stop_drops_waiting_moves_and_ends_a_sequence():
    session = Session()
    release = threading.Event()
    started = []

    def slow_spawn(fn):
        def run():
            release.wait(5)
            fn()

        started.append(threading.Thread(target=run, daemon=True))
        started[-1].start()

    ctl = ArmController(session, speedup=SPEEDUP, line_rate=False, spawn=slow_spawn)
    session.attach(ctl)
    ctl.connect()
    ctl.move((10, 0, 0, 0, 0), 0)
    ctl.move((20, 0, 0, 0, 0), 0)  # replaces the waiting one
    assert len(ctl.lane._jobs) == 2  # connect, one move (the newest)
    session.emergency_stop()
    assert len(ctl.lane._jobs) == 1 and ctl.cancel.is_set()  # connecting goes on
    release.set()
    assert wait_for(lambda: session.connection.state is ArmState.IDLE and not ctl.lane.busy)
    assert ctl.stats.moves == 0 and counters(ctl) == (0,) * 6
    assert "STOPPED" in session.message.text
    ctl.close()


def test_lane_runs_one_job_at_a_time_in_order():
    lane = ArmLane()
    active, seen, lock = [], [], threading.Lock()

    def job(n):
        def run():
            with lock:
                active.append(n)
                assert len(active) == 1
            time.sleep(0.002)
            seen.append(n)
            with lock:
                active.remove(n)

        return run

    for i in range(5):
        lane.submit(job(i))
    assert lane.idle.wait(5)
    assert seen == [0, 1, 2, 3, 4]


def test_a_port_that_will_not_open_says_why():
    session = Session()
    ctl = ArmController(session, port="/dev/ttyNOPE0")
    session.attach(ctl)
    ctl.connect()
    assert wait_for(lambda: session.connection.state is ArmState.ERROR)
    assert "/dev/ttyNOPE0" in session.connection.message
    assert not session.set_live_link(True) and "no arm" in session.message.text


async def test_app_implements_and_live_links_the_virtual_arm():
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40)) as pilot:
        s = app.session
        assert await arm_connected(app)
        ctl = app.controller
        ctl.server.arm.counters  # noqa: B018 - the arm is there
        s.set_target(300, 0, 200, -30, 0)
        await pilot.press("i")
        assert await until(lambda: ctl.stats.moves == 1 and not ctl.lane.busy)
        assert ctl.server.arm.counters == expected_steps(s)
        await pilot.press("l", "s", "z", "z", "z")
        assert s.live_link and s.step.name == "medium"
        assert await until(lambda: not ctl.lane.busy and not s.ghost_differs)
        assert ctl.server.arm.counters == expected_steps(s)
        assert s.target.z == pytest.approx(206)
        # the header tells the user
        header = str(app.query_one("#session-header").render())
        assert "virtual arm" in header and "live link ON" in header and "idle" in header
        # a pose the arm stands somewhere else from draws a ghost
        await pilot.press("l")
        s.jog_joint(1, 10)
        await pilot.pause()
        assert "magenta" in app.query_one(CommandPane).views["lateral"].paint(38, 16).styles_used()
        await pilot.press("a")  # read from arm: back to where it stands
        assert await until(lambda: not s.ghost_differs)
        assert math.isclose(s.target.z, 206, abs_tol=0.2)


def test_escape_ends_a_running_sequence_between_moves(linked):
    session, ctl = linked
    for q in ((30, 20, -40, 0, 0), (-30, 40, -80, 10, 0), (0, 60, -100, 0, 0)):
        session.set_joints(q, 10)
        session.record_waypoint()
    results, progress = [], []

    def on_progress(done, total):
        progress.append(done)
        if done == 1:
            session.emergency_stop()  # Esc right after the move home

    ctl.run_sequence(session.waypoints, progress=on_progress, done=results.append)
    assert wait_for(lambda: results and not ctl.lane.busy)
    result = results[0]
    assert result.cancelled and result.moves_done == 1 and result.moves_total == 4
    assert counters(ctl) == (0,) * 6  # it stopped at home, the first move


async def test_app_starts_disconnected_when_the_port_will_not_open():
    app = TmTuiApp(port="/dev/ttyNOPE0", baud=2400)
    async with app.run_test(size=(80, 24)) as pilot:
        s = app.session
        assert await until(lambda: s.connection.state is ArmState.ERROR)
        await pilot.pause()
        header = str(app.query_one("#session-header").render())
        assert "/dev/ttyNOPE0" in header and "error" in header
        assert "no serial port" in s.message.text or "/dev/ttyNOPE0" in s.message.text
        await pilot.press("X", "i")  # the model still jogs; implementing says why not
        assert s.target.ok and "no arm connected" in s.message.text
        assert "F5 then Ctrl+O picks a port" in s.message.text  # and where to fix it
        await pilot.press("f4", "a", "I")  # running the program says the same
        await pilot.pause()
        shown = [strip.text for strip in app.screen._compositor.render_strips()]
        # the pane's one message line shows the way out, not only the start of the reason
        assert any("run the program" in ln and "F5 then Ctrl+O picks a port" in ln for ln in shown)
