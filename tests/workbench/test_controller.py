"""The arm controller against the virtual arm over a real pty: moves checked by the safety layer,
console jobs on the same lane, listeners, disconnect mid-command, reconnect, busy and missing
ports, the arm on a daisy chain."""

import threading
from dataclasses import dataclass

import pytest

from tests.ui.serial_helpers import SPEEDUP, Wire, wait_for
from tm_tui.core.errors import CollisionError
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.errors import LinkDisconnectedError
from tm_tui.protocol.link import LineSettings, Link
from tm_tui.workbench.controller import ArmController
from tm_tui.workbench.session import ArmState, Session


def controller(**kw):
    session = Session()
    ctl = ArmController(session, speedup=kw.pop("speedup", SPEEDUP), **kw)
    session.attach(ctl)
    return session, ctl


@pytest.fixture
def virtual():
    session, ctl = controller()
    wire = Wire()
    ctl.add_listener(wire)
    ctl.connect()
    wait_for(lambda: session.connection.state is ArmState.IDLE, what="connected")
    yield session, ctl, wire
    ctl.close()


def run_and_wait(ctl, job, **kw):
    out = {}
    ctl.run(
        job, done=lambda r: out.setdefault("done", r), failed=lambda e: out.setdefault("err", e)
    )
    wait_for(lambda: out, what="the job")
    return out


def test_moves_are_checked_by_the_safety_layer(virtual):
    session, ctl, wire = virtual
    ctl.implement((10, 30, -60, 0, 0), 5)  # safe: made
    wait_for(lambda: ctl.server.arm.counters[0] == 196 and not ctl.lane.busy, what="the move")
    wire.clear()
    out = run_and_wait(ctl, lambda ops: ops.move_to((0, -35, 0, 0, 0), 0))  # into the table
    assert isinstance(out["err"], CollisionError) and "table" in str(out["err"])
    assert wire.sent() == [b"@READ\r"]  # read, checked, refused: no @STEP


def test_console_jobs_wait_their_turn_behind_moves(virtual):
    session, ctl, wire = virtual
    wire.clear()
    ctl.implement((30, 20, -40, 0, 0), 0)
    out = run_and_wait(ctl, lambda ops: ops.read_position())
    sent = wire.sent()
    # the move's reads and its @STEP, then the console's read, after all of it
    assert sent[-2].startswith(b"@STEP") and sent[-1] == b"@READ\r"
    assert all(x == b"@READ\r" for x in sent[:-2])
    assert out["done"].steps == ctl.server.arm.counters  # the read saw the move finished


def test_the_listener_hears_every_link_and_the_symbol_follows_arm(virtual):
    session, ctl, wire = virtual
    run_and_wait(ctl, lambda ops: ops.set_symbol("#"))
    assert ctl.symbol == "#"
    ctl.reconnect(None)
    wait_for(lambda: session.connection.state is ArmState.IDLE, what="reconnected")
    assert wire.sent()[-1] == b"#READ\r"  # the new link is heard, with the arm's new symbol


def test_disconnect_mid_command_ends_it_at_once_and_reconnect_finds_the_arm():
    session, ctl = controller(speedup=2)  # a 1500-half-step move takes 1.5 s
    ctl.connect()
    wait_for(lambda: session.connection.state is ArmState.IDLE)
    out = {}
    ctl.run(
        lambda ops: ops.move_steps((1500, 0, 0, 0, 0, 0)),
        failed=lambda e: out.setdefault("err", e),
        moving=True,
    )
    wait_for(lambda: ctl.server.arm.moving, what="the move to start")
    assert session.connection.state is ArmState.MOVING
    answered = threading.Event()  # the arm answers the @STEP when its move ends, to nobody
    ctl.server.on_event = lambda kind, data: answered.set() if kind == "tx" else None
    ctl.disconnect()
    wait_for(lambda: "err" in out, timeout=1.0, what="the command to end")  # not after 1.5 s
    assert isinstance(out["err"], LinkDisconnectedError)
    wait_for(lambda: session.connection.state is ArmState.OFFLINE, timeout=1.0)
    assert session.connection.message == "disconnected" and not ctl.connected
    assert ctl.server.alive  # the virtual arm is still switched on, finishing its move
    # till its move ends it answers nobody; reconnecting then would race its late "1"
    assert answered.wait(5)
    ctl.reconnect(None)
    wait_for(lambda: session.connection.state is ArmState.IDLE, timeout=5)
    assert run_and_wait(ctl, lambda ops: ops.read_position())["done"].steps[0] == 1500
    ctl.close()


def test_busy_and_missing_ports_say_so_and_the_next_connect_works(virtual):
    session, ctl, wire = virtual
    with start_virtual_arm(speedup=SPEEDUP) as other:
        holder = Link.open(other.port)  # another program holds it
        ctl.reconnect(other.port, LineSettings(9600))
        wait_for(lambda: session.connection.state is ArmState.ERROR, what="the error")
        assert "port busy" in session.connection.message
        assert other.port in session.connection.message
        holder.close()
        ctl.reconnect(other.port, LineSettings(2400, 8, "N", 1))
        wait_for(lambda: session.connection.state is ArmState.IDLE, what="connected")
        assert ctl.link.line.label == "2400 8N1" and session.connection.device == other.port
        ctl.reconnect("/dev/ttyNOPE")
        wait_for(lambda: session.connection.state is ArmState.ERROR, what="the error")
        assert "no serial port /dev/ttyNOPE" in session.connection.message
        out = run_and_wait(ctl, lambda ops: ops.read_position())
        assert "no arm connected" in str(out["err"])


@dataclass(frozen=True)
class Way:
    """A waypoint as the controller reads one: joints, grip, speed."""

    q_deg: tuple = (10.0, 30.0, -60.0, 0.0, 0.0)
    grip_mm: float = 5.0
    speed: int | None = None


def test_esc_on_runs_still_waiting_tells_the_panes_waiting_for_them(virtual):
    # Esc drops a run queued behind another job: nothing of it is sent, and whoever waits for
    # its outcome hears so (a pane left waiting would refuse every edit as "busy" for good)
    session, ctl, wire = virtual
    gate = threading.Event()
    ctl.run(lambda ops: gate.wait(5))  # the lane is busy meanwhile
    outcomes, failures = [], []
    ctl.run_sequence([Way()], done=outcomes.append)
    ctl.download([Way()], done=outcomes.append)
    ctl.run_stored(done=outcomes.append)
    ctl.run(lambda ops: ops.move_to((20, 0, 0, 0, 0), 0), failed=failures.append, moving=True)
    wire.clear()
    ctl.stop()
    gate.set()
    wait_for(lambda: len(outcomes) == 3 and failures and not ctl.lane.busy, what="every outcome")
    assert all("nothing was sent" in str(o) for o in [*outcomes, *failures])
    assert wire.sent() == [b"@READ\r"]  # only Esc's read of where the arm came to rest


def test_an_earlier_esc_does_not_cancel_the_next_run(virtual):
    # Esc with nothing running; the run started afterwards is a new one and must move
    session, ctl, wire = virtual
    ctl.stop()
    wait_for(lambda: not ctl.lane.busy, what="Esc's read")
    outcomes = []
    ctl.run_sequence([Way()], done=outcomes.append)
    wait_for(lambda: outcomes, what="the run")
    assert not outcomes[0].cancelled and outcomes[0].moves_done == outcomes[0].moves_total
    assert ctl.server.arm.counters[0] == 196  # trunk 10 deg: the waypoint was reached


def test_the_worker_hands_back_typed_events_to_its_one_sink():
    # what the app turns into messages: a move is MOVING, where the arm stands, IDLE; a failed
    # job's error goes to its ``failed`` callback; nothing is applied behind the sink's back
    from tm_tui.core.steps import joints_from_steps
    from tm_tui.workbench.events import ArmMoved, ArmStateChanged, ConnectionChanged, JobFinished

    session = Session()
    events: list = []
    ctl = ArmController(session, speedup=SPEEDUP, sink=events.append)
    session.attach(ctl)
    try:
        ctl.connect()
        wait_for(lambda: any(isinstance(e, ArmMoved) for e in events), what="connected")
        assert isinstance(events[0], ConnectionChanged)
        assert session.connection.state is ArmState.OFFLINE  # the sink applies, or nobody does
        events.clear()
        ctl.implement((20, 30, -50, 10, 0), 12)
        wait_for(lambda: not ctl.lane.busy and ctl.stats.moves == 1, what="the move")
        states = [e.state for e in events if isinstance(e, ArmStateChanged)]
        assert states[0] is ArmState.MOVING and states[-1] is ArmState.IDLE
        moved = [e for e in events if isinstance(e, ArmMoved)][-1]
        q, grip = joints_from_steps(session.profile, ctl.server.arm.counters)
        assert moved.q_deg == pytest.approx(q) and moved.grip_mm == grip
        moved.apply(session)
        assert session.actual[0] == pytest.approx(q)  # the session ends where the arm is
        failed: list = []
        ctl.run(lambda ops: ops.move_to((0, -35, 0, 0, 0), 0), failed=failed.append)
        wait_for(lambda: any(isinstance(e, JobFinished) for e in events), what="the job")
        (finished,) = [e for e in events if isinstance(e, JobFinished)]
        assert finished.failed and isinstance(finished.outcome, CollisionError) and not failed
        finished.apply(session)
        assert failed == [finished.outcome]
    finally:
        ctl.close()
