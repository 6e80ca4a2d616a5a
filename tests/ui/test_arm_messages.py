"""Worker results reach the app as typed messages (ui/arm_messages.py), handled on the UI
thread: a finished move is an ``ArmMoved`` that leaves the session where the arm stands, a job
that fails is a ``JobFinished`` carrying its error to its ``failed`` callback. All through the
real controller and the virtual arm over a pty."""

import threading

import pytest

from tests.ui.serial_helpers import until
from tests.ui.test_arm import SPEEDUP
from tm_tui.core.errors import CollisionError
from tm_tui.core.steps import joints_from_steps
from tm_tui.ui import arm_messages
from tm_tui.ui.app import TmTuiApp
from tm_tui.workbench.events import Said
from tm_tui.workbench.session import ArmState


def arm_messages_heard(heard: list):
    """A message hook that keeps the arm's messages the app receives."""

    def hook(message) -> None:
        if isinstance(message, arm_messages.ArmMessage):
            heard.append(message)

    return hook


async def test_a_finished_move_comes_back_as_arm_moved_and_the_session_ends_where_the_arm_is():
    heard: list = []
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(120, 40), message_hook=arm_messages_heard(heard)) as pilot:
        s = app.session
        assert await until(lambda: s.connection.state is ArmState.IDLE)
        assert any(isinstance(m, arm_messages.ConnectionChanged) for m in heard)
        heard.clear()
        s.set_joints((20, 30, -50, 10, 0), 12)
        await pilot.press("i")  # implement: read, check, one @STEP
        ctl = app.controller
        assert await until(lambda: ctl.stats.moves == 1 and not ctl.lane.busy)
        await pilot.pause()
        moved = [m.event for m in heard if isinstance(m, arm_messages.ArmMoved)]
        stands = joints_from_steps(s.profile, ctl.server.arm.counters)
        assert moved[-1].q_deg == pytest.approx(stands[0]) and moved[-1].grip_mm == stands[1]
        assert s.actual[0] == pytest.approx(stands[0]) and not s.ghost_differs
        states = [m.event.state for m in heard if isinstance(m, arm_messages.ArmStateChanged)]
        assert states[0] is ArmState.MOVING and states[-1] is ArmState.IDLE
        assert s.connection.state is ArmState.IDLE
        said = [m.event.text for m in heard if isinstance(m, arm_messages.Said)]
        assert "implemented" in said[-1] and "implemented" in s.message.text


async def test_a_job_that_fails_hands_its_error_to_its_failed_callback_on_the_ui_thread():
    heard: list = []
    app = TmTuiApp(speedup=SPEEDUP)
    async with app.run_test(size=(100, 30), message_hook=arm_messages_heard(heard)):
        assert await until(lambda: app.session.connection.state is ArmState.IDLE)
        out: dict = {}

        def failed(err) -> None:
            out["err"], out["ui thread"] = err, threading.get_ident() == app._thread_id

        into_the_table = (0, -35, 0, 0, 0)
        app.controller.run(lambda ops: ops.move_to(into_the_table, 0), failed=failed)
        assert await until(lambda: out)
        assert isinstance(out["err"], CollisionError) and out["ui thread"]
        finished = [m.event for m in heard if isinstance(m, arm_messages.JobFinished)]
        assert finished[-1].failed and finished[-1].outcome is out["err"]
        assert app.controller.server.arm.counters == (0,) * 6  # refused: the arm never moved


async def test_a_result_that_arrives_after_quit_never_holds_the_worker():
    # a worker finishing after the user quit posts to a loop that has ended: it must return
    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)):
        pass
    returned = threading.Event()

    def late_worker() -> None:
        app.deliver(Said("the move finished after quit"))
        returned.set()

    worker = threading.Thread(target=late_worker, daemon=True)
    worker.start()
    worker.join(10)
    assert returned.is_set()  # it returned rather than waiting for the ended loop
